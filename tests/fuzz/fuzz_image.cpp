// Fuzz target: an image file, read as a guide (value channel, resampled) and as a light
// mask — the paths every image input of chiaro takes (read_image and its checks).
// The first byte picks the file's extension, so the check of the content against the
// extension is exercised. Headers of any size are checked (read_image_header); pixels are
// decoded only for images up to 2^16 pixels, so the fuzzer spends its time on the
// decoders' logic rather than on filling a quarter-gigapixel buffer (the 2^28 cap itself
// is tested in tests/core_image_test.cpp).
#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/core/image.h"
#include "chiaro/render/light_mask.h"
#include "chiaro/render/scene.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const char* const kExtensions[] = {".png", ".jpg", ".tif", ".exr", ".hdr", ".bmp", ".tga", ".webp"};
  if (size < 1) return 0;
  const std::string path =
      chiaro::fuzz::write_input(std::string("input") + kExtensions[data[0] % 8], data + 1, size - 1);
  try {
    const chiaro::ImageHeader header = chiaro::read_image_header(path);
    if (std::int64_t(header.width) * header.height > (std::int64_t(1) << 16)) return 0;
  } catch (const chiaro::Error&) {
    return 0;
  }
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
