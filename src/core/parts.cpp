#include "semcage/core/parts.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <string_view>
#include <tuple>
#include <unordered_map>
#include <utility>

#include "semcage/core/error.h"

namespace semcage {
namespace {

std::string describe(const std::vector<Annotation>& annotations, int i) {
  return "annotation " + std::to_string(i) + " (" + quote(annotations[i].tag) + ")";
}

// Faces sharing an undirected edge, as compressed rows: neighbours of f are
// adjacent[offset[f] .. offset[f+1]). Non-manifold edges link every pair of their faces.
struct FaceAdjacency {
  std::vector<Eigen::Index> offset;
  std::vector<int> adjacent;
};

FaceAdjacency face_adjacency(const Mesh& mesh) {
  struct Edge {
    int a, b, face;
  };
  const Eigen::Index nf = mesh.num_faces();
  std::vector<Edge> edges;
  edges.reserve(static_cast<std::size_t>(3 * nf));
  for (Eigen::Index f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      int u = mesh.F(f, k), v = mesh.F(f, (k + 1) % 3);
      if (u == v) continue;  // a degenerate corner is not an edge
      if (u > v) std::swap(u, v);
      edges.push_back({u, v, static_cast<int>(f)});
    }
  }
  std::sort(edges.begin(), edges.end(),
            [](const Edge& x, const Edge& y) { return std::tie(x.a, x.b, x.face) < std::tie(y.a, y.b, y.face); });
  std::vector<std::pair<int, int>> pairs;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].a == edges[i].a && edges[j].b == edges[i].b) ++j;
    for (std::size_t p = i; p < j; ++p)
      for (std::size_t q = i; q < j; ++q)
        if (edges[p].face != edges[q].face) pairs.emplace_back(edges[p].face, edges[q].face);
    i = j;
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  FaceAdjacency adj;
  adj.offset.assign(static_cast<std::size_t>(nf) + 1, 0);
  for (const auto& [f, g] : pairs) ++adj.offset[static_cast<std::size_t>(f) + 1];
  for (std::size_t f = 0; f < static_cast<std::size_t>(nf); ++f) adj.offset[f + 1] += adj.offset[f];
  adj.adjacent.reserve(pairs.size());
  for (const auto& fg : pairs) adj.adjacent.push_back(fg.second);  // pairs are sorted by face
  return adj;
}

// Area-weighted share of annotated triangles that touch (by an edge) another triangle of their
// own annotation, reading file id t as face t (Forward) or face F-1-t (Reversed).
double coherence(const std::vector<Annotation>& annotations, const FaceAdjacency& adj, const Eigen::VectorXd& weight,
                 Eigen::Index nf, bool reversed) {
  std::vector<int> member(static_cast<std::size_t>(nf), -1);
  std::vector<int> counted(static_cast<std::size_t>(nf), -1);
  auto face_of = [&](int t) -> Eigen::Index {
    if (t < 0 || t >= nf) return -1;
    return reversed ? nf - 1 - t : t;
  };
  double total = 0.0, coherent = 0.0;
  for (std::size_t i = 0; i < annotations.size(); ++i) {
    const int tag = static_cast<int>(i);
    for (const int t : annotations[i].triangles)
      if (const Eigen::Index f = face_of(t); f >= 0) member[f] = tag;
    for (const int t : annotations[i].triangles) {
      const Eigen::Index f = face_of(t);
      if (f < 0 || counted[f] == tag) continue;
      counted[f] = tag;
      total += weight(f);
      for (Eigen::Index k = adj.offset[f]; k < adj.offset[f + 1]; ++k) {
        if (member[adj.adjacent[k]] == tag) {
          coherent += weight(f);
          break;
        }
      }
    }
  }
  return total > 0.0 ? coherent / total : 0.0;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string_view trim_spaces(std::string_view s) {
  const char* ws = " \t\r\n";
  const auto b = s.find_first_not_of(ws);
  if (b == std::string_view::npos) return {};
  return s.substr(b, s.find_last_not_of(ws) - b + 1);
}

// Lower case, with each '/'-separated segment trimmed, so "hand / index finger" finds the path
// "Hand/Index finger". A tag without '/' is just trimmed and lowered.
std::string normalize_reference(std::string_view s) {
  std::string out;
  std::size_t start = 0;
  while (true) {
    const std::size_t slash = s.find('/', start);
    const std::string_view seg =
        s.substr(start, slash == std::string_view::npos ? std::string_view::npos : slash - start);
    out += lower(trim_spaces(seg));
    if (slash == std::string_view::npos) break;
    out += '/';
    start = slash + 1;
  }
  return out;
}

std::optional<int> parse_index(std::string_view s) {
  int v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || p != s.data() + s.size() || v < 0) return std::nullopt;
  return v;
}

