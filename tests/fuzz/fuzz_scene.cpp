// Fuzz target: a scene file (TOML) through load_scene and its validation. Files it names
// resolve next to it, in the fuzzer's scratch folder, where a mesh (m.obj), a texture
// (t.png) and a light mask (mask.png) wait, so the fuzzer reaches the readers behind them.
#include "chiaro/core/error.h"
#include "chiaro/core/image.h"
#include "chiaro/render/scene.h"
#include "fuzz_util.h"

namespace {

void write_scene_files() {
  static const char kObj[] = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n";
  chiaro::fuzz::write_input("m.obj", reinterpret_cast<const std::uint8_t*>(kObj), sizeof kObj - 1);
  chiaro::Image img(4, 4, 3, 0.5f);
  chiaro::write_image((chiaro::fuzz::scratch_dir() / "t.png").string(), img);
  chiaro::write_image((chiaro::fuzz::scratch_dir() / "mask.png").string(), chiaro::Image(8, 8, 1, 0.25f));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool ready = (write_scene_files(), true);
  (void)ready;
  const std::string path = chiaro::fuzz::write_input("scene.toml", data, size);
  try {
    const chiaro::render::Scene scene = chiaro::render::load_scene(path);
    (void)scene.camera("");
  } catch (const chiaro::Error&) {
  }
  return 0;
}
