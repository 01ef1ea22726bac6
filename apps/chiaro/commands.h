// chiaro CLI — each command registers its subcommand and returns its action, which
// returns -1 when its subcommand was not selected.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace chiaro::cli {

std::function<int()> register_pattern(CLI::App& app);

}  // namespace chiaro::cli