std::vector<int> match_tag_or_path(const PartHierarchy& h, std::string_view reference) {
  const std::string key = normalize_reference(reference);
  std::vector<int> out;
  if (key.empty()) return out;
  for (std::size_t p = 0; p < h.parts.size(); ++p) {
    const Part& part = h.parts[p];
    // The tag as a reference too: one with a slash in it ("Left / foot") reads as the path it
    // looks like, and must match itself as typed or spoken.
    if (normalize_reference(part.tag) == key || normalize_reference(part.path) == key)
      out.push_back(static_cast<int>(p));
  }
  return out;
}

}  // namespace

TriangleOrderGuess guess_triangle_order(const std::vector<Annotation>& annotations, const Mesh& mesh) {
  const Eigen::Index nf = mesh.num_faces();
  const FaceAdjacency adj = face_adjacency(mesh);
  Eigen::VectorXd weight = face_areas(mesh);
  // Weights of the faces that are counted at all: identical for both orders, since the reversed
  // map is a bijection of [0, F).
  double counted_area = 0.0;
  {
    std::vector<char> used(static_cast<std::size_t>(nf), 0);
    for (const Annotation& a : annotations)
      for (const int t : a.triangles)
        if (t >= 0 && t < nf) used[t] = 1;
    for (Eigen::Index f = 0; f < nf; ++f)
      if (used[f]) counted_area += weight(f);
  }
  if (!(counted_area > 0.0)) weight.setOnes(nf);  // degenerate mesh: count faces instead
  TriangleOrderGuess g;
  g.forward_coherence = coherence(annotations, adj, weight, nf, false);
  g.reversed_coherence = coherence(annotations, adj, weight, nf, true);
  g.order = g.reversed_coherence > g.forward_coherence ? TriangleOrder::Reversed : TriangleOrder::Forward;
  return g;
}

void apply_triangle_order(std::vector<Annotation>& annotations, TriangleOrder order, Eigen::Index num_faces) {
  if (order == TriangleOrder::Forward) return;
  for (Annotation& a : annotations)
    for (int& t : a.triangles)
      if (t >= 0 && t < num_faces) t = static_cast<int>(num_faces - 1 - t);
}

int PartHierarchy::max_level() const {
  int m = -1;
  for (const Part& p : parts) m = std::max(m, p.level);
  return m;
}

std::vector<int> PartHierarchy::parts_at_level(int level) const {
  std::vector<int> out;
  for (std::size_t p = 0; p < parts.size(); ++p)
    if (parts[p].level == level) out.push_back(static_cast<int>(p));
  return out;
}

Rgb palette_color(int part_index) {
  const double h = std::fmod(0.1 + 0.6180339887498949 * std::max(part_index, 0), 1.0) * 6.0;
  const double s = 0.55, v = 0.92;
  const int sector = static_cast<int>(h) % 6;
  const double f = h - std::floor(h);
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = v, g = t, b = p;
  switch (sector) {
    case 0:
      r = v, g = t, b = p;
      break;
    case 1:
      r = q, g = v, b = p;
      break;
    case 2:
      r = p, g = v, b = t;
      break;
    case 3:
      r = p, g = q, b = v;
      break;
    case 4:
      r = t, g = p, b = v;
      break;
    default:
      r = v, g = p, b = q;
      break;
  }
  auto byte = [](double x) { return static_cast<std::uint8_t>(std::lround(x * 255.0)); };
  return {byte(r), byte(g), byte(b)};
}

