// Finding and loading libchiaro_imageio.so (see chiaro/core/image_module.h).
#include "chiaro/core/image_module.h"

#include <dlfcn.h>
#include <link.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "../imageio/backend.h"
#include "chiaro/core/error.h"
#include "image_backend.h"

namespace fs = std::filesystem;

namespace chiaro {

namespace {

std::atomic<bool> g_loaded{false};
std::atomic<bool> g_calling_thread{false};  ///< image_io_on_calling_thread() was called

struct Loaded {
  imageio::Backend* backend = nullptr;
  std::string path;
  std::string error;  ///< set when backend is null
};

// The file of the object (program or shared object) that contains this code.
std::string own_object_path() {
  Dl_info info{};
  link_map* map = nullptr;
  if (!dladdr1(reinterpret_cast<void*>(&image_module_path), &info, reinterpret_cast<void**>(&map), RTLD_DL_LINKMAP)) {
    return {};
  }
  std::error_code ec;
  // The main program's link map has an empty name (dladdr would give argv[0]).
  const std::string name = map && map->l_name && map->l_name[0] ? map->l_name : std::string();
  const fs::path p = name.empty() ? fs::read_symlink("/proc/self/exe", ec) : fs::path(name);
  if (ec || p.empty()) return {};
  const fs::path canonical = fs::weakly_canonical(p, ec);
  return ec ? p.string() : canonical.string();
}

// Loads `path` (a file path, or a bare name for the loader's search). Empty string on
// success (with `loaded` filled), else the reason.
std::string try_load(const std::string& path, Loaded& loaded) {
  // RTLD_LOCAL: OpenImageIO's symbols stay private to the module.
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = ::dlerror();
    return why ? why : "dlopen failed";
  }
  auto entry = reinterpret_cast<chiaro_imageio_entry_fn>(::dlsym(handle, CHIARO_IMAGEIO_ENTRY));
  if (!entry) return "not a chiaro image module of this version (no " CHIARO_IMAGEIO_ENTRY ")";
  imageio::Backend* backend = entry(imageio::kAbiVersion);
  if (!backend) return "the module refused interface version " + std::to_string(imageio::kAbiVersion);
  if (std::strcmp(backend->chiaro_version(), CHIARO_VERSION) != 0) {
    return std::string("built for chiaro ") + backend->chiaro_version() + ", not " + CHIARO_VERSION;
  }
  loaded.backend = backend;
  loaded.path = path;
  // A bare name was found by the loader: report where.
  link_map* map = nullptr;
  if (path.find('/') == std::string::npos && ::dlinfo(handle, RTLD_DI_LINKMAP, &map) == 0 && map && map->l_name) {
    loaded.path = map->l_name;
  }
  return {};
}

Loaded load() {
  Loaded loaded;
  const char* env = std::getenv(kImageModuleEnv);
  if (env && *env) {
    const std::string why = try_load(env, loaded);
    if (!why.empty()) {
      loaded.error = std::string("cannot load the image module '") + env + "' (from $" + kImageModuleEnv + "): " + why;
    }
    return loaded;
  }
  std::string tried;
  for (const std::string& c : image_module_candidates()) {
    const bool bare = c.find('/') == std::string::npos;
    std::error_code ec;
    if (!bare && !fs::exists(c, ec)) {
      tried += "\n  " + c + ": no such file";
      continue;
    }
    const std::string why = try_load(c, loaded);
    if (why.empty()) return loaded;
    if (bare && why.find("No such file") != std::string::npos) {
      tried += "\n  " + c + " (loader search path): not found";
      continue;
    }
    // A module that exists but cannot be loaded is an error, not a reason to load another.
    loaded.error = "cannot load the image module '" + c + "': " + why;
    return loaded;
  }
  loaded.error = std::string("cannot find the image module ") + kImageModuleName +
                 " (chiaro's OpenImageIO plug-in, needed to read and write images); set $" + kImageModuleEnv +
                 " to its path. Tried:" + tried;
  return loaded;
}

const Loaded& loaded_module() {
  static const Loaded loaded = [] {
    Loaded l = load();
    if (l.backend && g_calling_thread.load(std::memory_order_acquire)) l.backend->run_on_calling_thread();
    if (l.backend) g_loaded.store(true, std::memory_order_release);
    return l;
  }();
  return loaded;
}

}  // namespace

std::vector<std::string> image_module_candidates() {
  std::vector<std::string> candidates;
  const auto add = [&](const fs::path& p) {
    const std::string s = p.lexically_normal().string();
    for (const std::string& c : candidates) {
      if (c == s) return;
    }
    candidates.push_back(s);
  };
  const std::string self = own_object_path();
  if (!self.empty()) {
    const fs::path dir = fs::path(self).parent_path();
    add(dir / kImageModuleName);
    add(dir.parent_path() / "lib" / kImageModuleName);
    add(dir.parent_path() / CHIARO_INSTALL_LIBDIR / kImageModuleName);
  }
  add(fs::path(CHIARO_INSTALL_FULL_LIBDIR) / kImageModuleName);
  add(kImageModuleName);  // the loader's search
  add(fs::path(CHIARO_BUILD_LIBDIR) / kImageModuleName);
  return candidates;
}

imageio::Backend& image_backend() {
  const Loaded& l = loaded_module();
  if (!l.backend) throw Error(l.error, ErrorKind::Io);
  return *l.backend;
}

std::string image_module_path() {
  image_backend();
  return loaded_module().path;
}

bool image_module_loaded() { return g_loaded.load(std::memory_order_acquire); }

void image_io_on_calling_thread() {
  g_calling_thread.store(true, std::memory_order_release);
  if (image_module_loaded()) loaded_module().backend->run_on_calling_thread();
}

}  // namespace chiaro
