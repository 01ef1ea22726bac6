// Fuzz target: frame specs (`--frames`) and output templates (`-o 'mask.####.png'`).
#include "chiaro/core/error.h"
#include "chiaro/core/frames.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = chiaro::fuzz::text_of(data, size);
  for (const auto& [first, last] : {std::pair{1, 240}, std::pair{0, 99999999}}) {
    try {
      const std::vector<int> frames = chiaro::parse_frame_spec(text, first, last);
      for (std::size_t i = 0; i < frames.size(); ++i) {
        if (frames[i] < first || frames[i] > last || (i && frames[i] <= frames[i - 1])) std::abort();
      }
    } catch (const chiaro::Error&) {
    }
  }
  try {
    if (chiaro::has_frame_marker(text)) (void)chiaro::frame_path(text, 1234);
    chiaro::check_frame_template(text);
  } catch (const chiaro::Error&) {
  }
  return 0;
}
