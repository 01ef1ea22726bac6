// chiaro — compose light and shade in rendered images. The CLI is a thin layer over the
// libraries: it parses arguments, calls them, and maps errors to exit codes.
#include <cstdio>
#include <vector>

#include "chiaro/core/image_module.h"
#include "cli_common.h"
#include "commands.h"

int main(int argc, char** argv) {
  using namespace chiaro::cli;
  // The CLI owns its process: image I/O starts no thread pool of its own (docs/threads.md).
  chiaro::image_io_on_calling_thread();
  CLI::App app{"chiaro " CHIARO_VERSION " — compose light and shade: paint what should be bright or dark, "
               "and chiaro fills in believable detail.",
               "chiaro"};
  configure_app(app);
  app.set_version_flag("--version", std::string("chiaro ") + CHIARO_VERSION);
  app.require_subcommand(1);
  app.footer("Run 'chiaro COMMAND --help' for a command's options.");
  const std::vector<std::function<int()>> actions = register_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "error: %s (see 'chiaro --help')\n", e.what());
    return kBadInput;
  }
  return guarded([&] {
    for (auto& action : actions) {
      const int rc = action();
      if (rc >= 0) return rc;
    }
    return int(kBadInput);
  });
}