namespace {

// ---- build_part_hierarchy, step by step ----

// Each annotation's distinct triangles (sorted) and their total area.
struct TriangleSets {
  std::vector<std::vector<int>> sets;  ///< one entry per annotation: sorted, unique face indices
  std::vector<double> area;            ///< one entry per annotation: the area of those faces
};

// Triangle sets and their areas. Range checking comes first: everything after it indexes faces.
// `face_area` has one entry per face. Throws InputError(source, ...) for a triangle id outside
// [0, #F); notes repeated triangles.
TriangleSets triangle_sets(const std::vector<Annotation>& annotations, const Eigen::VectorXd& face_area,
                           const std::string& source, std::vector<std::string>& notes) {
  const int n = static_cast<int>(annotations.size());
  const Eigen::Index nf = face_area.size();
  TriangleSets ts;
  ts.sets.resize(n);
  ts.area.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    for (const int t : annotations[i].triangles) {
      if (t < 0 || t >= nf)
        throw InputError(source, describe(annotations, i) + ": triangle id " + std::to_string(t) +
                                     " is out of range (the mesh has " + std::to_string(nf) + " faces, 0 to " +
                                     std::to_string(nf - 1) + ")");
    }
    std::vector<int>& s = ts.sets[i];
    s = annotations[i].triangles;
    std::sort(s.begin(), s.end());
    s.erase(std::unique(s.begin(), s.end()), s.end());
    if (s.size() < annotations[i].triangles.size())
      notes.push_back(describe(annotations, i) + " lists " +
                      std::to_string(annotations[i].triangles.size() - s.size()) +
                      " triangle(s) more than once; each counts once");
    for (const int t : s) ts.area[i] += face_area(t);
  }
  return ts;
}

// Annotation index of each id. Ids must be unique whichever mode is used: they are what
// `father` refers to. Throws InputError(source, ...) naming both annotations of a duplicate id.
std::unordered_map<int, int> index_ids(const std::vector<Annotation>& annotations, const std::string& source) {
  std::unordered_map<int, int> index_of_id;
  for (int i = 0; i < static_cast<int>(annotations.size()); ++i) {
    if (!annotations[i].id) continue;
    const auto [it, inserted] = index_of_id.emplace(*annotations[i].id, i);
    if (!inserted)
      throw InputError(source, describe(annotations, i) + ": duplicate id " + std::to_string(*annotations[i].id) +
                                   " (also " + describe(annotations, it->second) + ")");
  }
  return index_of_id;
}

// The annotation names a father (absent and -1 both mean none).
bool has_father(const Annotation& a) { return a.father.has_value() && *a.father != -1; }

// Annotation index of the root: the first without a father covering all `nf` faces; -1 for none.
int find_root(const std::vector<Annotation>& annotations, const TriangleSets& ts, Eigen::Index nf) {
  const int n = static_cast<int>(annotations.size());
  for (int i = 0; i < n; ++i)
    if (!has_father(annotations[i]) && static_cast<Eigen::Index>(ts.sets[i].size()) == nf) return i;
  return -1;
}

