// Fuzz target: PATTERN.json, then the pattern's mask rendered small — what `chiaro soften`,
// `animate` and `pattern --from` do with a pattern file.
#include "chiaro/core/error.h"
#include "chiaro/pattern/coverage.h"
#include "chiaro/pattern/pattern_file.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const chiaro::Pattern p = chiaro::pattern_from_json(chiaro::fuzz::text_of(data, size), "fuzz.json");
    (void)chiaro::render_mask(p.shapes, p.instances, chiaro::PlaneFrame{24, 16, p.params.shape_size, p.params.wrap});
  } catch (const chiaro::Error&) {
  }
  return 0;
}
