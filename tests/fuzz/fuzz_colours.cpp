// Fuzz target: colour lists (`composite --mask-colors`) and single colours (TOML colours).
#include "chiaro/composite/weights.h"
#include "chiaro/core/colour.h"
#include "chiaro/core/error.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = chiaro::fuzz::text_of(data, size);
  try {
    (void)chiaro::parse_mask_colours(text, "--mask-colors");
  } catch (const chiaro::Error&) {
  }
  try {
    (void)chiaro::parse_colour(text, "colour");
  } catch (const chiaro::Error&) {
  }
  return 0;
}