// Parents from father links: parent[i] is the annotation index of i's parent, -1 for the root
// part. Throws InputError(source, ...) for a father id that no annotation has, and for cycles.
std::vector<int> parents_from_fathers(const std::vector<Annotation>& annotations,
                                      const std::unordered_map<int, int>& index_of_id, int root,
                                      const std::string& source) {
  const int n = static_cast<int>(annotations.size());
  std::vector<int> parent(n, -1);
  for (int i = 0; i < n; ++i) {
    if (i == root || !has_father(annotations[i])) continue;
    const int f = *annotations[i].father;
    const auto it = index_of_id.find(f);
    if (it == index_of_id.end())
      throw InputError(source,
                       describe(annotations, i) + ": father " + std::to_string(f) + " is not the id of any annotation");
    parent[i] = it->second == root ? -1 : it->second;
  }
  // Cycles: walk up from each annotation; meeting the current walk again closes a cycle.
  std::vector<char> state(n, 0);  // 0 unvisited, 1 on the current walk, 2 done
  for (int i = 0; i < n; ++i) {
    std::vector<int> walk;
    int cur = i;
    while (cur >= 0 && state[cur] == 0) {
      state[cur] = 1;
      walk.push_back(cur);
      cur = parent[cur];
    }
    if (cur >= 0 && state[cur] == 1) {
      std::string msg = "father links form a cycle: ";
      const auto start = std::find(walk.begin(), walk.end(), cur);
      for (auto it = start; it != walk.end(); ++it)
        msg += describe(annotations, *it) + " id " + std::to_string(*annotations[*it].id) + " -> ";
      msg += describe(annotations, cur);
      throw InputError(source, msg);
    }
    for (const int w : walk) state[w] = 2;
  }
  return parent;
}

// Notes children (by father links) lying less than `fraction` of their area inside their father.
void note_loose_children(const std::vector<Annotation>& annotations, const TriangleSets& ts,
                         const Eigen::VectorXd& face_area, const std::vector<int>& parent, int root, double fraction,
                         std::vector<std::string>& notes) {
  for (int i = 0; i < static_cast<int>(annotations.size()); ++i) {
    const int p = parent[i];
    if (p < 0 || i == root || ts.sets[i].empty()) continue;
    double inside = 0.0;
    for (const int t : ts.sets[i])
      if (std::binary_search(ts.sets[p].begin(), ts.sets[p].end(), t)) inside += face_area(t);
    if (ts.area[i] > 0.0 && inside < fraction * ts.area[i]) {
      notes.push_back(describe(annotations, i) + " lies only " +
                      std::to_string(static_cast<int>(std::floor(100.0 * inside / ts.area[i]))) +
                      "% inside its father " + describe(annotations, p) + " (wrong triangle numbering?)");
    }
  }
}

// Which annotations cover each face, as compressed rows: those of face f are
// cover[offset[f] .. offset[f+1]), in annotation order.
struct FaceCover {
  std::vector<std::size_t> offset;  ///< #F + 1 entries
  std::vector<int> cover;           ///< annotation indices
};

FaceCover face_cover(const TriangleSets& ts, Eigen::Index nf) {
  const int n = static_cast<int>(ts.sets.size());
  FaceCover fc;
  fc.offset.assign(static_cast<std::size_t>(nf) + 1, 0);
  for (int i = 0; i < n; ++i)
    for (const int t : ts.sets[i]) ++fc.offset[static_cast<std::size_t>(t) + 1];
  for (std::size_t f = 0; f < static_cast<std::size_t>(nf); ++f) fc.offset[f + 1] += fc.offset[f];
  fc.cover.resize(fc.offset.back());
  std::vector<std::size_t> fill(fc.offset.begin(), fc.offset.end() - 1);
  for (int i = 0; i < n; ++i)
    for (const int t : ts.sets[i]) fc.cover[fill[t]++] = i;
  return fc;
}

