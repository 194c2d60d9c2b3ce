#pragma once
// The editing session: a mesh bound to a cage by weights, its parts, the selection of control
// points, the edits and their history (Scalas et al. 2020, §4.2.3 and §4.4). Every front end
// drives one of these with Commands; the deformed mesh is W * C after every edit.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "semcage/core/command.h"
#include "semcage/core/control_points.h"
#include "semcage/core/selection_deformer.h"
#include "semcage/core/weight_matrix.h"
#include "semcage/core/mean_value_coordinates.h"
#include "semcage/core/mesh.h"
#include "semcage/core/parts.h"

namespace semcage {

/// Pure geometric edits of cage positions C (#C by 3); `selected` lists cage vertex indices.
/// Translation by d.
void translate_points(MatrixX3d& C, const std::vector<int>& selected, const Eigen::Vector3d& d);
/// The rotation taking direction a_s to a_e: axis a_s x a_e, angle between them (identity when
/// they are parallel; a half turn about a perpendicular axis when opposite).
Eigen::Matrix3d rotation_between(const Eigen::Vector3d& a_s, const Eigen::Vector3d& a_e);
/// p -> centre + M (p - centre) for the selected rows.
void transform_points(MatrixX3d& C, const std::vector<int>& selected, const Eigen::Matrix3d& M,
                      const Eigen::Vector3d& centre);
/// Scaling by s along a unit axis: I + (s - 1) a a^T.
Eigen::Matrix3d stretch_matrix(double s, const Eigen::Vector3d& axis);

/// What `hide` and `show` have switched.
struct ViewState {
  bool cage_visible = true;
  bool control_points_visible = true;
  bool texture_visible = true;  ///< the asset's own look where it has one; false: the part colours
};

/// What the front end hovers: a control point, a part, or nothing.
struct Hover {
  enum class Kind { None, Point, Part } kind = Kind::None;
  int index = -1;  ///< control point or part index; -1 for None
};

/// One state of the history: the command that led to it and the cage it left.
struct HistoryEntry {
  std::string label;     ///< the command's text
  MatrixX3d cage;        ///< cage positions after it
  std::uint64_t id = 0;  ///< unique within its session (set by the session; not saved): which state this is
};

/// The outcome of one command, for display ("selected 9 control points of Index finger").
struct CommandResult {
  std::string message;
  bool geometry_changed = false;
};

/// One model being edited (see the top of this file); front ends drive it with apply() and preview().
class EditSession {
public:
  /// `weights` is #V by #C for mesh (V #V by 3) and cage (#C by 3). The threshold starts at the
  /// authors' automatic value. Throws std::invalid_argument when the sizes do not fit.
  EditSession(Mesh rest_mesh, Mesh rest_cage, WeightMatrix weights, PartHierarchy parts);

  /// Green coordinates (core/green_coordinates.h): `weights` was their vertex part phi, and
  /// `psi` (#V by #F of the rest cage) is their face part; from now on the deformed mesh is
  /// phi C + psi (s N(C)), every edit and preview included. A preview of the selection costs
  /// O(#V) for phi and #V x (faces touching the selection) for psi -- only those faces' terms
  /// change; of the whole model, the full product. Control points are still chosen by phi.
  /// Throws std::invalid_argument when the sizes do not fit. Meant to be called right after
  /// construction (a preview in progress is cancelled).
  void set_face_weights(WeightMatrix psi);
  bool has_face_weights() const { return !psi_.empty(); }    ///< set_face_weights was called
  const WeightMatrix& face_weights() const { return psi_; }  ///< empty without Green coordinates

  /// Applies one command. Save commands are not the core's business (it does no I/O): they
  /// throw std::logic_error here; front ends run them through io::run_command (and the command
  /// line's scripts through io::run_script), in semcage/io/project.h. Throws
  /// InputError(source, line, ...) for commands that cannot apply: unknown or ambiguous part
  /// (naming the parts that exist or match), index out of range, empty selection, nothing to undo.
  CommandResult apply(const Command& command, const std::string& source = "<command>", std::size_t line = 0);

  // Interactive edits (mouse drags, gestures, the wheel): each frame shows the edit from where
  // it began, and the whole interaction ends as one command in the history.
  /// Shows `command` (translate, rotate, scale or stretch) applied to the state at which the
  /// preview began, without a history entry, in O(#V) whatever the cage size (see
  /// SelectionDeformer; the first call, and a change of the points it moves, costs #V x |S|).
  /// The first call begins the preview. Throws InputError as apply() does (e.g. empty selection).
  CommandResult preview(const Command& command, const std::string& source = "<command>", std::size_t line = 0);
  /// Applies the last previewed command as one edit, from the state where the preview began
  /// (the exact product, one history entry). Nothing happens when no preview is on.
  CommandResult commit_preview();
  /// Returns to the state at which the preview began.
  void cancel_preview();
  bool previewing() const { return previewing_; }  ///< a preview is on
  // While a preview is on, apply() of `undo` cancels it (the edit in progress is what the user
  // takes back); any other command commits it first. go_to() and restore_history() cancel it.

