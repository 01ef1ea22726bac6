// The JSON reader every chiaro JSON file goes through: types, ranges, keys, paths, limits.
#include <gtest/gtest.h>

#include <string>

#include "chiaro/core/error.h"
#include "chiaro/core/json_reader.h"
#include "helpers.h"

using namespace chiaro;
using nlohmann::json;

namespace {

// The message of the Error that `read` throws on the document `text` ("" if none).
template <class Read>
std::string error_of(const std::string& text, Read&& read) {
  return test::error_of([&] {
    const json doc = parse_json(text, "f.json");
    read(JsonValue(doc, "f.json"));
  });
}

std::string parse_error(const std::string& text) {
  return error_of(text, [](const JsonValue&) {});
}

}  // namespace

TEST(JsonReader, IntegersAreIntegersInRange) {
  auto integer = [](const std::string& v) {
    return error_of("{\"n\": " + v + "}", [](const JsonValue& r) { r.object().required("n").integer(-3, 7); });
  };
  EXPECT_EQ(integer("7"), "");
  EXPECT_EQ(integer("-3"), "");
  EXPECT_EQ(integer("2.5"), "f.json: n: expected an integer, got 2.5");
  EXPECT_EQ(integer("2.0"), "f.json: n: expected an integer, got 2.0");
  EXPECT_EQ(integer("1e20"), "f.json: n: expected an integer, got 1e+20");
  EXPECT_EQ(integer("true"), "f.json: n: expected an integer, got true");
  EXPECT_EQ(integer("null"), "f.json: n: expected an integer, got null");
  EXPECT_EQ(integer("\"1\""), "f.json: n: expected an integer, got a string");
  EXPECT_EQ(integer("8"), "f.json: n = 8 is out of range [-3, 7]");
  EXPECT_EQ(integer("-4"), "f.json: n = -4 is out of range [-3, 7]");
  EXPECT_EQ(integer("18446744073709551615"), "f.json: n = 18446744073709551615 is out of range [-3, 7]");
  // Beyond 64 bits the library reads a float: still not an integer.
  EXPECT_EQ(integer("100000000000000000000"), "f.json: n: expected an integer, got 1e+20");
  auto seed = [](const std::string& v) {
    std::uint64_t s = 0;
    const std::string e = error_of("{\"s\": " + v + "}", [&](const JsonValue& r) { r.object().read("s", s); });
    return e.empty() ? std::to_string(s) : e;
  };
  EXPECT_EQ(seed("18446744073709551615"), "18446744073709551615");
  EXPECT_EQ(seed("0"), "0");
  EXPECT_EQ(seed("-1"), "f.json: s = -1 must not be negative");
  EXPECT_EQ(seed("1.0"), "f.json: s: expected an integer, got 1.0");
}

TEST(JsonReader, NumbersAreFiniteInRange) {
  auto number = [](const std::string& v) {
    double x = -1;
    const std::string e = error_of("[0, " + v + "]", [&](const JsonValue& r) {
      r.array(2, 2);
      x = r[1].number(0.0, 1.0);
    });
    return e.empty() ? to_text(x) : e;
  };
  EXPECT_EQ(number("1"), "1");
  EXPECT_EQ(number("0.25"), "0.25");
  EXPECT_EQ(number("1.5"), "f.json: [1] = 1.5 is out of range [0, 1]");
  EXPECT_EQ(number("-1e308"), "f.json: [1] = -1e+308 is out of range [0, 1]");
  EXPECT_EQ(number("false"), "f.json: [1]: expected a number, got false");
  EXPECT_EQ(number("[]"), "f.json: [1]: expected a number, got an array");
  // The library refuses a number beyond the double range while parsing: a syntax error.
  EXPECT_EQ(number("1e400").rfind("f.json:1:", 0), 0u) << number("1e400");
}

TEST(JsonReader, StringsBooleansAndChoices) {
  auto mode = [](const std::string& v) {
    return error_of("{\"m\": " + v + "}", [](const JsonValue& r) { r.object().required("m").string({"a", "b"}); });
  };
  EXPECT_EQ(mode("\"b\""), "");
  EXPECT_EQ(mode("\"c\\n\""), "f.json: m = \"c\\n\" is not one of: a, b");  // escaped: one line
  EXPECT_EQ(mode("{}"), "f.json: m: expected a string, got an object");
  EXPECT_EQ(error_of("{\"b\": 0}", [](const JsonValue& r) { r.object().required("b").boolean(); }),
            "f.json: b: expected true or false, got 0");
}