// Parents by containment: A goes under the smallest larger B holding >= `fraction` of A's area
// (of its triangle count when A has zero area); parent[a] is -1 for the root part.
std::vector<int> parents_by_containment(const TriangleSets& ts, const Eigen::VectorXd& face_area, int root,
                                        double fraction) {
  const int n = static_cast<int>(ts.sets.size());
  const std::vector<std::vector<int>>& sets = ts.sets;
  const std::vector<double>& area = ts.area;
  const FaceCover fc = face_cover(ts, face_area.size());
  const std::vector<std::size_t>& offset = fc.offset;
  const std::vector<int>& cover = fc.cover;
  // Strict total order on annotations, so containment can only point "up".
  auto larger = [&](int b, int a) {
    if (area[b] != area[a]) return area[b] > area[a];
    if (sets[b].size() != sets[a].size()) return sets[b].size() > sets[a].size();
    return b < a;
  };
  std::vector<int> parent(n, -1);
  std::vector<double> shared_area(n, 0.0);
  std::vector<std::size_t> shared_count(n, 0);
  std::vector<int> touched;
  for (int a = 0; a < n; ++a) {
    if (a == root || sets[a].empty()) continue;
    for (const int t : sets[a]) {
      for (std::size_t k = offset[t]; k < offset[t + 1]; ++k) {
        const int b = cover[k];
        if (b == a) continue;
        if (shared_count[b] == 0) touched.push_back(b);
        shared_area[b] += face_area(t);
        ++shared_count[b];
      }
    }
    int best = -1;
    for (const int b : touched) {
      if (!larger(b, a)) continue;
      const bool inside = area[a] > 0.0
                              ? shared_area[b] >= fraction * area[a]
                              : static_cast<double>(shared_count[b]) >= fraction * static_cast<double>(sets[a].size());
      if (inside && (best < 0 || larger(best, b))) best = b;
    }
    parent[a] = best == root ? -1 : best;
    for (const int b : touched) shared_area[b] = 0.0, shared_count[b] = 0;
    touched.clear();
  }
  return parent;
}

// Parents by father links when every annotation has an id and some non-root one names a
// father; otherwise by containment, with a note saying which and why. parent[i] is the
// annotation index of i's parent, -1 for the root part. Throws as parents_from_fathers.
std::vector<int> annotation_parents(const std::vector<Annotation>& annotations, const TriangleSets& ts,
                                    const Eigen::VectorXd& face_area, int root, const std::string& source,
                                    const HierarchyOptions& options, std::vector<std::string>& notes) {
  const int n = static_cast<int>(annotations.size());
  // Ids must be unique whichever mode is used: they are what `father` refers to.
  const std::unordered_map<int, int> index_of_id = index_ids(annotations, source);
  int missing_id = -1;
  bool any_father = false;
  for (int i = 0; i < n; ++i) {
    if (!annotations[i].id && missing_id < 0) missing_id = i;
    if (i != root && has_father(annotations[i])) any_father = true;
  }
  if (any_father && missing_id < 0) {
    std::vector<int> parent = parents_from_fathers(annotations, index_of_id, root, source);
    note_loose_children(annotations, ts, face_area, parent, root, options.containment_fraction, notes);
    return parent;
  }
  if (any_father)
    notes.push_back("father links ignored: " + describe(annotations, missing_id) +
                    " has no id; parents inferred by containment");
  else if (n > 1 || (n == 1 && root < 0))
    notes.push_back(
        "no father links: parents inferred by containment (a part goes under the "
        "smallest larger part holding >= " +
        std::to_string(static_cast<int>(std::lround(100.0 * options.containment_fraction))) + "% of its area)");
  return parents_by_containment(ts, face_area, root, options.containment_fraction);
}

// Parts: root first, then the other annotations in file order; fills h.parts (tag, annotation,
// triangles, colour, parent, children) and h.annotation_part. Moves the sets out of `ts`.
void make_parts(const std::vector<Annotation>& annotations, TriangleSets& ts, const std::vector<int>& parent, int root,
                const std::string& mesh_name, Eigen::Index nf, PartHierarchy& h) {
  const int n = static_cast<int>(annotations.size());
  h.annotation_part.assign(n, -1);
  Part root_part;
  if (root >= 0) {
    h.annotation_part[root] = 0;
  } else {
    root_part.tag = mesh_name.empty() ? "root" : mesh_name;
    root_part.annotation = -1;
    root_part.triangles.resize(static_cast<std::size_t>(nf));
    for (Eigen::Index f = 0; f < nf; ++f) root_part.triangles[f] = static_cast<int>(f);
    h.notes.push_back("no annotation without a father covers all " + std::to_string(nf) + " faces: created root part " +
                      quote(root_part.tag));
  }
  h.parts.push_back(std::move(root_part));
  for (int i = 0; i < n; ++i) {
    if (i == root) continue;
    h.annotation_part[i] = static_cast<int>(h.parts.size());
    h.parts.emplace_back();
  }
  for (int i = 0; i < n; ++i) {
    Part& p = h.parts[h.annotation_part[i]];
    p.tag = annotations[i].tag;
    p.annotation = i;
    p.triangles = std::move(ts.sets[i]);
    p.color = annotations[i].color ? *annotations[i].color : palette_color(h.annotation_part[i]);
    if (i != root) p.parent = parent[i] < 0 ? 0 : h.annotation_part[parent[i]];
  }
  for (std::size_t k = 1; k < h.parts.size(); ++k)
    h.parts[h.parts[k].parent].children.push_back(static_cast<int>(k));  // in part order
}

