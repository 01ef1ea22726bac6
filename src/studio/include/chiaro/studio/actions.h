// chiaro studio — what the tables of actions say about each action. Each workspace has one
// table (studio.cpp: the pattern workspace's, material_workspace.cpp: the material's) of
// {name, handler, undo kind, replay rule, one line of doc}; the studio dispatches through it,
// the log reader checks names against it, and tests/studio_model_test.cpp checks that
// docs/studio.md lists exactly its actions with their undo steps. Studio::actions() and
// MaterialWorkspace::actions() give these columns (the handlers are private).
#pragma once

#include <string_view>

namespace chiaro::studio {

/// What an action does to its workspace's undo history (docs/studio.md's "undo step" column).
enum class UndoKind {
  None,     ///< "–": no undo step
  Step,     ///< "yes": one undo step (docs/studio.md says where only when it changes something)
  Run,      ///< "the whole run is one step" (start)
  Clears,   ///< "clears the material undo" (mat_open)
  History,  ///< "–": undo and redo themselves, walking the history
};

/// How an action takes part in the action log and its replay.
enum class ReplayRule {
  Apply,       ///< applied by the model and logged (pause, resume, stop, undo …: only when they change something)
  Session,     ///< "open": logged at the start of each interactive session; applies nothing
  Recorded,    ///< "end": logged when a run ends by itself; a replay ends the run there unless its own criterion did
  ReplayOnly,  ///< "wait": for hand-written logs; never logged
  App,         ///< "view", "screenshot": the app's; logged, ignored by the model (a replay hands them to on_action)
};

struct ActionInfo {
  std::string_view name;
  UndoKind undo;
  ReplayRule replay;
  std::string_view doc;  ///< one line (docs/studio.md has the parameters)
};

}  // namespace chiaro::studio
