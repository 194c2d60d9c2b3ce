// Automatic cages: alpha wrap, then guarded Garland-Heckbert edge collapses.
//
// C. Portaneri, M. Rouxel-Labbe, M. Hemmer, D. Cohen-Steiner, P. Alliez, "Alpha wrapping with an
// offset", ACM Trans. Graph. 41(4) (SIGGRAPH 2022) -- CGAL::alpha_wrap_3.
// M. Garland, P. Heckbert, "Surface simplification using quadric error metrics", SIGGRAPH 1997 --
// CGAL::Surface_mesh_simplification::GarlandHeckbert_plane_policies.
// A. Jacobson, L. Kavan, O. Sorkine-Hornung, "Robust inside-outside segmentation using generalized
// winding numbers", SIGGRAPH 2013 -- the enclosure guard.
//
// This is the only translation unit that includes CGAL (its headers take about a minute to
// compile); auto_cage.h stays CGAL-free.
//
// Why the guard is exact: collapsing an edge replaces the faces around its two vertices (the old
// patch) by a fan around the new vertex (the new patch) with the same boundary, and changes nothing
// else. So for any point p, w_old(p) - w_new(p) is the winding number at p of the closed surface
// "old patch minus new patch", an integer computed from a dozen triangles. A collapse that changes
// it for some mesh vertex would uncover (or doubly cover) that vertex and is refused; since the
// wrap encloses every vertex (winding 1), every cage along the way does too.
//
// The guard runs only when an edge is about to be collapsed, not for every cost evaluation: the
// visitor's OnSelected arms it right before CGAL asks for the placement of the popped edge (see
// CGAL/Surface_mesh_simplification/internal/Edge_collapse.h, loop()).

#include "semcage/cage/auto_cage.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Edge_collapse_visitor_base.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <CGAL/alpha_wrap_3.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "semcage/core/cage_check.h"
#include "semcage/core/error.h"
#include "core/parallel.h"

namespace semcage {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Vector = K::Vector_3;
using Triangle = K::Triangle_3;
using Segment = K::Segment_3;
using SM = CGAL::Surface_mesh<Point>;
using VertexIndex = SM::Vertex_index;
using FaceIndex = SM::Face_index;
namespace SMS = CGAL::Surface_mesh_simplification;

std::string fmt(double x) {
  std::ostringstream s;
  s.precision(3);
  s << x;
  return s.str();
}

/// Solid angle of triangle abc seen from the origin (A. Van Oosterom, J. Strackee 1983), times 1.
double solid_angle(const Vector& a, const Vector& b, const Vector& c) {
  const double la = std::sqrt(a.squared_length()), lb = std::sqrt(b.squared_length()),
               lc = std::sqrt(c.squared_length());
  const double num = a * CGAL::cross_product(b, c);
  const double den = la * lb * lc + (a * b) * lc + (a * c) * lb + (b * c) * la;
  return 2.0 * std::atan2(num, den);
}

struct Box {
  std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  void add(const Point& p) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  }
  void grow(double d) {
    for (int k = 0; k < 3; ++k) lo[k] -= d, hi[k] += d;
  }
  bool overlaps(const Box& o) const {
    for (int k = 0; k < 3; ++k)
      if (lo[k] > o.hi[k] || o.lo[k] > hi[k]) return false;
    return true;
  }
  bool contains(const Point& p) const {
    for (int k = 0; k < 3; ++k)
      if (p[k] < lo[k] || p[k] > hi[k]) return false;
    return true;
  }
};

/// A uniform grid over a box: cells of side `cell`, at most `max_dim` per axis.
struct GridFrame {
  std::array<double, 3> origin{};
  double cell = 1.0;
  std::array<int, 3> dims{1, 1, 1};
  GridFrame() = default;
  GridFrame(const Box& b, double cell_size, int max_dim) {
    double ext = 0;
    for (int k = 0; k < 3; ++k) ext = std::max(ext, b.hi[k] - b.lo[k]);
    cell = std::max(cell_size, ext / max_dim);
    if (!(cell > 0)) cell = 1.0;
    for (int k = 0; k < 3; ++k) {
      origin[k] = b.lo[k];
      dims[k] = std::clamp(static_cast<int>((b.hi[k] - b.lo[k]) / cell) + 1, 1, max_dim + 1);
    }
  }
  int coord(double x, int k) const {
    return std::clamp(static_cast<int>(std::floor((x - origin[k]) / cell)), 0, dims[k] - 1);
  }
  std::size_t index(int i, int j, int l) const { return (static_cast<std::size_t>(l) * dims[1] + j) * dims[0] + i; }
  std::size_t size() const { return static_cast<std::size_t>(dims[0]) * dims[1] * dims[2]; }
  template <class F>
  void for_cells(const Box& b, F&& f) const {
    const int i0 = coord(b.lo[0], 0), i1 = coord(b.hi[0], 0), j0 = coord(b.lo[1], 1), j1 = coord(b.hi[1], 1),
              l0 = coord(b.lo[2], 2), l1 = coord(b.hi[2], 2);
    for (int l = l0; l <= l1; ++l)
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) f(index(i, j, l));
  }
};

