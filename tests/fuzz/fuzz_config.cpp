// Fuzz target: a parameter file (TOML) with [pattern], [soften] and [motion], read by each
// section's reader as `chiaro animate --config` and `chiaro pattern --config` do.
#include "chiaro/core/config.h"
#include "chiaro/core/error.h"
#include "chiaro/motion/breeze.h"
#include "chiaro/pattern/params.h"
#include "chiaro/soften/params.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = chiaro::fuzz::write_input("input.toml", data, size);
  toml::table root;
  try {
    root = chiaro::parse_config_file(path);
    chiaro::require_known_sections(root, path, {"pattern", "soften", "motion"});
  } catch (const chiaro::Error&) {
    return 0;
  }
  try {
    chiaro::PatternParams p;
    chiaro::read_pattern_params(root, path, p);
    p.validate();
  } catch (const chiaro::Error&) {
  }
  try {
    chiaro::SoftenParams s;
    chiaro::read_soften_params(root, path, s);
  } catch (const chiaro::Error&) {
  }
  try {
    chiaro::MotionParams m;
    chiaro::read_motion_params(root, path, m);
    (void)m.shot_length();
  } catch (const chiaro::Error&) {
  }
  return 0;
}
