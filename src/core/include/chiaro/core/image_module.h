// chiaro core — where the image library comes from.
//
// chiaro reads and writes images with OpenImageIO, but no chiaro library or program links
// it: it lives in a separate module, libchiaro_imageio.so, loaded with dlopen() the first
// time an image is read, written or resized (read_image, read_image_header, write_image,
// write_exr, resize_image and everything built on them). A program that touches no image
// never loads it and starts in milliseconds instead of ~0.4 s.
//
// The module is looked for, in this order (the first that exists is loaded):
//  1. $CHIARO_IMAGEIO_MODULE, if set: the path of the module file itself (for tests and
//     unusual layouts; an error if it is set and cannot be loaded);
//  2. next to the object that contains chiaro's core code (the program, or the shared
//     object / Python extension that linked chiaro's static libraries): in its folder, then
//     in ../lib (and ../<install libdir>) of that folder, as in an installed prefix
//     (prefix/bin/chiaro -> prefix/lib/libchiaro_imageio.so) or the build tree
//     (build/bin -> build/lib);
//  3. the installed lib dir (CMAKE_INSTALL_FULL_LIBDIR of the build);
//  4. the loader's own search (the calling object's RUNPATH, LD_LIBRARY_PATH, ld.so.cache):
//     the exported CMake package adds the installed lib dir to a linking program's RUNPATH;
//  5. the build tree's lib dir (build/lib), so test programs anywhere in the build find it.
//
// Thread-safety: the module is loaded at most once per process, on first use, from any
// thread (concurrent first uses wait for the one load). It is never unloaded. If it cannot
// be loaded, every image call throws the same chiaro::Error (Io), naming the paths tried
// and dlopen's reason.
#pragma once

#include <string>
#include <vector>

namespace chiaro {

/// The file name of the module: "libchiaro_imageio.so".
inline constexpr const char* kImageModuleName = "libchiaro_imageio.so";
/// The environment variable that overrides the search (the module's full path).
inline constexpr const char* kImageModuleEnv = "CHIARO_IMAGEIO_MODULE";

/// Loads the module if it is not loaded yet and returns the path it was loaded from.
/// Throws chiaro::Error (Io) if it cannot be found or loaded.
std::string image_module_path();

/// Where the module is looked for when $CHIARO_IMAGEIO_MODULE is not set, in order (steps
/// 2-5 above; the bare file name stands for the loader's search). For diagnostics and tests.
std::vector<std::string> image_module_candidates();

/// True if the module has been loaded in this process (does not load it).
bool image_module_loaded();

/// For a process that owns itself (the CLI), never for a library inside a host: makes
/// OpenImageIO and OpenEXR read and write on the calling thread, so their thread pools start
/// no thread (OpenImageIO's "threads" = 1 and "exr_threads" = -1, which are process-wide and
/// would change a host's own image I/O). Applied when the module loads, or at once if it is
/// loaded; does not load it. Without it, the first EXR read or write starts OpenEXR's pool
/// (one thread per core) for the rest of the process.
void image_io_on_calling_thread();

}  // namespace chiaro
