#include <gtest/gtest.h>

#include "chiaro/core/config.h"
#include "chiaro/core/error.h"
#include "chiaro/pattern/params.h"
#include "helpers.h"

using namespace chiaro;

namespace {

std::string error_of(const std::string& toml_text) {
  test::TempDir dir;
  const std::string path = dir.file("c.toml");
  test::write_file(path, toml_text);
  return test::error_of([&] {
    PatternParams p;
    const toml::table root = parse_config_file(path);
    require_known_sections(root, path, {"pattern"});
    read_pattern_params(root, path, p);
  });
}

}  // namespace

TEST(Config, ReadsEveryKindOfValue) {
  test::TempDir dir;
  const std::string path = dir.file("c.toml");
  test::write_file(path, "[pattern]\ncell_size = 0.125\nlambda_create = 0.25\nseed = 42\norient = \"none\"\ntime_limit = 3\n");
  PatternParams p;
  read_pattern_params(parse_config_file(path), path, p);
  EXPECT_EQ(p.cell_size, 0.125);
  EXPECT_DOUBLE_EQ(p.lambda_create, 0.25);
  EXPECT_EQ(p.seed, 42u);
  EXPECT_EQ(p.orient, "none");
  EXPECT_DOUBLE_EQ(p.time_limit, 3.0);  // an integer is accepted where a number is expected
  EXPECT_EQ(p.candidates, PatternParams{}.candidates);  // absent keys keep their default
}

TEST(Config, UnknownKeyIsAnErrorNamingIt) {
  const std::string e = error_of("[pattern]\ncel = 8\n");
  EXPECT_NE(e.find("pattern.cel"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(Config, UnknownSectionIsAnError) {
  const std::string e = error_of("[patern]\ncell = 8\n");
  EXPECT_NE(e.find("patern"), std::string::npos) << e;
}

TEST(Config, OutOfRangeValueNamesKeyAndRange) {
  const std::string e = error_of("[pattern]\ncell = 1\n");
  EXPECT_NE(e.find("pattern.cell = 1 is out of range [2, 512]"), std::string::npos) << e;
  EXPECT_NE(error_of("[pattern]\nshape_size = 0\n").find("pattern.shape_size"), std::string::npos);
  EXPECT_NE(error_of("[pattern]\nperturb_fraction = 1.5\n").find("pattern.perturb_fraction"), std::string::npos);
  EXPECT_NE(error_of("[pattern]\nwidth = 100000\n").find("pattern.width"), std::string::npos);
  EXPECT_NE(error_of("[pattern]\nseed = -1\n").find("pattern.seed"), std::string::npos);
}

TEST(Config, WrongTypeNamesKey) {
  EXPECT_NE(error_of("[pattern]\ncell = \"big\"\n").find("pattern.cell: expected an integer"), std::string::npos);
  EXPECT_NE(error_of("[pattern]\nlambda_create = true\n").find("pattern.lambda_create: expected a number"),
            std::string::npos);
  EXPECT_NE(error_of("[pattern]\norient = \"sideways\"\n").find("pattern.orient"), std::string::npos);
}

// A value TOML cannot hold (an integer beyond 64 bits) is a parse error; it names its key
// as every other error does (it gave only "file:line:col: ... not representable").
TEST(Config, ParseErrorsInAValueNameTheKey) {
  std::string e = error_of("[pattern]\ncell = 4\nmax_iterations = 99999999999999999999\n");
  EXPECT_NE(e.find("c.toml:3:"), std::string::npos) << e;
  EXPECT_NE(e.find(": pattern.max_iterations: "), std::string::npos) << e;
  e = error_of("[[soften.layer]]\ndistance = 0.1\n\n[[soften.layer]]\n  distance = 99999999999999999999 # far\n");
  EXPECT_NE(e.find(": soften.layer.distance: "), std::string::npos) << e;
  e = error_of("seed = 123456789012345678901234567890\n");  // at the top level: the key alone
  EXPECT_NE(e.find(":1:"), std::string::npos) << e;
  EXPECT_NE(e.find(": seed: "), std::string::npos) << e;
  // An error that is not in a value says where it is, naming no key.
  e = error_of("[pattern\n");
  EXPECT_NE(e.find("c.toml:"), std::string::npos) << e;
  EXPECT_EQ(e.find("pattern."), std::string::npos) << e;
}

TEST(Config, ThresholdInequalityIsEnforced) {
  // lambda_increase > lambda_create breaks 0 <= inc <= cre.
  const std::string e = error_of("[pattern]\nlambda_increase = 0.5\nlambda_create = 0.3\n");
  EXPECT_NE(e.find("lambda_delete <= lambda_reduce <= 0 <= lambda_increase <= lambda_create < 1"), std::string::npos) << e;
  EXPECT_NE(error_of("[pattern]\nlambda_delete = -0.05\nlambda_reduce = -0.1\n").find("thresholds"), std::string::npos);
  // The open ends of the thresholds' ranges are the registry's: [0, 1) and (-1, 0].
  EXPECT_NE(error_of("[pattern]\nlambda_create = 1.0\n").find("pattern.lambda_create = 1 is out of range [0, 1)"),
            std::string::npos);
  EXPECT_NE(error_of("[pattern]\nlambda_delete = -1.0\n").find("pattern.lambda_delete = -1 is out of range (-1, 0]"),
            std::string::npos);
  EXPECT_EQ(error_of("[pattern]\nlambda_delete = -0.2\nlambda_reduce = -0.2\nlambda_increase = 0\nlambda_create = 0\n"), "");
}

TEST(Config, ScaleRangeMustBeOrdered) {
  EXPECT_NE(error_of("[pattern]\nscale_min = 3\nscale_max = 2\n").find("pattern.scale_min"), std::string::npos);
}

TEST(Config, SyntaxErrorGivesFileAndLine) {
  const std::string e = error_of("[pattern]\ncell = = 8\n");
  EXPECT_NE(e.find("c.toml:2:"), std::string::npos) << e;
}

TEST(Config, MissingFileIsAnError) {
  EXPECT_THROW(parse_config_file("/nonexistent/chiaro.toml"), Error);
}

TEST(Params, JsonRoundTripAndUnknownKeys) {
  PatternParams p;
  p.cell_size = 0.3;
  p.lambda_create = 0.31;
  p.seed = 1234567890123ULL;
  nlohmann::json j = p;
  const PatternParams q = j.get<PatternParams>();
  EXPECT_EQ(q.cell_size, 0.3);
  EXPECT_DOUBLE_EQ(q.lambda_create, 0.31);
  EXPECT_EQ(q.seed, 1234567890123ULL);
  j["bogus"] = 1;
  EXPECT_THROW(j.get<PatternParams>(), Error);
}
