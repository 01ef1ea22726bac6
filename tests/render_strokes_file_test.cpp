// The stroke file of `chiaro shade --strokes` is read like the TOML files: every field's type
// and range, unknown and repeated keys, caps on counts, messages with the file and JSON path.
#include <gtest/gtest.h>

#include <string>

#include "chiaro/core/error.h"
#include "chiaro/render/paint.h"
#include "helpers.h"

using namespace chiaro;
using namespace chiaro::render;

namespace {

class StrokeFile : public ::testing::Test {
 protected:
  test::TempDir dir;
  std::string error_of(const std::string& text) {
    test::write_file(dir.file("s.json"), text);
    try {
      load_strokes(dir.file("s.json"));
    } catch (const Error& e) {
      const std::string m = e.what(), prefix = dir.file("s.json") + ":";
      return m.rfind(prefix, 0) == 0 ? "s.json:" + m.substr(prefix.size()) : "(file not named) " + m;
    }
    return "";
  }
  // One stroke with `fields` after a valid camera and path.
  std::string stroke(const std::string& fields) {
    return error_of(R"({"format": "chiaro-strokes", "version": 1, "strokes": [{"camera": "top", "path": [[1, 2]])" +
                    fields + "}]}");
  }
};

}  // namespace

TEST_F(StrokeFile, AValidFileLoads) {
  EXPECT_EQ(stroke(R"(, "size": [64, 48], "mode": "restore", "radius": 0.5, "amount": 1, "alpha": 0)"), "");
  EXPECT_EQ(error_of(R"({"format": "chiaro-strokes", "version": 1, "strokes": []})"), "");
}

TEST_F(StrokeFile, TheFormatAndVersionAreTypeChecked) {
  EXPECT_EQ(error_of(R"({"format": [], "version": 1, "strokes": []})"), "s.json: format: expected a string, got an array");
  EXPECT_EQ(error_of(R"({"format": "chiaro-strokes", "version": "1", "strokes": []})"),
            "s.json: version: expected an integer, got a string");
  EXPECT_EQ(error_of(R"({"format": "chiaro-strokes", "version": 1.5, "strokes": []})"),
            "s.json: version: expected an integer, got 1.5");
  EXPECT_EQ(error_of(R"({"format": "chiaro-strokes", "version": 1, "strokes": {}})"),
            "s.json: strokes: expected an array, got an object");
  EXPECT_EQ(error_of(R"({"format": "chiaro-strokes", "version": 1})"), "s.json: \"strokes\" is missing");
  EXPECT_EQ(error_of("[1, 2]"), "s.json: not a chiaro stroke file (expected \"format\": \"chiaro-strokes\")");
}

TEST_F(StrokeFile, FieldsAreTypeAndRangeChecked) {
  EXPECT_EQ(stroke(R"(, "size": [2.5, 48])"), "s.json: strokes[0].size[0]: expected an integer, got 2.5");
  EXPECT_EQ(stroke(R"(, "size": [64, true])"), "s.json: strokes[0].size[1]: expected an integer, got true");
  EXPECT_EQ(stroke(R"(, "size": [100000, 48])"), "s.json: strokes[0].size[0] = 100000 is out of range [1, 32768]");
  EXPECT_EQ(stroke(R"(, "size": [64])"), "s.json: strokes[0].size: expected 2 elements, got 1");
  EXPECT_EQ(stroke(R"(, "mode": 3)"), "s.json: strokes[0].mode: expected a string, got 3");
  EXPECT_EQ(stroke(R"(, "radius": null)"), "s.json: strokes[0].radius: expected a number, got null");
  EXPECT_EQ(stroke(R"(, "radius": 0)"), "s.json: strokes[0].radius = 0 must be positive");
  EXPECT_EQ(stroke(R"(, "amount": -0.5)"), "s.json: strokes[0].amount = -0.5 is out of range [0, 1]");
  EXPECT_EQ(stroke(R"(, "amount": 1e400)").rfind("s.json:1:", 0), 0u);  // beyond the double range: a syntax error
  EXPECT_EQ(error_of(R"({"format": "chiaro-strokes", "version": 1, "strokes": [{"camera": "", "path": [[1, 2]]}]})"),
            "s.json: strokes[0].camera: expected a camera name");
  EXPECT_EQ(error_of(R"({"format": "chiaro-strokes", "version": 1, "strokes": [{"camera": 7, "path": [[1, 2]]}]})"),
            "s.json: strokes[0].camera: expected a string, got 7");
}

TEST_F(StrokeFile, PathPositionsAreFiniteAndBounded) {
  const std::string head = R"({"format": "chiaro-strokes", "version": 1, "strokes": [{"camera": "top", "path": [[1, 2]]}, )";
  EXPECT_EQ(error_of(head + R"({"camera": "top", "path": [[1, 2], [3, 4], [null, 5]]}]})"),
            "s.json: strokes[1].path[2][0]: expected a number, got null");
  EXPECT_EQ(error_of(head + R"({"camera": "top", "path": [[1, 2], [3, 1e30]]}]})"),
            "s.json: strokes[1].path[1][1] = 1e+30 is out of range [-1e+06, 1e+06]");
  EXPECT_EQ(error_of(head + R"({"camera": "top", "path": []}]})"), "s.json: strokes[1].path: expected at least 1 element, got 0");
}

