#include <gtest/gtest.h>

#include "chiaro/core/error.h"
#include "chiaro/core/frames.h"
#include "helpers.h"

using namespace chiaro;

TEST(Frames, SpecSyntax) {
  EXPECT_EQ(parse_frame_spec("1-5", 1, 240), (std::vector<int>{1, 2, 3, 4, 5}));
  EXPECT_EQ(parse_frame_spec("1-9x3,20", 1, 240), (std::vector<int>{1, 4, 7, 20}));
  EXPECT_EQ(parse_frame_spec("7,3,3,5-6", 1, 240), (std::vector<int>{3, 5, 6, 7}));
  EXPECT_EQ(parse_frame_spec("230-300", 1, 240).back(), 240);  // clamped to the shot
  EXPECT_EQ(parse_frame_spec("0-2", 1, 240), (std::vector<int>{1, 2}));
  EXPECT_EQ(parse_frame_spec("2-10x4", 5, 240), (std::vector<int>{6, 10}));  // the step counts from A
}

TEST(Frames, BadSpecs) {
  for (const char* bad : {"", "5-2", "abc", "1-", "1-5x0", "1-5x", "1,,2", "1;2", "-3", "300-400"}) {
    SCOPED_TRACE(bad);
    EXPECT_THROW(parse_frame_spec(bad, 1, 240), Error);
  }
}

TEST(Frames, Templates) {
  EXPECT_EQ(frame_path("out/mask.####.png", 42), "out/mask.0042.png");
  EXPECT_EQ(frame_path("m_%04d.exr", 7), "m_0007.exr");
  EXPECT_EQ(frame_path("m.#.png", 1234), "m.1234.png");
  EXPECT_EQ(frame_path("m.%d.png", 12), "m.12.png");
  EXPECT_THROW(check_frame_template("out/mask.png"), Error);
  EXPECT_NO_THROW(check_frame_template("out/mask.####.png"));
}

TEST(FrameTemplate, HasFrameMarkerAgreesWithFramePath) {
  EXPECT_TRUE(has_frame_marker("m.####.exr"));
  EXPECT_TRUE(has_frame_marker("m.%04d.exr"));
  EXPECT_TRUE(has_frame_marker("m.%d.exr"));
  EXPECT_FALSE(has_frame_marker("mask.png"));
  EXPECT_FALSE(has_frame_marker("50%0ff.png"));  // a '%0' that is no frame number
  EXPECT_EQ(frame_path("m.%d.exr", 7), "m.7.exr");
}

// A number past the limit is named as such (was "unexpected '0'" after nine
// digits), and a spec selecting too many frames is refused before the list is built
// (1-999999999 took 6 s and 655 MB before).
TEST(Frames, FrameNumberTooLargeSaysSoWithTheLimit) {
  const int kLimit = 99999999;  // kMaxFrameNumber, written out so that the old code builds
  for (const char* spec : {"1234567890", "1-1234567890", "1-10x1234567890", "100000000"}) {
    SCOPED_TRACE(spec);
    const std::string m = test::error_of([&] { parse_frame_spec(spec, 0, kLimit); });
    EXPECT_NE(m.find("too large"), std::string::npos) << m;
    EXPECT_NE(m.find(std::to_string(kLimit)), std::string::npos) << m;
  }
  EXPECT_EQ(parse_frame_spec("99999999", 0, kLimit), (std::vector<int>{99999999}));
}

TEST(Frames, TooManyFramesRefusedBeforeTheListIsBuilt) {
  const int kLimit = 99999999;
  for (const char* spec : {"0-99999999", "1-1000001", "1-600000,600001-1200000", "1-99999999x50"}) {
    SCOPED_TRACE(spec);
    const std::string m = test::error_of([&] { parse_frame_spec(spec, 0, kLimit); });
    EXPECT_NE(m.find("too many frames"), std::string::npos) << m;
    EXPECT_NE(m.find("1000000"), std::string::npos) << m;
  }
  EXPECT_EQ(parse_frame_spec("1-1000000", 0, kLimit).size(), std::size_t(1000000));
  // Frames clamped away by the shot do not count.
  EXPECT_EQ(parse_frame_spec("1-99999999", 1, 240).size(), 240u);
}