// Depths and paths, breadth first from the root (parents may come later in the file).
void assign_levels_and_paths(std::vector<Part>& parts) {
  parts[0].path = parts[0].tag;
  std::vector<int> queue{0};
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const Part& p = parts[queue[q]];
    for (const int c : p.children) {
      parts[c].level = p.level + 1;
      parts[c].path = p.path + "/" + parts[c].tag;
      queue.push_back(c);
    }
  }
}

// Notes each annotation whose file "level" differs from its depth in the hierarchy.
void note_level_mismatches(const std::vector<Annotation>& annotations, PartHierarchy& h) {
  for (int i = 0; i < static_cast<int>(annotations.size()); ++i) {
    const Part& p = h.parts[h.annotation_part[i]];
    if (annotations[i].level && *annotations[i].level != p.level)
      h.notes.push_back(describe(annotations, i) + ": level " + std::to_string(*annotations[i].level) +
                        " in the file, depth " + std::to_string(p.level) + " in the hierarchy (the depth is used)");
  }
}

// Part::vertices: the sorted, unique vertices of each part's faces.
void collect_vertices(const Mesh& mesh, std::vector<Part>& parts) {
  for (Part& p : parts) {
    p.vertices.reserve(3 * p.triangles.size());
    for (const int t : p.triangles)
      for (int k = 0; k < 3; ++k) p.vertices.push_back(mesh.F(t, k));
    std::sort(p.vertices.begin(), p.vertices.end());
    p.vertices.erase(std::unique(p.vertices.begin(), p.vertices.end()), p.vertices.end());
  }
}

}  // namespace

PartHierarchy build_part_hierarchy(const std::vector<Annotation>& annotations, const Mesh& mesh,
                                   const std::string& mesh_name, const std::string& source,
                                   const HierarchyOptions& options) {
  PartHierarchy h;
  const Eigen::VectorXd face_area = face_areas(mesh);  // one entry per face
  TriangleSets ts = triangle_sets(annotations, face_area, source, h.notes);
  const int root = find_root(annotations, ts, mesh.num_faces());  // annotation index, -1 when created
  const std::vector<int> parent = annotation_parents(annotations, ts, face_area, root, source, options, h.notes);
  make_parts(annotations, ts, parent, root, mesh_name, mesh.num_faces(), h);
  assign_levels_and_paths(h.parts);
  note_level_mismatches(annotations, h);
  collect_vertices(mesh, h.parts);
  return h;
}

std::vector<int> find_parts(const PartHierarchy& hierarchy, const std::string& reference) {
  const std::string_view ref = trim_spaces(reference);
  if (!ref.empty() && ref.front() == '#') {
    const auto k = parse_index(trim_spaces(ref.substr(1)));
    if (k) {
      if (static_cast<std::size_t>(*k) < hierarchy.parts.size()) return {*k};
      return {};
    }
  }
  std::vector<int> matches = match_tag_or_path(hierarchy, ref);
  if (!matches.empty() || ref.empty() || ref.back() != ']') return matches;
  const std::size_t open = ref.rfind('[');
  if (open == std::string_view::npos) return {};
  const auto k = parse_index(trim_spaces(ref.substr(open + 1, ref.size() - open - 2)));
  if (!k || *k < 1) return {};
  matches = match_tag_or_path(hierarchy, ref.substr(0, open));
  if (static_cast<std::size_t>(*k) > matches.size()) return {};
  return {matches[*k - 1]};
}

}  // namespace semcage