TEST_F(StrokeFile, UnknownAndRepeatedKeysAreRefused) {
  EXPECT_EQ(error_of(R"({"format": "chiaro-strokes", "version": 1, "strokes": [], "brush": 1})"), "s.json: unknown key 'brush'");
  EXPECT_EQ(stroke(R"(, "speed": 3)"), "s.json: strokes[0]: unknown key 'speed'");
  EXPECT_EQ(stroke(R"(, "radius": 0.1, "radius": 0.2)"), "s.json: strokes[0]: duplicate key 'radius'");
}

TEST_F(StrokeFile, SyntaxErrorsNameTheLineAndColumn) {
  const std::string e = error_of("{\"format\": \"chiaro-strokes\",\n \"version\": 1,\n \"strokes\": [}\n");
  EXPECT_EQ(e.rfind("s.json:3:14: not valid JSON: ", 0), 0u) << e;
}

TEST(StrokeText, ParsesAsTheFileAndNamesTheGivenSource) {
  const std::string text =
      R"({"format": "chiaro-strokes", "version": 1, "strokes": [{"camera": "top", "size": [64, 48], "mode": "decrease",)"
      R"( "radius": 0.25, "amount": 0.5, "alpha": 0.75, "path": [[1, 2], [3.5, 4]]}]})";
  const std::vector<Stroke> s = parse_strokes(text, "host");
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].camera, "top");
  EXPECT_EQ(s[0].width, 64);
  EXPECT_EQ(s[0].height, 48);
  EXPECT_EQ(s[0].mode, BrushMode::Decrease);
  EXPECT_EQ(s[0].radius, 0.25f);
  EXPECT_EQ(s[0].amount, 0.5f);
  EXPECT_EQ(s[0].alpha, 0.75f);
  ASSERT_EQ(s[0].path.size(), 2u);
  EXPECT_EQ(s[0].path[1][0], 3.5f);
  EXPECT_EQ(s[0].path[1][1], 4.0f);
  EXPECT_EQ(test::error_of([&] { parse_strokes(R"({"format": "chiaro-strokes", "version": 1, "strokes": [{"path": [[1, 2]], "radius": 0}]})", "host"); }),
            "host: strokes[0].radius = 0 must be positive");
  EXPECT_EQ(test::error_of([&] { parse_strokes("{", "host"); }).rfind("host", 0), 0u);
}

TEST_F(StrokeFile, TheFalloffIsOptionalAndChecked) {
  EXPECT_EQ(stroke(R"(, "falloff": "linear")"), "");
  EXPECT_EQ(stroke(R"(, "falloff": "constant")"), "");
  EXPECT_EQ(stroke(R"(, "falloff": 1)"), "s.json: strokes[0].falloff: expected a string, got 1");
  EXPECT_EQ(stroke(R"(, "falloff": "gaussian")"),
            "s.json: strokes[0].falloff = \"gaussian\" is not one of: smooth, linear, constant");
  // A file without it (every file written before it existed) reads as today's smooth dab.
  test::write_file(dir.file("old.json"),
                   R"({"format": "chiaro-strokes", "version": 1, "strokes": [{"camera": "top", "path": [[1, 2]]}]})");
  EXPECT_EQ(load_strokes(dir.file("old.json")).at(0).falloff, BrushFalloff::Smooth);
}

TEST_F(StrokeFile, TheFalloffRoundTripsAndTheDefaultIsNotWritten) {
  std::vector<Stroke> s(3);
  const BrushFalloff f[3] = {BrushFalloff::Smooth, BrushFalloff::Linear, BrushFalloff::Constant};
  for (int i = 0; i < 3; ++i) {
    s[std::size_t(i)].camera = "top";
    s[std::size_t(i)].falloff = f[i];
    s[std::size_t(i)].path = {{1.0f, 2.0f}};
  }
  save_strokes(dir.file("r.json"), s);
  const std::vector<Stroke> back = load_strokes(dir.file("r.json"));
  ASSERT_EQ(back.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(back[std::size_t(i)].falloff, f[i]) << i;
  const std::string text = test::read_file(dir.file("r.json"));
  std::size_t count = 0;
  for (std::size_t at = text.find("\"falloff\""); at != std::string::npos; at = text.find("\"falloff\"", at + 1)) ++count;
  EXPECT_EQ(count, 2u) << text;  // the smooth stroke has none: a default file keeps its bytes
  EXPECT_NE(text.find("\"falloff\": \"linear\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"falloff\": \"constant\""), std::string::npos) << text;
}
