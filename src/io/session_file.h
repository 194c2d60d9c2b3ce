#pragma once
// Saved editing sessions (`.semcage`, JSON): the inputs, the level, thresholds, selection and the
// whole undo history with its cage states, so that reopening gives back exactly the working state
// (and autosave loses nothing).
//
//   {"semcage_session": 1, "mesh": "...", "cage": "...", "annotations": "...", "weights": "...",
//    "level": 1, "threshold": 0.57, "part_thresholds": [[3, 0.2]], "selection": [1, 5],
//    "history": [{"label": "load", "cage": [x0, y0, z0, x1, ...]}, ...], "position": 2,
//    "view": {"cage": true, "control_points": true}}
//
// Paths are stored as given (absolute when saved by the editor).

#include <string>

#include "core/edit_session.h"
#include "io/project.h"

namespace semcage::io {

struct SessionFile {
  ProjectPaths paths;
  int level = 0;
  double threshold = 0.0;
  std::vector<std::pair<int, double>> part_thresholds;
  std::vector<int> selection;
  std::vector<HistoryEntry> history;
  std::size_t position = 0;
  ViewState view;
};

/// The state of `session` (loaded from `paths`).
SessionFile capture_session(const EditSession& session, const ProjectPaths& paths);
/// Applies a saved state to a session freshly created from the same inputs. Throws InputError
/// (naming `source`) when it does not fit: other cage size, part or control point out of range.
void restore_session(EditSession& session, const SessionFile& file, const std::string& source);

void write_session(const std::string& path, const SessionFile& file);  ///< atomically (temp + rename)
SessionFile read_session(const std::string& path);  ///< throws InputError naming the path and what is wrong

}  // namespace semcage::io
