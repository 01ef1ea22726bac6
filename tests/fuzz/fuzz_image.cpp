// Fuzz target: an image file, read as a guide (value channel, resampled) and as a light
// mask — the paths every image input of chiaro takes (read_image and its checks).
// The first byte picks the file's extension, so extension-based and content-based format
// detection are both exercised.
#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/render/light_mask.h"
#include "chiaro/render/scene.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const char* const kExtensions[] = {".png", ".jpg", ".tif", ".exr", ".hdr", ".bmp", ".tga", ".webp"};
  if (size < 1) return 0;
  const std::string path =
      chiaro::fuzz::write_input(std::string("input") + kExtensions[data[0] % 8], data + 1, size - 1);
  try {
    const chiaro::Image guide = chiaro::load_guide(path, 16, 16);
    if (guide.width != 16 || guide.height != 16) std::abort();
  } catch (const chiaro::Error&) {
  }
  try {
    chiaro::render::Sun sun;
    sun.plane_height = 0;  // the plane's aspect follows the mask
    (void)chiaro::render::load_light_mask(path, sun);
  } catch (const chiaro::Error&) {
  }
  return 0;
}