/// The mesh vertices that must stay enclosed, bucketed for box queries.
struct PointGrid {
  std::vector<Point> points;
  GridFrame frame;
  std::vector<std::uint32_t> start, ids;  // CSR: cell c holds ids[start[c] .. start[c+1])

  PointGrid(std::vector<Point> p, const Box& box, double cell) : points(std::move(p)), frame(box, cell, 96) {
    std::vector<std::uint32_t> count(frame.size() + 1, 0);
    std::vector<std::size_t> cell_of(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      const auto& q = points[i];
      cell_of[i] = frame.index(frame.coord(q.x(), 0), frame.coord(q.y(), 1), frame.coord(q.z(), 2));
      ++count[cell_of[i] + 1];
    }
    for (std::size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
    start = count;
    ids.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) ids[count[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }
  template <class F>
  bool all_in(const Box& b, F&& f) const {  // f(point) -> false stops
    bool ok = true;
    frame.for_cells(b, [&](std::size_t c) {
      if (!ok) return;
      for (std::uint32_t k = start[c]; k < start[c + 1] && ok; ++k)
        if (b.contains(points[ids[k]]) && !f(points[ids[k]])) ok = false;
    });
    return ok;
  }
};

Box face_box(const SM& tm, FaceIndex f) {
  Box b;
  for (VertexIndex v : CGAL::vertices_around_face(tm.halfedge(f), tm)) b.add(tm.point(v));
  return b;
}

/// Everything the collapse guard needs, shared by the placement policy and the visitor.
struct Guard {
  SM& tm;
  const PointGrid& pts;
  double clearance;
  double min_double_area;  // 2 * area below which a face counts as degenerate
  // Cage faces, bucketed; stale entries stay (each query checks the face's current box).
  GridFrame frame;
  std::vector<std::vector<std::uint32_t>> cells;
  mutable std::vector<std::uint32_t> stamp;
  mutable std::uint32_t current_stamp = 0;
  long vertex_count = 0;
  long target = 0;
  bool armed = false;
  long rejected = 0;
  static constexpr std::size_t kBruteForceFaces = 3000;

  Guard(SM& m, const PointGrid& p, double clear, double min_area2, double cell)
      : tm(m), pts(p), clearance(clear), min_double_area(min_area2) {
    Box all;
    for (VertexIndex v : tm.vertices()) all.add(tm.point(v));
    all.grow(all.hi[0] - all.lo[0] + all.hi[1] - all.lo[1] + all.hi[2] - all.lo[2]);  // room to grow
    frame = GridFrame(all, cell, 64);
    cells.resize(frame.size());
    stamp.assign(tm.num_faces(), 0);
    for (FaceIndex f : tm.faces()) insert(f);
    vertex_count = static_cast<long>(tm.number_of_vertices());
  }
  void insert(FaceIndex f) {
    frame.for_cells(face_box(tm, f), [&](std::size_t c) { cells[c].push_back(static_cast<std::uint32_t>(f.idx())); });
  }
  void on_collapsed(VertexIndex v) {
    --vertex_count;
    on_moved(v);
  }
  void on_moved(VertexIndex v) {
    for (FaceIndex f : CGAL::faces_around_target(tm.halfedge(v), tm))
      if (f != SM::null_face()) insert(f);
  }
  template <class F>
  void faces_near(const Box& b, F&& f) const {
    if (++current_stamp == 0) {
      std::fill(stamp.begin(), stamp.end(), 0);
      current_stamp = 1;
    }
    auto visit = [&](std::uint32_t id) {
      if (stamp[id] == current_stamp) return;
      stamp[id] = current_stamp;
      const FaceIndex fi(id);
      if (tm.is_removed(fi)) return;
      if (face_box(tm, fi).overlaps(b)) f(fi);
    };
    if (tm.number_of_faces() < kBruteForceFaces) {
      for (FaceIndex fi : tm.faces()) visit(static_cast<std::uint32_t>(fi.idx()));
    } else {
      frame.for_cells(b, [&](std::size_t c) {
        for (std::uint32_t id : cells[c]) visit(id);
      });
    }
  }

  struct Tri {
    std::array<VertexIndex, 3> v;  // null_vertex() marks the new vertex
    std::array<Point, 3> p;
  };

  /// Whether collapsing v0-v1 to x (or moving v0 to x when v1 == v0) keeps every mesh vertex enclosed and clear of the
  /// cage, and the cage free of degenerate faces, flips and self-intersections.
  bool acceptable(VertexIndex v0, VertexIndex v1, const Point& x) const {
    std::vector<FaceIndex> old_faces;
    for (VertexIndex v : {v0, v1})
      for (FaceIndex f : CGAL::faces_around_target(tm.halfedge(v), tm))
        if (f != SM::null_face() && std::find(old_faces.begin(), old_faces.end(), f) == old_faces.end())
          old_faces.push_back(f);
    std::vector<Tri> olds, news;
    Box box;
    box.add(x);
    for (FaceIndex f : old_faces) {
      Tri t;
      int k = 0, hits = 0;
      for (VertexIndex v : CGAL::vertices_around_face(tm.halfedge(f), tm)) {
        t.v[k] = v;
        t.p[k] = tm.point(v);
        box.add(t.p[k]);
        hits += (v == v0 || v == v1);
        ++k;
      }
      olds.push_back(t);
      if (hits == 2) continue;  // the two faces of the edge disappear
      Tri n = t;
      for (int c = 0; c < 3; ++c)
        if (n.v[c] == v0 || n.v[c] == v1) {
          n.v[c] = SM::null_vertex();
          n.p[c] = x;
        }
      const Vector nn = CGAL::cross_product(n.p[1] - n.p[0], n.p[2] - n.p[0]);
      const Vector no = CGAL::cross_product(t.p[1] - t.p[0], t.p[2] - t.p[0]);
      if (std::sqrt(nn.squared_length()) < min_double_area) return false;
      if (!(nn * no > 0)) return false;  // flipped
      // needles make poor cages (and poor mean value coordinates): refuse very thin triangles
      const double l2 =
          (n.p[1] - n.p[0]).squared_length() + (n.p[2] - n.p[1]).squared_length() + (n.p[0] - n.p[2]).squared_length();
      if (2.0 * std::sqrt(3.0) * std::sqrt(nn.squared_length()) < 0.02 * l2) return false;
      news.push_back(n);
    }
    if (news.empty()) return false;

    // Enclosure and clearance of the mesh vertices.
    Box query = box;
    query.grow(clearance);
    const double c2 = clearance * clearance;
    std::vector<Triangle> new_tris;
    std::vector<Box> new_boxes;
    for (const Tri& n : news) {
      new_tris.emplace_back(n.p[0], n.p[1], n.p[2]);
      Box b;
      for (const auto& q : n.p) b.add(q);
      b.grow(clearance);
      new_boxes.push_back(b);
    }
    const bool points_ok = pts.all_in(query, [&](const Point& p) {
      for (std::size_t i = 0; i < news.size(); ++i)
        if (new_boxes[i].contains(p) && CGAL::squared_distance(p, new_tris[i]) < c2) return false;
      double omega = 0.0;
      for (const Tri& t : olds) omega += solid_angle(t.p[0] - p, t.p[1] - p, t.p[2] - p);
      for (const Tri& t : news) omega -= solid_angle(t.p[0] - p, t.p[1] - p, t.p[2] - p);
      return std::abs(omega) < 2.0 * std::numbers::pi;  // winding change below 1/2
    });
    if (!points_ok) return false;

    // The new fan against itself: faces sharing only the new vertex must not cross.
    for (std::size_t i = 0; i < news.size(); ++i)
      for (std::size_t j = i + 1; j < news.size(); ++j) {
        int shared = 0;
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b)
            if (news[i].v[a] != SM::null_vertex() && news[i].v[a] == news[j].v[b]) ++shared;
        if (shared == 0 && !crossing_one_shared(news[i], news[j])) return false;
      }

    // The new fan against the rest of the cage.
    bool ok = true;
    for (std::size_t i = 0; i < news.size() && ok; ++i) {
      Box b;
      for (const auto& q : news[i].p) b.add(q);
      faces_near(b, [&](FaceIndex f) {
        if (!ok || std::find(old_faces.begin(), old_faces.end(), f) != old_faces.end()) return;
        Tri s;
        int k = 0;
        for (VertexIndex v : CGAL::vertices_around_face(tm.halfedge(f), tm)) {
          s.v[k] = v;
          s.p[k] = tm.point(v);
          ++k;
        }
        if (intersects(news[i], s)) ok = false;
      });
    }
    return ok;
  }

  /// t and s share exactly one corner (the new vertex, or a link vertex): they intersect when the
  /// edge opposite the shared corner of either one meets the other triangle.
  static bool crossing_one_shared(const Tri& t, const Tri& s) {
    auto opposite = [](const Tri& a, const Tri& b) {  // a's edge opposite the corner shared with b
      for (int c = 0; c < 3; ++c) {
        bool in_b = false;
        for (int d = 0; d < 3; ++d)
          if (a.v[c] == b.v[d]) in_b = true;
        if (in_b) return Segment(a.p[(c + 1) % 3], a.p[(c + 2) % 3]);
      }
      return Segment(a.p[1], a.p[2]);
    };
    const Triangle tt(t.p[0], t.p[1], t.p[2]), ts(s.p[0], s.p[1], s.p[2]);
    return !CGAL::do_intersect(opposite(t, s), ts) && !CGAL::do_intersect(opposite(s, t), tt);
  }

  /// Whether new face t (one corner may be the new vertex) intersects cage face s other than
  /// along the corners they share.
  static bool intersects(const Tri& t, const Tri& s) {
    std::array<int, 3> in_s{-1, -1, -1};  // for each corner of t, the corner of s it is
    int shared = 0;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        if (t.v[a] != SM::null_vertex() && t.v[a] == s.v[b]) in_s[a] = b, ++shared;
    const Triangle tt(t.p[0], t.p[1], t.p[2]), ts(s.p[0], s.p[1], s.p[2]);
    if (shared == 0) return CGAL::do_intersect(tt, ts);
    if (shared == 1) return !crossing_one_shared(t, s);
    // Two shared corners: an edge. They intersect only when folded flat onto each other.
    int ta = -1;  // t's corner not shared
    for (int a = 0; a < 3; ++a)
      if (in_s[a] < 0) ta = a;
    if (ta < 0) return true;  // same face twice
    int sb = 3 - in_s[(ta + 1) % 3] - in_s[(ta + 2) % 3];
    const Point &p = t.p[(ta + 1) % 3], &q = t.p[(ta + 2) % 3];
    return CGAL::coplanar(p, q, t.p[ta], s.p[sb]) &&
           CGAL::coplanar_orientation(p, q, t.p[ta], s.p[sb]) == CGAL::POSITIVE;
  }
};

using GH = SMS::GarlandHeckbert_plane_policies<SM, K>;

/// Garland-Heckbert placement; for the edge about to be collapsed, the first of a few candidates
/// (the optimum, the optimum pushed outward, the midpoint, the end points) that the guard accepts.
struct GuardedPlacement {
  const GH* gh;
  Guard* guard;
  template <class Profile>
  boost::optional<Point> operator()(const Profile& profile) const {
    const boost::optional<Point> opt = gh->get_placement()(profile);
    if (!guard->armed) return opt;
    guard->armed = false;
    const SM& tm = guard->tm;
    const VertexIndex v0 = profile.v0(), v1 = profile.v1();
    Vector normal(0, 0, 0);
    double edge = 0.0;
    int edges = 0;
    for (VertexIndex v : {v0, v1})
      for (auto h : CGAL::halfedges_around_target(tm.halfedge(v), tm)) {
        if (!tm.is_border(h)) {
          const FaceIndex f = tm.face(h);
          std::array<Point, 3> p;
          int k = 0;
          for (VertexIndex w : CGAL::vertices_around_face(tm.halfedge(f), tm)) p[k++] = tm.point(w);
          normal = normal + CGAL::cross_product(p[1] - p[0], p[2] - p[0]);
        }
        edge += std::sqrt(CGAL::squared_distance(tm.point(tm.source(h)), tm.point(tm.target(h))));
        ++edges;
      }
    edge /= std::max(edges, 1);
    const double nl = std::sqrt(normal.squared_length());
    if (nl > 0) normal = normal / nl;
    const Point p0 = profile.p0(), p1 = profile.p1();
    std::vector<Point> candidates;
    if (opt) {
      candidates.push_back(*opt);
      if (nl > 0)
        for (double s : {0.2, 0.5}) candidates.push_back(*opt + normal * (s * edge));
    }
    candidates.push_back(CGAL::midpoint(p0, p1));
    if (nl > 0) candidates.push_back(CGAL::midpoint(p0, p1) + normal * (0.3 * edge));
    candidates.push_back(p0);
    candidates.push_back(p1);
    for (const Point& c : candidates)
      if (guard->acceptable(v0, v1, c)) return c;
    ++guard->rejected;
    return boost::none;
  }
};

struct VertexStop {
  const Guard* guard;
  template <class Profile>
  bool operator()(const double&, const Profile&, std::size_t, std::size_t) const {
    return guard->vertex_count <= guard->target;
  }
};

struct GuardVisitor : SMS::Edge_collapse_visitor_base<SM> {
  Guard* guard;
  explicit GuardVisitor(Guard* g) : guard(g) {}
  template <class Profile, class Cost>
  void OnSelected(const Profile&, const Cost&, std::size_t, std::size_t) {
    guard->armed = true;
  }
  template <class Profile>
  void OnCollapsed(const Profile&, VertexIndex v) {
    guard->on_collapsed(v);
  }
};

using TriangleIterator = std::vector<Triangle>::const_iterator;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_triangle_primitive<K, TriangleIterator>>>;

/// Moves each cage vertex part of the way to its closest point on the mesh, as far as the guard
/// allows (clearance, enclosure, no flips or self-intersections): the simplified wrap sits where
/// the quadrics put it, often farther out than it needs to. Returns the number of moves.
long tighten(SM& tm, Guard& guard, const Tree& tree, int iterations) {
  long total = 0;
  for (int it = 0; it < iterations; ++it) {
    long moved = 0;
    for (VertexIndex v : tm.vertices()) {
      const Point p = tm.point(v);
      const Point c = tree.closest_point(p);
      for (double t : {0.6, 0.3, 0.15}) {
        const Point x = p + (c - p) * t;
        if (guard.acceptable(v, v, x)) {
          tm.point(v) = x;
          guard.on_moved(v);
          ++moved;
          break;
        }
      }
    }
    total += moved;
    if (moved == 0) break;
  }
  return total;
}

// make_cage is given a Mesh, not a file: its InputErrors name this placeholder, and a caller that
// read the mesh from a file rethrows them with its path (as `semcage cage` does).
constexpr const char* kMeshName = "<mesh>";

struct Input {
  std::vector<Point> points;                      // every mesh vertex
  std::vector<std::array<std::size_t, 3>> faces;  // faces with area
  std::vector<Point> enclosed;                    // vertices some face references
  MatrixX3d enclosed_matrix;                      // the same, #P by 3
  Box box;
  double diag = 0.0;
};

Input prepare(const Mesh& mesh, std::vector<std::string>& notes) {
  const std::string where = kMeshName;
  if (mesh.num_faces() == 0)
    throw InputError(where, "the mesh has no faces (" + std::to_string(mesh.num_vertices()) +
                                " vertices): a cage is wrapped around triangles");
  Input in;
  for (Eigen::Index i = 0; i < mesh.num_vertices(); ++i) {
    if (!mesh.V.row(i).allFinite())
      throw InputError(where, "vertex " + std::to_string(i) + " has a non-finite coordinate");
    in.points.emplace_back(mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2));
  }
  std::vector<char> used(in.points.size(), 0);
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int v = mesh.F(f, c);
      if (v < 0 || v >= mesh.num_vertices())
        throw InputError(where, "face " + std::to_string(f) + " has vertex index " + std::to_string(v) +
                                    " out of range (the mesh has " + std::to_string(mesh.num_vertices()) +
                                    " vertices)");
      used[v] = 1;
    }
  for (std::size_t i = 0; i < used.size(); ++i)
    if (used[i]) {
      in.enclosed.push_back(in.points[i]);
      in.box.add(in.points[i]);
    }
  const double diag = std::sqrt((in.box.hi[0] - in.box.lo[0]) * (in.box.hi[0] - in.box.lo[0]) +
                                (in.box.hi[1] - in.box.lo[1]) * (in.box.hi[1] - in.box.lo[1]) +
                                (in.box.hi[2] - in.box.lo[2]) * (in.box.hi[2] - in.box.lo[2]));
  in.diag = diag;
  long degenerate = 0;
  std::map<std::pair<int, int>, int> edge_use;
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
    const Vector n = CGAL::cross_product(in.points[b] - in.points[a], in.points[c] - in.points[a]);
    if (a == b || b == c || a == c || !(std::sqrt(n.squared_length()) > 1e-14 * diag * diag)) {
      ++degenerate;
      continue;
    }
    in.faces.push_back({std::size_t(a), std::size_t(b), std::size_t(c)});
    for (int k = 0; k < 3; ++k) {
      const int u = mesh.F(f, k), w = mesh.F(f, (k + 1) % 3);
      ++edge_use[{std::min(u, w), std::max(u, w)}];
    }
  }
  if (in.faces.empty())
    throw InputError(where, "every one of the " + std::to_string(mesh.num_faces()) +
                                " faces is degenerate (no area): there is no surface to wrap");
  long boundary = 0, nonmanifold = 0;
  for (const auto& [e, n] : edge_use) {
    boundary += (n == 1);
    nonmanifold += (n > 2);
  }
  if (boundary > 0)
    notes.push_back("the mesh is open (" + std::to_string(boundary) +
                    " boundary edges: holes or open boundaries); the wrap closes them");
  if (nonmanifold > 0)
    notes.push_back("the mesh has " + std::to_string(nonmanifold) + " non-manifold edges; the wrap is manifold anyway");
  if (degenerate > 0) notes.push_back(std::to_string(degenerate) + " degenerate faces ignored");
  const long unused = static_cast<long>(in.points.size() - in.enclosed.size());
  if (unused > 0)
    notes.push_back(std::to_string(unused) + " vertices in no face ignored (not wrapped, not checked for enclosure)");
  in.enclosed_matrix.resize(static_cast<Eigen::Index>(in.enclosed.size()), 3);
  for (std::size_t i = 0; i < in.enclosed.size(); ++i)
    for (int k = 0; k < 3; ++k) in.enclosed_matrix(static_cast<Eigen::Index>(i), k) = in.enclosed[i][k];
  return in;
}

