// End-to-end tests of hostile and damaged inputs: every one exits 2 with one
// `error:` line naming the file, writes nothing, and ends (no hang, no abort).
#include <gtest/gtest.h>

#include "chiaro/core/image.h"
#include "cli_run_util.h"
#include "helpers.h"
#include "hostile_inputs.h"

using namespace chiaro;
using test::expect_bad_input;

namespace {

const std::vector<std::string> kQuick{"--size", "64x64", "--max-iterations", "5", "-q"};

std::vector<std::string> pattern(std::vector<std::string> a, const test::TempDir& out) {
  a.insert(a.begin(), "pattern");
  a.insert(a.end(), kQuick.begin(), kQuick.end());
  a.insert(a.end(), {"-o", out.file("p.json"), "--mask", out.file("m.png")});
  return a;
}


}  // namespace

TEST(CliReaders, DamagedMeshesExit2) {
  test::TempDir in, out;
  // Old code: a hang (killed here after 30 s, exit -2) and an abort (exit 134).
  test::write_file(in.file("cut.ply"), std::string(test::kPlyHeader).substr(0, 60));
  expect_bad_input(test::run_chiaro_bounded(pattern({"--shape", in.file("cut.ply")}, out)), "cut.ply", out);
  test::write_file(in.file("neg.ply"), test::ply_triangle("-3 0 1 2\n"));
  expect_bad_input(test::run_chiaro_bounded(pattern({"--shape", in.file("neg.ply")}, out)), "neg.ply", out);
  test::write_file(in.file("leaf.blend"), "BLENDER-v300");
  expect_bad_input(test::run_chiaro_bounded(pattern({"--shape", in.file("leaf.blend")}, out)),
                   "unsupported mesh format '.blend'", out);
}

TEST(CliReaders, FlatLeafCardIsAShape) {
  // Old code: exit 2, "shape '...card.obj' has no extent across the light (it is seen edge-on)".
  test::TempDir in, out;
  test::write_file(in.file("card.obj"), test::planar_obj({{0, 0}, {0.4, 0}, {0.4, 1}, {0, 1}}, 'y'));
  const auto r = test::run_chiaro_bounded(pattern({"--shape", in.file("card.obj")}, out));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(out.entries(), (std::vector<std::string>{"m.png", "p.json"}));
}

TEST(CliReaders, HugeAndTruncatedImagesExit2) {
  test::TempDir in, out;
  // Old code: exit 1, "out of memory", naming no file.
  test::write_png_declaring(in.file("huge.png"), 60000, 60000);
  expect_bad_input(test::run_chiaro_bounded(pattern({"--guide", in.file("huge.png")}, out)), "huge.png", out);
  test::write_jpeg_declaring(in.file("huge.jpg"), 65000, 65000);
  expect_bad_input(test::run_chiaro_bounded(pattern({"--guide", in.file("huge.jpg")}, out)), "65000x65000", out);
  // Old code: exit 0, the missing rows grey.
  write_image(in.file("guide.jpg"), test::noise_image(128, 128, 3));
  test::write_truncated(in.file("guide.jpg"), in.file("cut.jpg"), 0.5);
  expect_bad_input(test::run_chiaro_bounded(pattern({"--guide", in.file("cut.jpg")}, out)), "cut.jpg", out);
  write_image(in.file("guide.png"), test::noise_image(128, 128, 3));
  test::write_truncated(in.file("guide.png"), in.file("cut.png"), 0.5);
  expect_bad_input(test::run_chiaro_bounded(pattern({"--guide", in.file("cut.png")}, out)), "cut.png", out);
}

TEST(CliReaders, CompositeRefusesTruncatedExposuresAndHugeMasks) {
  // docs/composite.md promises exit 2 for a damaged exposure; old code: exit 0.
  test::TempDir in, out;
  std::vector<std::string> args{"composite"};
  for (int i = 0; i < 2; ++i) {
    const std::string path = in.file("e" + std::to_string(i) + ".jpg");
    write_image(path, test::noise_image(96, 64, 3));
    args.insert(args.end(), {"--exposure", path});
  }
  test::write_truncated(in.file("e1.jpg"), in.file("cut.jpg"), 0.5);
  std::vector<std::string> cut = args;
  cut[4] = in.file("cut.jpg");
  write_image(in.file("w.png"), Image(96, 64, 1, 0.5f));
  cut.insert(cut.end(), {"--weights", in.file("w.png"), "--weights", in.file("w.png"), "-o", out.file("c.png")});
  expect_bad_input(test::run_chiaro_bounded(cut), "cut.jpg", out);
  test::write_png_declaring(in.file("huge.png"), 60000, 60000);
  std::vector<std::string> huge = args;
  huge.insert(huge.end(), {"--weights", in.file("huge.png"), "--weights", in.file("huge.png"), "-o", out.file("c.png")});
  expect_bad_input(test::run_chiaro_bounded(huge), "huge.png", out);
}
