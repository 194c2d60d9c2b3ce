#include "semcage/core/cage_check.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <sstream>

#include "core/parallel.h"

namespace semcage {
namespace {

template <class T, class Fmt>
std::string list_some(const std::vector<T>& items, Fmt fmt, std::size_t max_items = 8) {
  std::ostringstream s;
  for (std::size_t i = 0; i < items.size() && i < max_items; ++i) s << (i ? ", " : "") << fmt(items[i]);
  if (items.size() > max_items) s << ", ... (" << items.size() - max_items << " more)";
  return s.str();
}

std::string edge_str(const Edge& e) { return std::to_string(e[0]) + "-" + std::to_string(e[1]); }

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

std::vector<std::string> CageReport::problems() const {
  std::vector<std::string> out;
  auto n = [](std::size_t k, const char* what) { return std::to_string(k) + " " + what; };
  if (!boundary_edges.empty())
    out.push_back("not closed: " + n(boundary_edges.size(), "boundary edge(s): ") +
                  list_some(boundary_edges, edge_str));
  if (!nonmanifold_edges.empty())
    out.push_back("not manifold: " + n(nonmanifold_edges.size(), "edge(s) shared by 3+ faces: ") +
                  list_some(nonmanifold_edges, edge_str));
  if (!nonmanifold_vertices.empty())
    out.push_back("not manifold: " + n(nonmanifold_vertices.size(), "vertex(es) joining separate fans: ") +
                  list_some(nonmanifold_vertices, [](int v) { return std::to_string(v); }));
  if (!misoriented_edges.empty())
    out.push_back("inconsistent orientation: " + n(misoriented_edges.size(), "edge(s) traversed twice the same way: ") +
                  list_some(misoriented_edges, edge_str));
  if (!degenerate_faces.empty())
    out.push_back(n(degenerate_faces.size(), "degenerate face(s): ") +
                  list_some(degenerate_faces, [](int f) { return std::to_string(f); }));
  if (!unreferenced_vertices.empty())
    out.push_back(n(unreferenced_vertices.size(), "vertex(es) in no face: ") +
                  list_some(unreferenced_vertices, [](int v) { return std::to_string(v); }));
  if (inside_out() && ok()) out.push_back("faces point inward (negative volume)");
  return out;
}

CageReport check_cage(const Mesh& cage) {
  CageReport r;
  const Eigen::Index nv = cage.num_vertices(), nf = cage.num_faces();
  const double diag = bounding_box_diagonal(cage.V);
  const double min_area = 1e-12 * diag * diag;

  // Directed edge uses: key (min, max) -> (forward count, backward count).
  std::map<Edge, std::array<int, 2>> uses;
  std::vector<std::vector<int>> faces_of(static_cast<std::size_t>(nv));
  for (Eigen::Index f = 0; f < nf; ++f) {
    const int a = cage.F(f, 0), b = cage.F(f, 1), c = cage.F(f, 2);
    const Eigen::Vector3d pa = cage.V.row(a), pb = cage.V.row(b), pc = cage.V.row(c);
    const double area = 0.5 * (pb - pa).cross(pc - pa).norm();
    if (a == b || b == c || a == c || !(area > min_area)) r.degenerate_faces.push_back(static_cast<int>(f));
    r.signed_volume += pa.dot(pb.cross(pc)) / 6.0;
    const int corner[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
      const int s = corner[k], t = corner[(k + 1) % 3];
      if (s == t) continue;
      auto& u = uses[{std::min(s, t), std::max(s, t)}];
      ++u[s < t ? 0 : 1];
      auto& list = faces_of[static_cast<std::size_t>(s)];
      if (list.empty() || list.back() != f) list.push_back(static_cast<int>(f));
    }
  }
  for (const auto& [e, u] : uses) {
    const int total = u[0] + u[1];
    if (total == 1)
      r.boundary_edges.push_back(e);
    else if (total > 2)
      r.nonmanifold_edges.push_back(e);
    else if (u[0] == 2 || u[1] == 2)
      r.misoriented_edges.push_back(e);
  }
  // A vertex is manifold when its faces, linked through shared edges, form one fan.
  for (Eigen::Index v = 0; v < nv; ++v) {
    const auto& fs = faces_of[static_cast<std::size_t>(v)];
    if (fs.empty()) {
      r.unreferenced_vertices.push_back(static_cast<int>(v));
      continue;
    }
    std::vector<int> parent(fs.size());
    std::iota(parent.begin(), parent.end(), 0);
    for (std::size_t i = 0; i < fs.size(); ++i)
      for (std::size_t j = i + 1; j < fs.size(); ++j) {
        int shared = 0;
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b)
            if (cage.F(fs[i], a) == cage.F(fs[j], b) && cage.F(fs[i], a) != v) ++shared;
        if (shared > 0) parent[find_root(parent, static_cast<int>(i))] = find_root(parent, static_cast<int>(j));
      }
    int fans = 0;
    for (std::size_t i = 0; i < fs.size(); ++i) fans += find_root(parent, static_cast<int>(i)) == static_cast<int>(i);
    if (fans > 1) r.nonmanifold_vertices.push_back(static_cast<int>(v));
  }
  return r;
}

Eigen::VectorXd winding_numbers(const MatrixX3d& P, const Mesh& mesh, unsigned threads) {
  Eigen::VectorXd w(P.rows());
  parallel_for_blocks(
      P.rows(),
      [&](std::ptrdiff_t begin, std::ptrdiff_t end) {
        for (std::ptrdiff_t i = begin; i < end; ++i) {
          const Eigen::Vector3d x = P.row(i);
          double omega = 0.0;
          for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
            const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)).transpose() - x;
            const Eigen::Vector3d b = mesh.V.row(mesh.F(f, 1)).transpose() - x;
            const Eigen::Vector3d c = mesh.V.row(mesh.F(f, 2)).transpose() - x;
            const double la = a.norm(), lb = b.norm(), lc = c.norm();
            const double num = a.dot(b.cross(c));
            const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
            omega += 2.0 * std::atan2(num, den);
          }
          w(i) = omega / (4.0 * std::numbers::pi);
        }
      },
      threads, 16);
  return w;
}

EnclosureReport check_enclosure(const MatrixX3d& P, const Mesh& cage, unsigned threads) {
  EnclosureReport r;
  r.winding = winding_numbers(P, cage, threads);
  double volume = 0.0;
  for (Eigen::Index f = 0; f < cage.num_faces(); ++f) {
    const Eigen::Vector3d a = cage.V.row(cage.F(f, 0)), b = cage.V.row(cage.F(f, 1)), c = cage.V.row(cage.F(f, 2));
    volume += a.dot(b.cross(c));
  }
  if (volume < 0.0) r.winding = -r.winding;
  for (Eigen::Index i = 0; i < r.winding.size(); ++i)
    if (!(r.winding(i) >= 0.5)) r.outside.push_back(static_cast<int>(i));
  return r;
}

}  // namespace semcage
