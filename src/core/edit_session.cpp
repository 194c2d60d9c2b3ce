#include "semcage/core/edit_session.h"

#include "semcage/core/green_coordinates.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "semcage/core/error.h"

namespace semcage {

void translate_points(MatrixX3d& C, const std::vector<int>& selected, const Eigen::Vector3d& d) {
  for (const int j : selected) C.row(j) += d.transpose();
}

Eigen::Matrix3d rotation_between(const Eigen::Vector3d& a_s, const Eigen::Vector3d& a_e) {
  const Eigen::Vector3d s = a_s.stableNormalized(), e = a_e.stableNormalized();  // |a|^2 may overflow
  const Eigen::Vector3d axis = s.cross(e);
  const double sin_angle = axis.norm(), cos_angle = s.dot(e);
  if (sin_angle > 1e-12)
    return Eigen::AngleAxisd(std::atan2(sin_angle, cos_angle), axis / sin_angle).toRotationMatrix();
  if (cos_angle > 0.0) return Eigen::Matrix3d::Identity();
  // Opposite axes: any perpendicular axis gives the half turn; take the most stable one.
  Eigen::Vector3d perp = s.unitOrthogonal();
  return Eigen::AngleAxisd(std::numbers::pi, perp).toRotationMatrix();
}

void transform_points(MatrixX3d& C, const std::vector<int>& selected, const Eigen::Matrix3d& M,
                      const Eigen::Vector3d& centre) {
  for (const int j : selected) {
    const Eigen::Vector3d p = C.row(j).transpose();
    C.row(j) = (centre + M * (p - centre)).transpose();
  }
}

Eigen::Matrix3d stretch_matrix(double s, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d a = axis.stableNormalized();
  return Eigen::Matrix3d::Identity() + (s - 1.0) * a * a.transpose();
}

EditSession::EditSession(Mesh rest_mesh, Mesh rest_cage, WeightMatrix weights, PartHierarchy parts)
    : rest_mesh_(std::move(rest_mesh)),
      rest_cage_(std::move(rest_cage)),
      W_(std::move(weights)),
      parts_(std::move(parts)) {
  if (W_.rows() != rest_mesh_.num_vertices() || W_.cols() != rest_cage_.num_vertices())
    throw std::invalid_argument("EditSession: weights are " + std::to_string(W_.rows()) + " by " +
                                std::to_string(W_.cols()) + ", mesh has " + std::to_string(rest_mesh_.num_vertices()) +
                                " vertices, cage " + std::to_string(rest_cage_.num_vertices()));
  influence_ = part_influence(W_, parts_);
  auto_threshold_ = semcage::automatic_threshold(W_);
  thresholds_.global = auto_threshold_;
  thresholds_.per_part.assign(parts_.parts.size(), std::nullopt);
  level_ = std::min(1, parts_.max_level());
  C_ = rest_cage_.V;
  update_deformation();
  history_.push_back({"load", C_, next_id_++});
}

void EditSession::update_deformation() {
  V_ = W_ * C_;
  if (!psi_.empty()) V_.noalias() += psi_.multiply(green_face_terms(rest_cage_, C_));
}

void EditSession::set_face_weights(WeightMatrix psi) {
  if (psi.rows() != rest_mesh_.num_vertices() || psi.cols() != rest_cage_.num_faces())
    throw std::invalid_argument("EditSession: face weights are " + std::to_string(psi.rows()) + " by " +
                                std::to_string(psi.cols()) + ", mesh has " + std::to_string(rest_mesh_.num_vertices()) +
                                " vertices, cage " + std::to_string(rest_cage_.num_faces()) + " faces");
  if (previewing_) cancel_preview();
  psi_ = std::move(psi);
  update_deformation();
  deformer_ = SelectionDeformer{};
}

void EditSession::commit(const std::string& label) {
  history_.resize(position_ + 1);  // a new edit drops the redo branch
  history_.push_back({label, C_, next_id_++});
  position_ = history_.size() - 1;
  update_deformation();
}

void EditSession::restore_history(std::vector<HistoryEntry> entries, std::size_t position) {
  if (entries.empty() || position >= entries.size())
    throw std::invalid_argument("restore_history: position " + std::to_string(position) + " outside " +
                                std::to_string(entries.size()) + " entries");
  for (const auto& e : entries)
    if (e.cage.rows() != rest_cage_.num_vertices())
      throw std::invalid_argument("restore_history: entry '" + e.label + "' has " + std::to_string(e.cage.rows()) +
                                  " control points, the cage " + std::to_string(rest_cage_.num_vertices()));
  if (previewing_) cancel_preview();
  history_ = std::move(entries);
  for (HistoryEntry& e : history_) e.id = next_id_++;  // states of this session from now on
  go_to(position);
}

void EditSession::go_to(std::size_t position) {
  if (previewing_) cancel_preview();
  if (position >= history_.size()) throw std::invalid_argument("go_to: no history entry " + std::to_string(position));
  position_ = position;
  C_ = history_[position_].cage;
  update_deformation();
}

std::vector<int> EditSession::control_points_of(int part) const {
  return control_points(influence_, part, thresholds_.of(part));
}

int EditSession::resolve_part(const std::string& reference, const std::string& source, std::size_t line) const {
  const std::vector<int> matches = find_parts(parts_, reference);
  auto describe = [&](int p) {
    const Part& part = parts_.parts[static_cast<std::size_t>(p)];
    return "#" + std::to_string(p) + " " + part.path + " (level " + std::to_string(part.level) + ")";
  };
  if (matches.size() == 1) return matches[0];
  if (matches.empty()) {
    std::ostringstream s;
    s << "no part '" << reference << "'; parts are: ";
    for (std::size_t p = 0; p < parts_.parts.size(); ++p) s << (p ? ", " : "") << describe(static_cast<int>(p));
    throw InputError(source, line, s.str());
  }
  std::vector<int> at_level;
  for (const int p : matches)
    if (parts_.parts[static_cast<std::size_t>(p)].level == level_) at_level.push_back(p);
  if (at_level.size() == 1) return at_level[0];
  std::ostringstream s;
  s << "part '" << reference << "' is ambiguous: " << matches.size() << " parts match (";
  for (std::size_t k = 0; k < matches.size(); ++k) s << (k ? ", " : "") << describe(matches[k]);
  const std::string& tag = parts_.parts[static_cast<std::size_t>(matches[0])].tag;
  s << "); name one as '" << tag << "[k]' (k from 1), by path, or by '#index'";
  throw InputError(source, line, s.str());
}

std::vector<int> EditSession::target_points(const Command& c, const std::string& source, std::size_t line,
                                            std::string* what) const {
  const auto nc = static_cast<int>(rest_cage_.num_vertices());
  switch (c.target) {
    case Target::Point:
      if (c.point >= nc)
        throw InputError(source, line,
                         "control point " + std::to_string(c.point) + " out of range (the cage has " +
                             std::to_string(nc) + " control points, 0.." + std::to_string(nc - 1) + ")");
      *what = "control point " + std::to_string(c.point);
      return {c.point};
    case Target::Part: {
      const int p = resolve_part(c.part, source, line);
      *what = "the control points of " + parts_.parts[static_cast<std::size_t>(p)].path;
      return control_points_of(p);
    }
    case Target::All: {
      std::vector<int> all(static_cast<std::size_t>(nc));
      for (int j = 0; j < nc; ++j) all[static_cast<std::size_t>(j)] = j;
      *what = "all control points";
      return all;
    }
    case Target::Hovered:
      if (hover_.kind == Hover::Kind::Point) {
        *what = "control point " + std::to_string(hover_.index);
        return {hover_.index};
      }
      if (hover_.kind == Hover::Kind::Part) {
        *what = "the control points of " + parts_.parts[static_cast<std::size_t>(hover_.index)].path;
        return control_points_of(hover_.index);
      }
      throw InputError(source, line,
                       "nothing is hovered: look or point at a part or a control point, "
                       "or name one ('select part NAME', 'select point N')");
    default:
      throw std::logic_error("bad selection target");
  }
}

void EditSession::select(const std::vector<int>& points, bool add) {
  std::vector<int> out;
  if (add)
    std::set_union(selection_.begin(), selection_.end(), points.begin(), points.end(), std::back_inserter(out));
  else
    std::set_difference(selection_.begin(), selection_.end(), points.begin(), points.end(), std::back_inserter(out));
  selection_ = std::move(out);
}

CommandResult EditSession::apply(const Command& c, const std::string& source, std::size_t line) {
  if (previewing_) {
    if (c.kind == CommandKind::Undo) {
      cancel_preview();
      return {"cancelled the edit in progress", true};
    }
    if (c.kind != CommandKind::Stop) commit_preview();
  }
  const std::string label = to_string(c);
  switch (c.kind) {
    case CommandKind::Select:
    case CommandKind::Discard: {
      std::string what;
      const std::vector<int> pts = target_points(c, source, line, &what);
      const std::size_t before = selection_.size();
      select(pts, c.kind == CommandKind::Select);
      const std::size_t changed = before > selection_.size() ? before - selection_.size() : selection_.size() - before;
      return {(c.kind == CommandKind::Select ? "selected " : "discarded ") + what + ": " + std::to_string(changed) +
                  " changed, " + std::to_string(selection_.size()) + " selected",
              false};
    }
    case CommandKind::Level:
      if (c.level > parts_.max_level())
        throw InputError(source, line,
                         "level " + std::to_string(c.level) + " does not exist (levels 0.." +
                             std::to_string(parts_.max_level()) + ")");
      level_ = c.level;
      return {"level " + std::to_string(level_), false};
    case CommandKind::NextLevel:
      level_ = std::min(level_ + 1, parts_.max_level());
      return {"level " + std::to_string(level_), false};
    case CommandKind::PreviousLevel:
      level_ = std::max(level_ - 1, 0);
      return {"level " + std::to_string(level_), false};
    case CommandKind::Threshold: {
      const double tau = c.automatic ? auto_threshold_ : c.value;
      if (c.target == Target::Part) {
        const int p = resolve_part(c.part, source, line);
        thresholds_.per_part[static_cast<std::size_t>(p)] = c.automatic ? std::nullopt : std::optional<double>(tau);
        return {"threshold of " + parts_.parts[static_cast<std::size_t>(p)].path + " " +
                    (c.automatic ? "follows the global one" : std::to_string(tau)),
                false};
      }
      thresholds_.global = tau;
      return {"threshold " + std::to_string(tau), false};
    }
    case CommandKind::Translate:
    case CommandKind::Rotate:
    case CommandKind::Scale:
    case CommandKind::Stretch: {
      const AffineEdit e = affine_edit(c, C_, V_, source, line);
      move_points(C_, e);
      commit(label);
      if (c.kind == CommandKind::Translate)
        return {"translated " + std::to_string(e.points.size()) + " control points", true};
      if (c.kind == CommandKind::Rotate)
        return {"rotated " + std::to_string(e.points.size()) + " control points", true};
      return {e.all ? "scaled the model" : "scaled the selection", true};
    }
    case CommandKind::Undo:
      if (!can_undo()) throw InputError(source, line, "nothing to undo");
      C_ = history_[--position_].cage;
      update_deformation();
      return {"undid " + history_[position_ + 1].label, true};
    case CommandKind::Redo:
      if (!can_redo()) throw InputError(source, line, "nothing to redo");
      C_ = history_[++position_].cage;
      update_deformation();
      return {"redid " + history_[position_].label, true};
    case CommandKind::Reset:
      C_ = rest_cage_.V;
      commit(label);
      return {"reset the cage to its rest pose", true};
    case CommandKind::Show:
    case CommandKind::Hide: {
      const bool show = c.kind == CommandKind::Show;
      (c.view == ViewItem::Cage            ? view_.cage_visible
       : c.view == ViewItem::ControlPoints ? view_.control_points_visible
                                           : view_.texture_visible) = show;
      return {label, false};
    }
    case CommandKind::Stop:
      return {"stop", false};
    case CommandKind::Save:
      throw std::logic_error("EditSession::apply: save is run by the front end (io::run_command)");
  }
  return {};
}

EditSession::AffineEdit EditSession::affine_edit(const Command& c, const MatrixX3d& C, const MatrixX3d& V,
                                                 const std::string& source, std::size_t line) const {
  AffineEdit e;
  const bool model = (c.kind == CommandKind::Scale || c.kind == CommandKind::Stretch) && c.target != Target::Selection;
  if (model) {
    e.all = true;
    e.points.resize(static_cast<std::size_t>(C.rows()));
    for (std::size_t j = 0; j < e.points.size(); ++j) e.points[j] = static_cast<int>(j);
  } else {
    if (selection_.empty())
      throw InputError(source, line, "nothing is selected: select control points first ('" + to_string(c) + "')");
    e.points = selection_;
  }
  // About a centre q: p -> q + M (p - q), that is M p + (q - M q).
  auto about = [&](const Eigen::Matrix3d& M, const Eigen::Vector3d& q) {
    e.M = M;
    e.t = q - M * q;
  };
  auto centroid = [&] {
    Eigen::Vector3d q = Eigen::Vector3d::Zero();
    for (const int j : e.points) q += C.row(j).transpose();
    return Eigen::Vector3d(q / static_cast<double>(e.points.size()));
  };
  switch (c.kind) {
    case CommandKind::Translate:
      e.t = c.a;
      break;
    case CommandKind::Rotate:
      about(rotation_between(c.a, c.b), centroid());
      break;
    case CommandKind::Scale:
    case CommandKind::Stretch: {
      const Eigen::Matrix3d M = c.kind == CommandKind::Scale ? Eigen::Matrix3d(c.value * Eigen::Matrix3d::Identity())
                                                             : stretch_matrix(c.value, c.a);
      // The whole model about the deformed mesh's centroid: moving every cage vertex by the map
      // moves the mesh the same way because each row of W sums to 1.
      about(M, model ? surface_centroid({V, rest_mesh_.F}) : centroid());
      break;
    }
    default:
      throw InputError(source, line, "'" + to_string(c) + "' is not an edit of the shape");
  }
  // Values at the edge of double's range (scale 1e300, twice) would put inf or NaN into the
  // cage and from there into every vertex: refused, the session unchanged.
  bool finite = e.M.allFinite() && e.t.allFinite();
  for (std::size_t k = 0; finite && k < e.points.size(); ++k)
    finite = (e.M * C.row(e.points[k]).transpose() + e.t).allFinite();
  if (!finite)
    throw InputError(
        source, line,
        "'" + to_string(c) + "' would move control points beyond the range of numbers (a value too large)");
  return e;
}

void EditSession::move_points(MatrixX3d& C, const AffineEdit& e) {
  for (const int j : e.points) C.row(j) = (e.M * C.row(j).transpose() + e.t).transpose();
}

CommandResult EditSession::preview(const Command& c, const std::string& source, std::size_t line) {
  const bool starting = !previewing_;
  const AffineEdit e = affine_edit(c, starting ? C_ : anchor_C_, starting ? V_ : anchor_V_, source, line);
  if (starting) {
    anchor_C_ = C_;
    anchor_V_ = V_;
    previewing_ = true;
  }
  const bool green = !psi_.empty();
  if (green && e.all) {  // the whole cage: every face term changes, so the full product
    C_ = anchor_C_;
    move_points(C_, e);
    update_deformation();
    preview_command_ = c;
    return {"", true};
  }
  if (!deformer_.prepared() || starting || e.all != deformer_all_ || (!e.all && e.points != deformer_points_)) {
    // Green coordinates: anchor_V_ holds psi's terms too, so the deformer's fixed part R keeps
    // those of the faces that do not move; the moving faces are added below.
    if (e.all)
      deformer_.prepare_all(anchor_V_);
    else
      deformer_.prepare(W_, anchor_C_, e.points, anchor_V_);
    deformer_all_ = e.all;
    deformer_points_ = e.points;
    if (green) prepare_green_preview(e.points);
  }
  C_ = anchor_C_;
  move_points(C_, e);
  deformer_.deform(e.M, e.t, V_);
  if (green && !green_faces_.empty()) {
    const MatrixX3d terms = green_face_terms(rest_cage_, C_);
    MatrixX3d change(static_cast<Eigen::Index>(green_faces_.size()), 3);
    for (std::size_t k = 0; k < green_faces_.size(); ++k)
      change.row(static_cast<Eigen::Index>(k)) =
          terms.row(green_faces_[k]) - green_anchor_terms_.row(static_cast<Eigen::Index>(k));
    V_.noalias() += green_psi_ * change;
  }
  preview_command_ = c;
  return {"", true};
}

void EditSession::prepare_green_preview(const std::vector<int>& points) {
  std::vector<char> moving(static_cast<std::size_t>(rest_cage_.num_vertices()), 0);
  for (const int j : points) moving[static_cast<std::size_t>(j)] = 1;
  green_faces_.clear();
  for (Eigen::Index f = 0; f < rest_cage_.num_faces(); ++f)
    if (moving[rest_cage_.F(f, 0)] || moving[rest_cage_.F(f, 1)] || moving[rest_cage_.F(f, 2)])
      green_faces_.push_back(static_cast<int>(f));
  const MatrixX3d terms = green_face_terms(rest_cage_, anchor_C_);
  const auto n = static_cast<Eigen::Index>(green_faces_.size());
  green_psi_.resize(psi_.rows(), n);
  green_anchor_terms_.resize(n, 3);
  for (Eigen::Index k = 0; k < n; ++k) {
    green_psi_.col(k) = psi_.col(green_faces_[static_cast<std::size_t>(k)]);
    green_anchor_terms_.row(k) = terms.row(green_faces_[static_cast<std::size_t>(k)]);
  }
}

CommandResult EditSession::commit_preview() {
  if (!previewing_) return {};
  cancel_preview();
  return apply(preview_command_, "<preview>", 0);
}

void EditSession::cancel_preview() {
  if (!previewing_) return;
  previewing_ = false;
  C_ = anchor_C_;
  V_.swap(anchor_V_);
}

}  // namespace semcage
