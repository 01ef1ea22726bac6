// chiaro studio — starts the studio app (chiaro-studio, installed next to chiaro), passing
// every argument through. The app is a program of its own so that the CLI does not load
// OpenGL, GLFW and ImGui to answer `chiaro --help`.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>

#include "chiaro/core/error.h"
#include "cli_common.h"
#include "commands.h"

namespace chiaro::cli {

std::function<int()> register_studio(CLI::App& app) {
  auto args = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = app.add_subcommand(
      "studio", "Open the studio: paint a guide, optimise live, touch up leaves ('chiaro studio --help' for its options)");
  cmd->prefix_command();
  cmd->set_help_flag();  // --help goes to the app
  cmd->allow_extras();
  return command_action(cmd, [cmd, args]() -> int {
    std::error_code ec;
    const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
    const std::string app_path = (self.parent_path() / "chiaro-studio").string();
    if (ec || ::access(app_path.c_str(), X_OK) != 0) {
      throw Error("the studio is not installed ('" + app_path +
                  "' is missing): build chiaro with the studio on (-DCHIARO_STUDIO=ON; Debian packages libimgui-dev "
                  "libglfw3-dev)");
    }
    std::vector<std::string> argv_s{app_path};
    for (const std::string& a : cmd->remaining()) argv_s.push_back(a);
    std::vector<char*> argv;
    for (std::string& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(app_path.c_str(), argv.data());
    throw Error("cannot start '" + app_path + "': " + std::strerror(errno), ErrorKind::Io);
  });
}

}  // namespace chiaro::cli
