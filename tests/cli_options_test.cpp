// Every option of every command, parsed through the very tables the chiaro program
// registers (apps/chiaro's register_commands): an empty value is an error for each one
// that takes a value ("--max-iterations ''" meant "no limit" and ran forever).
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.h"

namespace {

struct Case {
  std::vector<std::string> path;  // subcommand names
  std::string option;             // "--size", "-o", or "" for a positional
  std::string name;               // for messages
};

// Every option that takes a value, of every subcommand (recursively).
void collect(CLI::App& app, std::vector<std::string> path, std::vector<Case>& out) {
  for (CLI::Option* opt : app.get_options()) {
    if (opt->get_expected_min() <= 0) continue;  // a flag
    std::string flag;
    if (!opt->get_lnames().empty()) flag = "--" + opt->get_lnames().front();
    else if (!opt->get_snames().empty()) flag = "-" + opt->get_snames().front();
    out.push_back({path, flag, opt->get_name()});
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    std::vector<std::string> p = path;
    p.push_back(sub->get_name());
    collect(*sub, p, out);
  }
}

}  // namespace

TEST(CliOptions, AnEmptyValueIsAnErrorForEveryOptionOfEveryCommand) {
  CLI::App all;
  (void)chiaro::cli::register_commands(all);
  std::vector<Case> cases;
  collect(all, {}, cases);
  ASSERT_GE(cases.size(), 100u);  // every command's options (pattern alone has ~30)
  int positionals = 0;
  for (const Case& c : cases) {
    std::vector<std::string> args = c.path;
    if (!c.option.empty()) args.push_back(c.option);
    else ++positionals;
    args.push_back("");
    SCOPED_TRACE(::testing::PrintToString(args));
    CLI::App app;
    (void)chiaro::cli::register_commands(app);
    std::vector<std::string> argv(args.rbegin(), args.rend());  // CLI11 takes them reversed
    try {
      app.parse(argv);
      ADD_FAILURE() << "an empty value was accepted";
    } catch (const CLI::ValidationError& e) {
      EXPECT_NE(std::string(e.what()).find(c.name), std::string::npos) << e.what();
    } catch (const CLI::ParseError& e) {
      ADD_FAILURE() << "not refused as a bad value: " << e.what();
    }
  }
  EXPECT_GT(positionals, 5);  // the PATTERN.json, SCENE.toml, SHOT.toml, ... arguments
}

// The message of an option without a check of its own.
TEST(CliOptions, TheEmptyValueMessageNamesTheFlag) {
  CLI::App app;
  (void)chiaro::cli::register_commands(app);
  std::vector<std::string> argv{"", "--max-iterations", "pattern"};
  try {
    app.parse(argv);
    FAIL() << "accepted";
  } catch (const CLI::ValidationError& e) {
    EXPECT_EQ(std::string(e.what()), "--max-iterations: an empty value is not allowed (give a value or leave the flag out)");
  }
}
