// chiaro studio — what the tables of actions say about each action. Each workspace has one
// table (studio.cpp: the pattern workspace's, material_workspace.cpp: the material's) of
// {name, handler, undo kind, replay rule, one line of doc}; the studio dispatches through it,
// the log reader checks names against it, and tests/studio_model_test.cpp checks that
// docs/studio.md lists exactly its actions with their undo steps. Studio::actions() and
// MaterialWorkspace::actions() give these columns (the handlers are private).
#pragma once

#include <string_view>
#include <vector>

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

/// The ActionInfo of a row of a table of actions: the row itself, or its `info` member (a
/// workspace's rows add their own columns: the handler, ...).
inline const ActionInfo& info_of(const ActionInfo& row) { return row; }
template <class Row>
const ActionInfo& info_of(const Row& row) {
  return row.info;
}

/// The row of a table of actions named `name`, or null: the one lookup that the dispatch,
/// the log reader and is_action share.
template <class Row>
const Row* find_action(const std::vector<Row>& rows, std::string_view name) {
  for (const Row& row : rows) {
    if (info_of(row).name == name) return &row;
  }
  return nullptr;
}

/// The `info` column of a table of actions (Studio::actions(), MaterialWorkspace::actions()).
template <class Row>
std::vector<ActionInfo> action_infos(const std::vector<Row>& rows) {
  std::vector<ActionInfo> infos;
  infos.reserve(rows.size());
  for (const Row& row : rows) infos.push_back(row.info);
  return infos;
}

}  // namespace chiaro::studio
