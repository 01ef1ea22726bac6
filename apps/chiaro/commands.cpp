#include "commands.h"

#include "cli_common.h"

namespace chiaro::cli {

std::vector<std::function<int()>> register_commands(CLI::App& app) {
  std::vector<std::function<int()>> actions{register_pattern(app),   register_soften(app), register_animate(app),
                                            register_lightview(app), register_shot(app), register_render(app), register_shade(app),
                                            register_paint(app),     register_composite(app), register_studio(app),
                                            register_farm(app)};
  refuse_empty_values(app);
  return actions;
}

}  // namespace chiaro::cli
