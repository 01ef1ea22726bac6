// Placeholder: the lead replaces this with the model's implementation.
#include "chiaro/studio/studio.h"

#include "chiaro/core/error.h"

namespace chiaro::studio {

ProjectPaths::ProjectPaths(const std::string& d)
    : dir(d), config(d + "/chiaro.toml"), guide(d + "/guide.png"), pattern(d + "/pattern.json"),
      region(d + "/region.png"), log(d + "/actions.json"), exports(d + "/out") {}

const char* to_string(RunState s) {
  switch (s) {
    case RunState::Idle: return "idle";
    case RunState::Running: return "running";
    case RunState::Paused: return "paused";
  }
  return "?";
}

struct Studio::State {};

Studio::Studio(const std::string& dir, ExecutionContext&, Mode mode) : paths_(dir), mode_(mode) {
  throw Error("studio: not implemented yet");
}
Studio::~Studio() = default;
void Studio::submit(const nlohmann::json&) {}
bool Studio::snapshot(Document&) const { return false; }
void Studio::replay(const std::string&, const std::function<void(const nlohmann::json&)>&) {}
void Studio::replay(const nlohmann::json&, const std::function<void(const nlohmann::json&)>&) {}
void Studio::wait_idle() {}

}  // namespace chiaro::studio