Mesh to_mesh(SM& tm) {
  tm.collect_garbage();
  Mesh m;
  m.V.resize(static_cast<Eigen::Index>(tm.number_of_vertices()), 3);
  m.F.resize(static_cast<Eigen::Index>(tm.number_of_faces()), 3);
  for (VertexIndex v : tm.vertices())
    for (int k = 0; k < 3; ++k) m.V(static_cast<Eigen::Index>(v.idx()), k) = tm.point(v)[k];
  Eigen::Index r = 0;
  for (FaceIndex f : tm.faces()) {
    int k = 0;
    for (VertexIndex v : CGAL::vertices_around_face(tm.halfedge(f), tm)) m.F(r, k++) = static_cast<int>(v.idx());
    ++r;
  }
  return m;
}

double mean_edge_length(const SM& tm) {
  double s = 0.0;
  for (auto e : tm.edges())
    s += std::sqrt(CGAL::squared_distance(tm.point(tm.vertex(e, 0)), tm.point(tm.vertex(e, 1))));
  return tm.number_of_edges() ? s / static_cast<double>(tm.number_of_edges()) : 0.0;
}

/// One-sided distance from the cage surface to the mesh surface over dense samples: max and
/// area-weighted mean.
std::pair<double, double> cage_to_mesh_distance(const Mesh& cage, const Tree& tree, unsigned threads) {
  const Eigen::VectorXd areas = face_areas(cage);
  const double total = areas.sum();
  const double per_sample = total > 0 ? total / 20000.0 : 1.0;
  std::vector<double> fmax(static_cast<std::size_t>(cage.num_faces()), 0.0), fmean(fmax.size(), 0.0);
  parallel_for_blocks(
      cage.num_faces(),
      [&](std::ptrdiff_t b, std::ptrdiff_t e) {
        for (std::ptrdiff_t f = b; f < e; ++f) {
          const Eigen::Vector3d a = cage.V.row(cage.F(f, 0)), bb = cage.V.row(cage.F(f, 1)),
                                c = cage.V.row(cage.F(f, 2));
          const int n = std::clamp(static_cast<int>(std::ceil(std::sqrt(2.0 * areas(f) / per_sample))), 1, 60);
          double mx = 0.0, sum = 0.0;
          int count = 0;
          for (int i = 0; i <= n; ++i)
            for (int j = 0; i + j <= n; ++j) {
              const Eigen::Vector3d p = a + (bb - a) * (double(i) / n) + (c - a) * (double(j) / n);
              const double d = std::sqrt(tree.squared_distance(Point(p.x(), p.y(), p.z())));
              mx = std::max(mx, d);
              sum += d;
              ++count;
            }
          fmax[f] = mx;
          fmean[f] = sum / count;
        }
      },
      threads, 8);
  double mx = 0.0, mean = 0.0;
  for (std::size_t f = 0; f < fmax.size(); ++f) {
    mx = std::max(mx, fmax[f]);
    mean += fmean[f] * areas(static_cast<Eigen::Index>(f));
  }
  return {mx, total > 0 ? mean / total : 0.0};
}

}  // namespace

