#pragma once
// Saved editing sessions (`.semcage`, JSON): the inputs, the level, thresholds, selection and the
// whole undo history with its cage states, so that reopening gives back exactly the working state
// (and autosave loses nothing).
//
//   {"semcage_session": 1, "mesh": "...", "cage": "...", "annotations": "...", "weights": "...",
//    "level": 1, "threshold": 0.57, "part_thresholds": [[3, 0.2]], "selection": [1, 5],
//    "history": [{"label": "load", "cage": [x0, y0, z0, x1, ...]}, ...], "position": 2,
//    "view": {"cage": true, "control_points": true}, "coordinates": "green"}
//
// Paths are stored as given (absolute when saved by the editor). "coordinates" (with
// "harmonic_resolution" for harmonic ones) names what was computed when no weights file was
// given: the same cage states give another mesh with other coordinates, so a session is only
// restored onto what it was edited with. Sessions written before it was recorded have none and
// are not checked.

#include <string>

#include "semcage/core/edit_session.h"
#include "semcage/io/project.h"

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
  std::string coordinates;      ///< "mvc", "green", "harmonic" when computed; empty: a weights file, or not recorded
  int harmonic_resolution = 0;  ///< harmonic coordinates' grid (cells along the cage's longest side)
};

/// The state of `session`, made from `project` (its paths and the coordinates it computed): level,
/// thresholds, selection, view and the whole history (cage states #C by 3). Throws nothing but
/// std::bad_alloc.
SessionFile capture_session(const EditSession& session, const Project& project);
/// Applies a saved state to a session freshly made from `project`, loaded from the same inputs.
///   file    the saved state (read_session)
///   source  the session file, as messages name it
/// Throws InputError (naming `source`) when it does not fit: other coordinates, other cage size,
/// part or control point out of range; the session is left as it was.
void restore_session(EditSession& session, const Project& project, const SessionFile& file, const std::string& source);

/// The load options that give back what `file` was edited with: its coordinates (and harmonic
/// grid) where it records them, `options` otherwise. Throws nothing.
LoadOptions session_load_options(const SessionFile& file, LoadOptions options);
/// What reopening `file` loads, filled in where a front end's command line left it out: the
/// session's inputs when `paths` names no mesh, its coordinates unless `coordinates_given`.
/// The one rule the editor and semcage-vr share. Changes `paths` and `options` in place; throws
/// nothing.
void adopt_session(const SessionFile& file, ProjectPaths& paths, LoadOptions& options, bool coordinates_given);

/// Writes `file` to `path` atomically (to path + ".tmp", then renamed). Throws std::runtime_error
/// naming the temporary file when it cannot be opened or written, std::filesystem::filesystem_error
/// when the rename fails.
void write_session(const std::string& path, const SessionFile& file);
/// Reads the session at `path`. Throws InputError(path) naming what is wrong: a file that cannot
/// be opened, malformed JSON, another format or version, missing or mistyped fields, unknown
/// coordinates, a harmonic resolution outside [4, 1024], a history entry that is not x y z triples.
SessionFile read_session(const std::string& path);

}  // namespace semcage::io
