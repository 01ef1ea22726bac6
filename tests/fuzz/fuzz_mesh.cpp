// Fuzz target: a mesh file (--shape and scene meshes): load_mesh, then the elemental
// shape made of it with the automatic orientation. The first byte picks the extension.
#include "chiaro/core/error.h"
#include "chiaro/core/mesh.h"
#include "chiaro/pattern/shape.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const char* const kExtensions[] = {".obj", ".ply", ".fbx", ".gltf", ".glb", ".stl", ".dae", ".3ds"};
  if (size < 1) return 0;
  const std::string path = chiaro::fuzz::write_input(std::string("input") + kExtensions[data[0] % 8], data + 1, size - 1);
  try {
    const chiaro::TriangleMesh mesh = chiaro::load_mesh(path);
    for (const auto& t : mesh.triangles) {
      for (auto i : t) {
        if (i >= mesh.vertices.size()) std::abort();  // load_mesh promises valid indices
      }
    }
    (void)chiaro::make_shape(mesh, path, true);
  } catch (const chiaro::Error&) {
  }
  return 0;
}
