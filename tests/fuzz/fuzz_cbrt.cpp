// Fuzz target: a brightness file (.cbrt) for the built-in box primitive (`--brightness`).
#include "chiaro/core/error.h"
#include "chiaro/material/brightness_file.h"
#include "chiaro/render/scene.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const chiaro::TriangleMesh mesh = chiaro::render::primitive_mesh("box");
  const std::string path = chiaro::fuzz::write_input("input.cbrt", data, size);
  try {
    (void)chiaro::load_brightness(path, mesh);
  } catch (const chiaro::Error&) {
  }
  return 0;
}
