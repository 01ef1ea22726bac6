// The parameter registry (chiaro/core/parameters.h): ranges, the readers and writers made
// from the tables, every section's table against its struct, and the generated tables of
// docs/parameters.md and docs/scene.md.
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/config.h"
#include "chiaro/core/json_reader.h"
#include "chiaro/core/parameters.h"
#include "chiaro/motion/breeze.h"
#include "chiaro/pattern/params.h"
#include "chiaro/render/scene.h"
#include "chiaro/soften/params.h"
#include "helpers.h"

namespace chiaro {
namespace {

const std::map<std::string, std::span<const ParamSpec> (*)(), std::less<>> kSections = {
    {"pattern", &pattern_parameters}, {"soften", &soften_parameters}, {"motion", &motion_parameters},
    {"render", &render::render_parameters}, {"sun", &render::sun_parameters},
};

std::span<const ParamSpec> specs_of(std::string_view section) {
  const auto it = kSections.find(section);
  return it == kSections.end() ? std::span<const ParamSpec>() : it->second();
}

TEST(ParamRange, EndsOpenOrClosed) {
  const ParamRange closed = ParamRange::closed(2, 512), above = ParamRange::above(0, 1), below = ParamRange::below(0, 1);
  EXPECT_TRUE(closed.contains(2) && closed.contains(512) && !closed.contains(1.999) && !closed.contains(513));
  EXPECT_TRUE(!above.contains(0) && above.contains(1e-300) && above.contains(1));
  EXPECT_TRUE(below.contains(0) && !below.contains(1) && below.contains(0.999999));
  EXPECT_FALSE(closed.contains(std::nan("")));
  EXPECT_EQ(closed.text(true), "[2, 512]");
  EXPECT_EQ(above.text(), "(0, 1]");
  EXPECT_EQ(ParamRange::open(0, 1e6).text(), "(0, 1e+06)");
  EXPECT_EQ(ParamRange::closed(0, 1e9).text(true), "[0, 1000000000]");
}

std::string pattern_error(const std::string& toml) {
  test::TempDir dir;
  test::write_file(dir.file("c.toml"), toml);
  PatternParams p;
  try {
    read_pattern_params(parse_config_file(dir.file("c.toml")), dir.file("c.toml"), p);
  } catch (const Error& e) {
    const std::string what = e.what();
    return what.substr(what.find("c.toml"));
  }
  return "";
}

TEST(ParamTable, TomlReadsCheckTheDeclaredRangeAndNameTheLine) {
  EXPECT_EQ(pattern_error("[pattern]\n\ncell = 1\n"), "c.toml:3: pattern.cell = 1 is out of range [2, 512]");
  EXPECT_EQ(pattern_error("[pattern]\nlambda_create = 1\n"), "c.toml:2: pattern.lambda_create = 1 is out of range [0, 1)");
  EXPECT_EQ(pattern_error("[pattern]\nlambda_create = 0.999\n"), "");
  EXPECT_EQ(pattern_error("[pattern]\norient = \"up\"\n"), "c.toml:2: pattern.orient = \"up\" is not one of: auto, none");
  EXPECT_EQ(pattern_error("[pattern]\nwrap = 1\n"), "c.toml:2: pattern.wrap: expected true or false");
  EXPECT_EQ(pattern_error("[pattern]\nmax_iterations = 1000000001\n"),
            "c.toml:2: pattern.max_iterations = 1000000001 is out of range [0, 1000000000]");
  EXPECT_EQ(pattern_error("[pattern]\nsize = 3\n"), "c.toml:2: pattern.size: unknown key");
}

TEST(ParamTable, UnseenValueIsMinusOneForTheMeanOrAValueInZeroToOne) {
  EXPECT_EQ(pattern_error("[pattern]\nunseen_value = -1.0\nunseen_weight = 0.5\n"), "");
  EXPECT_EQ(pattern_error("[pattern]\nunseen_value = 0.0\n"), "");
  EXPECT_EQ(pattern_error("[pattern]\nunseen_value = -0.5\n"),
            "c.toml: pattern.unseen_value = -0.5 must be -1 (the weighted mean of the guide) or in [0, 1]");
  EXPECT_EQ(pattern_error("[pattern]\nunseen_weight = -0.1\n"),
            "c.toml:2: pattern.unseen_weight = -0.1 is out of range [0, 1e+06]");
  PatternParams p;
  p.unseen_value = 0.25;
  p.unseen_weight = 0.0;
  nlohmann::json j;
  to_json(j, p);
  EXPECT_EQ(j.at("unseen_value"), 0.25);
  EXPECT_EQ(j.at("unseen_weight"), 0.0);
  PatternParams q;
  from_json(j, q);
  EXPECT_EQ(q.unseen_value, 0.25);
  EXPECT_EQ(q.unseen_weight, 0.0);
}

TEST(ParamTable, JsonRoundTripKeepsEveryValueAndLeavesDefaultsOutWhereDeclared) {
  PatternParams p;
  p.cell_size = 0.1;
  p.lambda_create = 0.31;
  p.orient = "none";
  p.seed = 18446744073709551615ull;
  nlohmann::json j;
  to_json(j, p);
  EXPECT_FALSE(j.contains("objective"));  // omit_default: files older than the key stay the same bytes
  EXPECT_FALSE(j.contains("merge"));
  EXPECT_FALSE(j.contains("unseen_value"));  // the shot's keys (issue 27): older files stay the same bytes
  EXPECT_FALSE(j.contains("unseen_weight"));
  EXPECT_EQ(j.size(), pattern_parameters().size() - 4);
  p.merge = false;
  to_json(j, p);
  EXPECT_EQ(j.at("merge"), false);
  PatternParams q;
  from_json(j, q);
  EXPECT_EQ(q.cell_size, 0.1);
  EXPECT_EQ(q.lambda_create, 0.31);
  EXPECT_EQ(q.orient, "none");
  EXPECT_EQ(q.seed, p.seed);
  EXPECT_FALSE(q.merge);
  j.erase("cell_size");
  j["cell"] = 600;  // the former key, still range checked
  try {
    from_json(j, q);
    FAIL() << "cell = 600 was accepted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "pattern parameters: cell = 600 is out of range [2, 512]");
  }
}

// Every section's table against its reader: each key at its default is accepted, one just
// outside each end of its range is refused naming the key, and no two keys share a name.
TEST(ParamRegistry, EveryKeyIsReadAtItsDefaultAndRefusedOutsideItsRange) {
  test::TempDir dir;
  const std::string file = dir.file("k.toml");
  const auto read = [&](const std::string& section, const std::string& body) -> std::string {
    test::write_file(file, body);
    return test::error_of([&] {
      const toml::table root = parse_config_file(file);
      if (section == "pattern") {
        PatternParams p;
        read_pattern_params(root, file, p);
      } else if (section == "soften") {
        SoftenParams p;
        read_soften_params(root, file, p);
      } else if (section == "motion") {
        MotionParams p;
        read_motion_params(root, file, p);
      } else {
        test::write_file(file, body + "\n[[object]]\nprimitive = \"plane\"\n[[camera]]\nname = \"c\"\nposition = [0, 1, 5]\nlook_at = [0, 0, 0]\n");
        render::load_scene(file);
      }
    });
  };
  for (const auto& [section, specs_fn] : kSections) {
    std::set<std::string_view> names;
    for (const ParamSpec& s : specs_fn()) {
      EXPECT_EQ(s.section, section);
      EXPECT_TRUE(names.insert(s.name).second) << section << "." << s.name << " declared twice";
      EXPECT_FALSE(s.doc.empty()) << section << "." << s.name;
      const std::string key = std::string(s.name);
      if (s.type == ParamType::Int || s.type == ParamType::Double) {
        // The default lies in the range (plane_height's 0 means "absent": from the mask).
        if (!(section == "sun" && key == "plane_height")) {
          EXPECT_TRUE(s.range.contains(s.default_value.get<double>())) << section << "." << key;
          EXPECT_EQ(read(section, "[" + section + "]\n" + key + " = " + s.default_value.dump() + "\n"), "")
              << section << "." << key;
        }
        for (const double outside : {s.range.min, s.range.max}) {
          if (std::isinf(outside)) continue;
          const bool open = outside == s.range.min ? s.range.min_open : s.range.max_open;
          const double step = s.type == ParamType::Int ? 1.0 : std::max(1e-9, std::abs(outside) * 1e-6);
          const double v = open ? outside : outside + (outside == s.range.min ? -step : step);
          std::ostringstream text;
          text.precision(17);
          text << v;
          std::string value = text.str();
          if (s.type == ParamType::Double && value.find_first_of(".e") == std::string::npos) value += ".0";
          const std::string e = read(section, "[" + section + "]\n" + key + " = " + value + "\n");
          EXPECT_NE(e.find(section + "." + key + " = "), std::string::npos) << section << "." << key << " = " << value << ": " << e;
          EXPECT_NE(e.find("out of range " + s.range_text()), std::string::npos) << e;
        }
      } else if (s.type == ParamType::Choice) {
        for (std::string_view c : s.choices) {
          EXPECT_EQ(read(section, "[" + section + "]\n" + key + " = \"" + std::string(c) + "\"\n"), "") << key << " " << c;
        }
        EXPECT_NE(read(section, "[" + section + "]\n" + key + " = \"no such\"\n").find("is not one of"), std::string::npos);
      } else if (s.type == ParamType::Bool) {
        EXPECT_EQ(read(section, "[" + section + "]\n" + key + " = " + s.default_value.dump() + "\n"), "") << key;
      }
    }
  }
}

TEST(ParamRegistry, DefaultsAreTheStructsInitialisers) {
  const auto spec = [](std::span<const ParamSpec> specs, std::string_view name) -> const ParamSpec& {
    for (const ParamSpec& s : specs) {
      if (s.name == name) return s;
    }
    throw Error("no key " + std::string(name));
  };
  EXPECT_EQ(spec(pattern_parameters(), "cell_size").default_value, PatternParams{}.cell_size);
  EXPECT_EQ(spec(pattern_parameters(), "orient").default_value, "auto");
  EXPECT_EQ(spec(soften_parameters(), "plane_width").default_value, SoftenParams{}.plane_width);
  EXPECT_EQ(spec(motion_parameters(), "group_hz").default_value, MotionParams{}.group_hz);
  EXPECT_EQ(spec(render::sun_parameters(), "angular_diameter").default_value.get<double>(),
            double(render::Sun{}.angular_diameter));
}

// docs/parameters.md and docs/scene.md hold the tables the registry makes. After changing a
// table, `CHIARO_UPDATE_DOCS=1 ctest -R ParameterDocs` rewrites them.
TEST(ParameterDocs, TheCommittedTablesAreTheRegistrys) {
  for (const char* name : {"docs/parameters.md", "docs/scene.md"}) {
    const std::string path = std::string(CHIARO_SOURCE_DIR) + "/" + name;
    const std::string doc = read_text_file(path, 1 << 20);
    const std::string made = regenerate_parameter_tables(doc, name, specs_of);
    EXPECT_NE(made.find("| key | default | range | unit | meaning |"), std::string::npos) << name << " has no generated table";
    if (made == doc) continue;
    const char* update = std::getenv("CHIARO_UPDATE_DOCS");
    if (update && std::string(update) == "1") {
      write_text_file(path, made);
      continue;
    }
    const std::string expected = std::string(name).substr(5) + ".expected";  // in the test's working directory
    write_text_file(expected, made);
    ADD_FAILURE() << name << " differs from the parameter registry: the expected page is " << expected
                  << "; CHIARO_UPDATE_DOCS=1 ctest -R ParameterDocs rewrites it";
  }
}

TEST(ParameterDocs, MarkersWithoutAnEndOrAnUnknownSectionAreErrors) {
  EXPECT_THROW(regenerate_parameter_tables("<!-- parameters: pattern -->\n| old |\n", "d.md", specs_of), Error);
  EXPECT_THROW(regenerate_parameter_tables("<!-- parameters: nope -->\n<!-- end parameters -->\n", "d.md", specs_of), Error);
  const std::string kept = "# t\ntext\n";
  EXPECT_EQ(regenerate_parameter_tables(kept, "d.md", specs_of), kept);
}

}  // namespace
}  // namespace chiaro