namespace {

// The alpha wrap of the mesh at the current alpha and offset (fractions of the diagonal), with
// enough vertices to simplify from: alpha is refined (at most three times) when it is too coarse.
SM wrap_mesh(const Input& in, const AutoCageOptions& options, double& alpha_rel, double& offset_rel) {
  SM wrap;
  for (int refine = 0;; ++refine) {
    wrap.clear();
    CGAL::alpha_wrap_3(in.points, in.faces, alpha_rel * in.diag, offset_rel * in.diag, wrap);
    if (static_cast<long>(wrap.number_of_vertices()) >= 2L * options.target_vertices || refine == 3 ||
        options.alpha > 0)
      break;
    alpha_rel /= 1.6;
    offset_rel = std::min(offset_rel, alpha_rel / 2.0);
  }
  return wrap;
}

// Collapses the wrap's edges towards the target vertex count, every collapse guarded (mesh
// vertices stay inside, no self-intersection), then tightens it towards the mesh.
void simplify_guarded(SM& wrap, const PointGrid& grid, const Tree& tree, const AutoCageOptions& options,
                      double offset_rel, double diag, std::vector<std::string>& notes) {
  const long wrap_vertices = static_cast<long>(wrap.number_of_vertices());
  const int target = options.target_vertices;
  const double cell = 2.0 * mean_edge_length(wrap);
  Guard guard(wrap, grid, 0.5 * offset_rel * diag, 2e-10 * diag * diag, cell);
  guard.target = target;
  if (wrap_vertices > target) {
    GH gh(wrap);
    GuardedPlacement placement{&gh, &guard};
    SMS::edge_collapse(
        wrap, VertexStop{&guard},
        CGAL::parameters::get_cost(gh.get_cost()).get_placement(placement).visitor(GuardVisitor(&guard)));
  } else {
    notes.push_back("the wrap has only " + std::to_string(wrap_vertices) + " vertices (fewer than the " +
                    std::to_string(target) + " asked for): it is the cage; a smaller alpha gives more");
  }
  if (options.tighten_iterations > 0) tighten(wrap, guard, tree, options.tighten_iterations);
}

// Why a simplified wrap cannot be the cage: `failure` for the final error, `note` for the notes
// (after "attempt N: "); both empty when it can, and then `cage` and `min_winding` are filled.
struct Verdict {
  std::string failure, note;
};

Verdict judge_cage(SM& wrap, const Input& in, int threads, Mesh& cage, double& min_winding) {
  if (CGAL::Polygon_mesh_processing::does_self_intersect(wrap))
    return {"the simplified cage intersects itself", "the cage intersects itself; retrying with twice the offset"};
  cage = to_mesh(wrap);
  const CageReport report = check_cage(cage);
  if (!report.ok() || !(report.signed_volume > 0)) {
    std::string failure = "the cage fails check_cage";
    for (const auto& p : report.problems()) failure += "; " + p;
    return {failure, failure + "; retrying"};
  }
  const EnclosureReport enc = check_enclosure(in.enclosed_matrix, cage, threads);
  min_winding = enc.winding.size() ? enc.winding.minCoeff() : 1.0;
  if (!enc.outside.empty()) {
    const std::string failure =
        std::to_string(enc.outside.size()) + " mesh vertices outside (min winding " + fmt(min_winding) + ")";
    return {failure, failure + "; retrying"};
  }
  return {};
}

}  // namespace

