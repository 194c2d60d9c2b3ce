#pragma once
// Loading the inputs of an editing session from files (mesh, cage, annotations, weights) and
// running commands that need files (save). Shared by every front end.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "semcage/core/cage_check.h"
#include "semcage/core/edit_session.h"
#include "semcage/io/mesh_io.h"
#include "semcage/io/weights_io.h"

namespace semcage::io {

struct ProjectPaths {
  std::string mesh;
  std::string cage;
  std::string annotations;  ///< optional: empty for none
  std::string weights;      ///< optional: empty to compute mean value coordinates
};

/// The generalized barycentric coordinates computed when no weights file is given.
enum class CoordinateType { MeanValue, Green, Harmonic };
/// The coordinate type `name` spells: "mvc" / "green" / "harmonic" (as the command line spells
/// them); nullopt for anything else. Throws nothing.
std::optional<CoordinateType> parse_coordinate_type(const std::string& name);
/// The command line's spelling of `type`: "mvc", "green", "harmonic" (a static string). Throws nothing.
const char* coordinate_type_name(CoordinateType type);

struct Project {
  ProjectPaths paths;
  Mesh mesh, cage;
  MeshReadInfo mesh_info, cage_info;
  MeshSource mesh_source;  ///< the mesh file's other attributes, for writing the edited asset whole
  std::optional<AnnotationFile> annotations;
  PartHierarchy parts;
  WeightsData weights;
  bool weights_computed = false;  ///< true when no weights file was given
  /// What was computed when weights_computed (and the harmonic grid's resolution); a session
  /// records it, since the same cage states give another mesh with other coordinates.
  std::optional<CoordinateType> coordinates;
  int harmonic_resolution = 0;
  CageReport cage_report;
  EnclosureReport enclosure;
  std::vector<std::string> notes;  ///< what the loader inferred or warns about
};

struct LoadOptions {
  unsigned threads = 0;
  CoordinateType coordinates = CoordinateType::MeanValue;
  int harmonic_resolution = 64;  ///< grid cells along the cage's longest side (harmonic only)
  /// How the session stores W: unset keeps a weights file's own storage and computes doubles;
  /// float halves the memory; sparse keeps |w| >= sparse_epsilon (rows renormalised). Computed
  /// mean value coordinates in float or sparse form are made block by block, never as a whole
  /// dense double matrix.
  std::optional<WeightStorage> storage;
  double sparse_epsilon = 1e-3;
  std::function<void(std::int64_t, std::int64_t)> progress;  ///< weights computation progress
};

/// Reads and checks everything: the mesh (V #V by 3, F #F by 3) and cage (#C by 3, #F_C by 3),
/// the annotations (their triangle order detected) and parts, and the weights: the file's, or
/// those `options` ask for computed (W #V by #C; Green coordinates add face weights #V by #F_C).
///   paths    the inputs; annotations and weights may be empty
///   options  threads, the coordinates to compute, their storage, progress
/// Throws InputError naming the file (and line) for unreadable or invalid input: a mesh or cage
/// the readers refuse, a cage with fewer than 4 vertices or faces, weights that do not fit the
/// mesh and cage, Green or harmonic coordinates asked for on a defective cage, weights that would
/// not fit in memory. A cage with defects or one that leaves mesh vertices outside is reported in
/// cage_report / enclosure / notes, not thrown: the user decides.
Project load_project(const ProjectPaths& paths, const LoadOptions& options = {});

/// The editing session of a project: its mesh, cage, weights (and Green coordinates' face
/// weights, shared, not copied) and parts. Throws std::invalid_argument (from EditSession) when
/// the weights do not fit the mesh and cage, which a loaded project never has.
std::unique_ptr<EditSession> make_session(const Project& project);

/// Where front ends keep what they make between runs (the editor's autosaves and generated
/// cages, the voice enrolment): $XDG_STATE_HOME/semcage, else ~/.local/state/semcage, else
/// semcage in the temporary directory. Creates nothing. Throws std::filesystem::filesystem_error
/// only when neither variable is set and there is no temporary directory.
std::string default_state_dir();

/// The file stem of a path: "data/hand.obj" -> "hand". Throws nothing but std::bad_alloc.
std::string file_stem(const std::string& path);

/// Throws InputError (naming `source`:`line` when `source` is given, else `path`) when `path` is
/// one of the project's `inputs`, under any name (a link, another spelling): an output written
/// there would replace what the project -- and every session saved of it -- is loaded from.
void check_not_an_input(const std::string& path, const ProjectPaths& inputs, const std::string& source = "",
                        std::size_t line = 0);

/// Writes the session's deformed mesh to `path` (what: Mesh; Morph: the rest glTF with the edit as
/// a morph target; MeshAndCage: the deformed glTF with the cage as a node), keeping the mesh file's
/// other attributes (MeshSource) and, in a glTF, the project's parts. Throws InputError(path) for
/// a morph target or cage node asked of another format, std::runtime_error for a failed write.
void save_mesh(const std::string& path, const EditSession& session, const Project& project,
               SaveWhat what = SaveWhat::Mesh);

/// Runs one command on the session; save commands write files from the session's state (mesh
/// and cage by extension, annotations with their triangle ids unchanged, weights), never over
/// an input.
///   session  the session made from `project` (make_session)
///   project  its inputs (save refuses to write over them; annotations and weights to save)
///   command  a parsed command (parse_command)
///   source, line  where the command came from, for messages ("<command>", 0: no line)
/// Returns what the session reports. Throws InputError(source, line, ...) for commands that
/// cannot apply (EditSession::apply), a save over an input or of annotations never loaded, and
/// write failures.
CommandResult run_command(EditSession& session, const Project& project, const Command& command,
                          const std::string& source = "<command>", std::size_t line = 0);

/// Runs the edit script at `path` line by line (blank lines and '#' comments skipped) as
/// run_command, calling `on_result` (optional) with the line number and result after each
/// command. Stops at the first line that fails by throwing its InputError (which names the script
/// and line); the edits before it stay applied, so the user's work is kept. Throws
/// InputError(path) when the script cannot be opened. Returns the number of commands run.
std::size_t run_script(EditSession& session, const Project& project, const std::string& path,
                       const std::function<void(std::size_t line, const CommandResult&)>& on_result = {});

}  // namespace semcage::io