TEST(JsonReader, KeysArePathsAndUnknownOrMissingOnesAreRefused) {
  auto read = [](const JsonValue& r) {
    JsonObject o = r.object();
    const JsonValue items = o.required("items");
    for (std::size_t i = 0; i < items.array(0, 3); ++i) {
      JsonObject item = items[i].object();
      double w = 0;
      item.read("w", w, 0, 1);
      item.finish();
    }
    o.finish();
  };
  EXPECT_EQ(error_of(R"({"items": [{"w": 1}, {}]})", read), "");
  EXPECT_EQ(error_of(R"({"items": [{"w": 1}, {"w": 2}]})", read), "f.json: items[1].w = 2 is out of range [0, 1]");
  EXPECT_EQ(error_of(R"({"items": [{"w": 1}, {"v": 2}]})", read), "f.json: items[1]: unknown key 'v'");
  EXPECT_EQ(error_of(R"({"items": [], "more": 1})", read), "f.json: unknown key 'more'");
  EXPECT_EQ(error_of(R"({"items": [{}, {}, {}, {}]})", read), "f.json: items: 4 elements, more than the 3 allowed");
  EXPECT_EQ(error_of(R"({"item": []})", read), "f.json: \"items\" is missing");
  EXPECT_EQ(error_of(R"([])", read), "f.json: expected an object, got an array");
  EXPECT_EQ(error_of(R"({"items": [{"w\nx": 1}]})", read), "f.json: items[0]: unknown key 'w\\nx'");
}

TEST(JsonReader, SyntaxErrorsNameLineAndColumn) {
  EXPECT_EQ(parse_error("{\"a\": 1,\n \"b\": nope}").rfind("f.json:2:8: not valid JSON: ", 0), 0u)
      << parse_error("{\"a\": 1,\n \"b\": nope}");
  EXPECT_EQ(parse_error("[1, 2").rfind("f.json:1:", 0), 0u) << parse_error("[1, 2");
  EXPECT_EQ(parse_error("").rfind("f.json:1:1: not valid JSON", 0), 0u) << parse_error("");
  // The message stays one line whatever the file holds.
  EXPECT_EQ(parse_error("[\"a\nb\"]").find('\n'), std::string::npos);
}

TEST(JsonReader, RepeatedKeysAndDeepNestingAreRefused) {
  EXPECT_EQ(parse_error(R"({"a": 1, "a": 2})"), "f.json: duplicate key 'a'");
  EXPECT_EQ(parse_error(R"({"x": [0, {"b": {}, "c": [1, {"d": 1, "e": 2, "d": 3}]}]})"),
            "f.json: x[1].c[1]: duplicate key 'd'");
  EXPECT_EQ(parse_error(R"([{"a": 1}, {"a": 1}])"), "");
  EXPECT_EQ(parse_error(std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']')), "");
  const std::string deep = parse_error(std::string(1000000, '['));
  EXPECT_NE(deep.find("nested deeper than 64 levels"), std::string::npos) << deep;
}

TEST(JsonReader, TheNumberOfValuesIsBounded) {
  // [[0, 1], [2, 3]] holds 7 values: three arrays and four numbers.
  EXPECT_NO_THROW(parse_json("[[0, 1], [2, 3]]", "f.json", 7));
  try {
    parse_json("[[0, 1], [2, 3]]", "f.json", 6);
    ADD_FAILURE() << "7 values read with a limit of 6";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "f.json: [1][1]: more than 6 values in one document");
  }
  EXPECT_EQ(kMaxJsonValues, std::size_t(1) << 25);
}

TEST(JsonReader, FilesAreBounded) {
  test::TempDir dir;
  test::write_file(dir.file("a.json"), "[1, 2, 3]");
  EXPECT_EQ(read_json_file(dir.file("a.json")), json({1, 2, 3}));
  try {
    read_json_file(dir.file("a.json"), 8);
    ADD_FAILURE() << "a 9-byte file read with an 8-byte limit";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), dir.file("a.json") + ": the file is 9 bytes, more than the 8 bytes a JSON file may have");
  }
  EXPECT_EQ(kMaxJsonFileBytes, std::size_t(256) << 20);
  EXPECT_THROW(read_json_file(dir.file("none.json")), Error);
  EXPECT_THROW(read_json_file(dir.path().string()), Error);
  test::write_file(dir.file("b.json"), "{\"a\": }");
  try {
    read_json_file(dir.file("b.json"));
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(dir.file("b.json") + ":1:7: not valid JSON", 0), 0u) << e.what();
  }
}
