// Fuzz target: a stroke file (`chiaro paint --strokes`).
#include "chiaro/core/error.h"
#include "chiaro/render/paint.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = chiaro::fuzz::write_input("strokes.json", data, size);
  try {
    (void)chiaro::render::load_strokes(path);
  } catch (const chiaro::Error&) {
  }
  return 0;
}