AutoCageResult make_cage(const Mesh& mesh, const AutoCageOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  AutoCageResult res;
  const int target = options.target_vertices;
  if (target < 4)
    throw InputError(kMeshName, "a cage of " + std::to_string(target) +
                                    " vertices was asked for: a closed triangle cage needs at least 4 (a tetrahedron)");
  Input in = prepare(mesh, res.notes);
  const double diag = in.diag;
  res.diagonal = diag;
  if (!(diag > 0)) throw InputError(kMeshName, "every vertex is at the same place: there is no extent to wrap");

  double alpha_rel =
      options.alpha > 0 ? options.alpha : std::clamp(0.5 / std::sqrt(double(target)), 1.0 / 60.0, 1.0 / 12.0);
  double offset_rel = options.offset > 0 ? options.offset : alpha_rel / 8.0;

  PointGrid grid(in.enclosed, in.box, diag / 40.0);
  std::vector<Triangle> tris;
  tris.reserve(in.faces.size());
  for (const auto& f : in.faces) tris.emplace_back(in.points[f[0]], in.points[f[1]], in.points[f[2]]);
  Tree tree(tris.begin(), tris.end());
  tree.build();  // now, not lazily inside the threads of cage_to_mesh_distance
  tree.accelerate_distance_queries();
  int best_reached = -1;
  std::string last_failure;
  const int attempts = std::max(1, options.max_attempts);
  for (int attempt = 0; attempt < attempts; ++attempt) {
    res.attempts = attempt + 1;
    SM wrap = wrap_mesh(in, options, alpha_rel, offset_rel);
    res.alpha = alpha_rel * diag;
    res.offset = offset_rel * diag;
    if (wrap.is_empty() || !CGAL::is_closed(wrap)) {
      last_failure = "the alpha wrap is empty or open";
      offset_rel *= 2.0;
      continue;
    }
    const long wrap_vertices = static_cast<long>(wrap.number_of_vertices());
    simplify_guarded(wrap, grid, tree, options, offset_rel, diag, res.notes);
    const int reached = static_cast<int>(wrap.number_of_vertices());
    if (best_reached < 0 || reached < best_reached) best_reached = reached;
    if (reached > target && reached > static_cast<int>(std::floor(target * (1.0 + options.vertex_tolerance))) &&
        wrap_vertices > target) {
      last_failure = "the simplification stopped at " + std::to_string(reached) + " vertices";
      res.notes.push_back(
          "attempt " + std::to_string(attempt + 1) + " (offset " + fmt(offset_rel) + " of the diagonal) stopped at " +
          std::to_string(reached) +
          " vertices: further collapses would uncover the mesh or self-intersect; retrying with twice the offset");
      offset_rel *= 2.0;
      continue;
    }
    Mesh cage;
    double min_w = 1.0;
    if (const Verdict v = judge_cage(wrap, in, options.threads, cage, min_w); !v.failure.empty()) {
      last_failure = v.failure;
      res.notes.push_back("attempt " + std::to_string(attempt + 1) + ": " + v.note);
      offset_rel *= 2.0;
      continue;
    }
    if (reached > target)
      res.notes.push_back("the cage has " + std::to_string(reached) + " vertices, " + std::to_string(reached - target) +
                          " more than asked: further collapses would uncover the mesh");
    if (attempt > 0)
      res.notes.push_back("made on attempt " + std::to_string(attempt + 1) + " with offset " + fmt(offset_rel) +
                          " of the diagonal");
    res.cage = std::move(cage);
    res.vertices = reached;
    res.min_winding = min_w;
    res.vertices_outside = 0;
    const auto [mx, mean] = cage_to_mesh_distance(res.cage, tree, options.threads);
    res.max_distance_to_mesh = mx;
    res.mean_distance = mean;
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  }
  if (last_failure.rfind("the simplification stopped", 0) == 0)
    throw InputError(kMeshName,
                     "a cage of " + std::to_string(target) + " vertices cannot enclose this mesh: " +
                         std::to_string(attempts) + " wraps (offsets up to " + fmt(offset_rel / 2.0) +
                         " of the diagonal) could not be coarsened below " + std::to_string(best_reached) +
                         " vertices without uncovering mesh vertices or self-intersecting; ask for at least " +
                         std::to_string(best_reached) + " vertices");
  throw std::runtime_error("automatic cage failed after " + std::to_string(attempts) + " attempts: " + last_failure);
}