  // Views of the state. All matrices are kept current after every command.
  const Mesh& rest_mesh() const { return rest_mesh_; }
  const Mesh& rest_cage() const { return rest_cage_; }
  const WeightMatrix& weights() const { return W_; }  ///< #V by #C (phi with Green coordinates)
  const PartHierarchy& parts() const { return parts_; }
  const MatrixX3d& cage_positions() const { return C_; }     ///< #C by 3, current
  const MatrixX3d& deformed_vertices() const { return V_; }  ///< #V by 3, W * C
  /// Copies: the deformed vertices and the current cage, each with its rest faces.
  Mesh deformed_mesh() const { return {V_, rest_mesh_.F}; }
  Mesh deformed_cage() const { return {C_, rest_cage_.F}; }
  const std::vector<int>& selection() const { return selection_; }  ///< ascending cage indices
  int level() const { return level_; }  ///< the level shown: a depth of the part hierarchy (root 0)
  const Thresholds& thresholds() const { return thresholds_; }
  double automatic_threshold() const { return auto_threshold_; }  ///< the authors' value for these weights
  const ViewState& view() const { return view_; }
  /// Control points of a part (in [0, #parts)) at its current threshold, ascending.
  std::vector<int> control_points_of(int part) const;
  const Eigen::MatrixXd& influence() const { return influence_; }  ///< #parts by #C

  // History: history()[0] is the rest state; history_position() the current one.
  const std::vector<HistoryEntry>& history() const { return history_; }
  std::size_t history_position() const { return position_; }
  /// The current history entry's id: unchanged by undo then redo, new for every edit (also one
  /// made after an undo, at the same position), so "saved" and "autosaved" can be kept by it.
  std::uint64_t state_id() const { return history_[position_].id; }
  bool can_undo() const { return position_ > 0; }
  bool can_redo() const { return position_ + 1 < history_.size(); }

  /// Replaces the history (entries[0] must be the rest state) and moves to `position`, as when a
  /// saved session is reopened. Throws std::invalid_argument when the sizes do not fit the cage.
  void restore_history(std::vector<HistoryEntry> entries, std::size_t position);
  /// Moves through the history to `position` (as repeated undo / redo). Throws std::invalid_argument
  /// when there is no such entry.
  void go_to(std::size_t position);

  /// What the front end hovers: the target of `select` and `discard` without an object.
  void set_hover(Hover hover) { hover_ = hover; }
  const Hover& hover() const { return hover_; }

  /// Resolves a part reference to one part, preferring a unique match at the current level.
  /// Throws InputError(source, line, ...) listing the candidates when it is ambiguous or unknown.
  int resolve_part(const std::string& reference, const std::string& source, std::size_t line) const;

private:
  void commit(const std::string& label);
  void update_deformation();
  void select(const std::vector<int>& points, bool add);
  std::vector<int> target_points(const Command& c, const std::string& source, std::size_t line,
                                 std::string* what) const;
  /// The control points an edit command moves and the affine map p -> M p + t it moves them by,
  /// for cage C and deformed vertices V.
  struct AffineEdit {
    std::vector<int> points;
    bool all = false;
    Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
  };
  AffineEdit affine_edit(const Command& c, const MatrixX3d& C, const MatrixX3d& V, const std::string& source,
                         std::size_t line) const;
  static void move_points(MatrixX3d& C, const AffineEdit& e);
  void prepare_green_preview(const std::vector<int>& points);

  Mesh rest_mesh_, rest_cage_;
  WeightMatrix W_;
  WeightMatrix psi_;  ///< Green coordinates' face weights (shared with the caller's), or empty
  PartHierarchy parts_;
  Eigen::MatrixXd influence_;
  double auto_threshold_ = 0.0;
  Thresholds thresholds_;
  MatrixX3d C_, V_;
  std::vector<int> selection_;
  int level_ = 1;
  ViewState view_;
  Hover hover_;
  std::vector<HistoryEntry> history_;
  std::size_t position_ = 0;
  std::uint64_t next_id_ = 1;

  bool previewing_ = false;
  Command preview_command_;
  MatrixX3d anchor_C_, anchor_V_;  ///< the state where the preview began
  SelectionDeformer deformer_;
  std::vector<int> deformer_points_;  ///< what deformer_ was prepared for
  bool deformer_all_ = false;
  // Green previews: the cage faces touching the selection, their columns of psi and their face
  // terms at the anchor; the other faces' terms do not change while the selection moves.
  std::vector<int> green_faces_;
  Eigen::MatrixXd green_psi_;
  MatrixX3d green_anchor_terms_;
};

}  // namespace semcage