std::vector<std::array<int, 2>> self_intersections(const Mesh& cage, std::size_t max_pairs) {
  SM tm;
  std::vector<VertexIndex> v;
  v.reserve(static_cast<std::size_t>(cage.num_vertices()));
  for (Eigen::Index i = 0; i < cage.num_vertices(); ++i)
    v.push_back(tm.add_vertex(Point(cage.V(i, 0), cage.V(i, 1), cage.V(i, 2))));
  std::vector<int> face_of;  // Surface_mesh face -> cage face
  for (Eigen::Index f = 0; f < cage.num_faces(); ++f) {
    const int a = cage.F(f, 0), b = cage.F(f, 1), c = cage.F(f, 2);
    if (a < 0 || b < 0 || c < 0 || a >= cage.num_vertices() || b >= cage.num_vertices() || c >= cage.num_vertices())
      return {};
    const FaceIndex added = tm.add_face(v[std::size_t(a)], v[std::size_t(b)], v[std::size_t(c)]);
    if (added == SM::null_face()) return {};  // not a manifold surface: check_cage says so
    face_of.resize(std::size_t(added) + 1, -1);
    face_of[std::size_t(added)] = static_cast<int>(f);
  }
  std::vector<std::pair<FaceIndex, FaceIndex>> pairs;
  CGAL::Polygon_mesh_processing::self_intersections(tm, std::back_inserter(pairs));
  std::vector<std::array<int, 2>> out;
  for (const auto& [f, g] : pairs) {
    if (out.size() >= max_pairs) break;
    const int a = face_of[std::size_t(f)], b = face_of[std::size_t(g)];
    out.push_back({std::min(a, b), std::max(a, b)});
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace semcage
