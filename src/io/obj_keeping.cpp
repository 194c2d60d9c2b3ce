// Writing a deformed OBJ as the asset it was read from: every line but the vertex positions and
// normals goes out as it came in -- texture coordinates, materials (mtllib, usemtl), groups and
// objects, smoothing groups, vertex colours after the coordinates, comments, polygons with their
// v/vt/vn corners and their order -- so the result goes back into the user's pipeline.
//
// Normals follow the deformation gradient: each normal is moved by the gradient of every
// triangle it shades (normals are covectors: J^-T), averaged over those triangles (weighted by
// their deformed area), and renormalised. Authored normals (hard edges as split normals,
// smoothing groups, custom tweaks) therefore keep their relation to the surface: a normal shared
// by a smooth fan moves with the fan, split normals stay split, a rigid motion rotates them
// exactly. Recomputing them from the surface would lose whatever the artist set by hand.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/deformation_gradient.h"
#include "io/text_reader.h"
#include "semcage/io/mesh_io.h"

namespace semcage::io {
namespace {

struct Corner {
  std::int64_t v = -1, vn = -1;  ///< 0-based; -1 when absent or unusable
};

// An OBJ index as 0-based: positive ones count from 1, negative ones back from the `defined`
// elements so far. -1 when it is no index.
std::int64_t resolve(std::string_view token, std::int64_t defined) {
  const auto i = parse_int(token);
  if (!i || *i == 0) return -1;
  return *i > 0 ? *i - 1 : defined + *i;
}

Corner parse_corner(std::string_view token, std::int64_t vertices, std::int64_t normals) {
  Corner c;
  const auto slash = token.find('/');
  c.v = resolve(token.substr(0, slash), vertices);
  if (slash == std::string_view::npos) return c;
  const auto slash2 = token.find('/', slash + 1);
  if (slash2 != std::string_view::npos) c.vn = resolve(token.substr(slash2 + 1), normals);
  return c;
}

std::string_view keyword(std::string_view line) {
  const std::vector<std::string_view> t = split_whitespace(line.substr(0, line.find('#')));
  return t.empty() ? std::string_view() : t[0];
}

// What the writer needs from the rest file: its normals and, for each polygon, its corners.
struct ObjStructure {
  std::vector<Eigen::Vector3d> normals;
  std::vector<std::vector<Corner>> faces;
  std::vector<Eigen::Vector3d> rest;  ///< the rest positions, as the file has them
};

ObjStructure read_structure(std::string_view text) {
  ObjStructure s;
  LineCursor cur(text);
  for (std::string_view line; cur.next(line);) {
    const std::vector<std::string_view> t = split_whitespace(line.substr(0, line.find('#')));
    if (t.empty()) continue;
    if (t[0] == "v" || t[0] == "vn") {  // every vn counts for the corners' indices, even a bad one (NaN)
      Eigen::Vector3d x = Eigen::Vector3d::Constant(std::nan(""));
      for (std::size_t k = 0; k < 3 && k + 1 < t.size(); ++k)
        if (const auto d = parse_double(t[k + 1])) x[static_cast<Eigen::Index>(k)] = *d;
      (t[0] == "v" ? s.rest : s.normals).push_back(x);
    } else if (t[0] == "f") {
      std::vector<Corner>& face = s.faces.emplace_back();
      for (std::size_t k = 1; k < t.size(); ++k)
        face.push_back(
            parse_corner(t[k], static_cast<std::int64_t>(s.rest.size()), static_cast<std::int64_t>(s.normals.size())));
    }
  }
  return s;
}

// The deformed normals: each authored normal moved by the deformation gradient of every
// triangle it shades (io/deformation_gradient.h), averaged by the deformed triangles' areas.
// Entries are NaN for normals none of whose faces moved: those lines are kept as written.
std::vector<Eigen::Vector3d> deformed_normals(const ObjStructure& s, const MatrixX3d& V) {
  const auto nv = static_cast<std::int64_t>(s.rest.size());
  const auto nn = static_cast<std::int64_t>(s.normals.size());
  std::vector<Eigen::Vector3d> sum(s.normals.size(), Eigen::Vector3d::Zero());
  std::vector<bool> moved(s.normals.size(), false);  ///< some face it shades moved
  for (const std::vector<Corner>& face : s.faces) {
    bool usable = face.size() >= 3, unchanged = true;
    for (const Corner& c : face) usable = usable && c.v >= 0 && c.v < nv && c.v < V.rows();
    if (!usable) continue;
    for (const Corner& c : face) unchanged = unchanged && (V.row(c.v).transpose().array() == s.rest[c.v].array()).all();
    for (std::size_t i = 1; i + 1 < face.size(); ++i) {  // the polygon's fan, as the reader splits it
      const auto a = face[0].v, b = face[i].v, c = face[i + 1].v;
      const Eigen::Vector3d a2 = V.row(a).transpose(), b2 = V.row(b).transpose(), c2 = V.row(c).transpose();
      const double area = 0.5 * (b2 - a2).cross(c2 - a2).norm();
      const auto M = normal_transform(s.rest[a], s.rest[b], s.rest[c], a2, b2, c2);
      if (!M) continue;  // degenerate: no direction to follow
      for (const Corner& k : face) {
        if (k.vn < 0 || k.vn >= nn || !s.normals[k.vn].allFinite()) continue;
        const Eigen::Vector3d n = s.normals[k.vn];
        sum[k.vn] += area * (unchanged ? n : Eigen::Vector3d(*M * n)).normalized();
        if (!unchanged) moved[k.vn] = true;
      }
    }
  }
  std::vector<Eigen::Vector3d> out(s.normals.size(), Eigen::Vector3d::Constant(std::nan("")));
  for (std::size_t k = 0; k < out.size(); ++k)
    if (moved[k] && sum[k].norm() > 0) out[k] = sum[k].normalized();
  return out;
}

void append_number(std::string& s, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  s.append(buf, r.ptr);
}

// "KEY x y z" and whatever followed the three numbers on the line (w, colours, a comment).
void append_vector_line(std::string& s, std::string_view key, const Eigen::Vector3d& x, std::string_view line,
                        std::string_view eol) {
  std::string_view rest = line;
  for (int k = 0; k < 4; ++k) {  // skip the keyword and three numbers
    rest.remove_prefix(std::min(rest.find_first_not_of(" \t"), rest.size()));
    rest.remove_prefix(std::min(rest.find_first_of(" \t#"), rest.size()));
  }
  s += key;
  for (int k = 0; k < 3; ++k) {
    s += ' ';
    append_number(s, x[k]);
  }
  s += rest;
  s += eol;
}

}  // namespace

void write_obj_keeping(std::ostream& out, const Mesh& deformed, std::string_view source) {
  const ObjStructure structure = read_structure(source);
  const std::vector<Eigen::Vector3d> normals = deformed_normals(structure, deformed.V);
  std::string s;
  s.reserve(source.size() + source.size() / 8);
  if (source.substr(0, 3) == "\xEF\xBB\xBF") s += source.substr(0, 3);
  const std::string_view eol = source.find("\r\n") != std::string_view::npos ? "\r\n" : "\n";
  LineCursor cur(source);
  std::size_t v = 0, vn = 0;
  for (std::string_view line; cur.next(line);) {
    const std::string_view key = keyword(line);
    const bool has_xyz = split_whitespace(line.substr(0, line.find('#'))).size() >= 4;
    // A position or normal that did not move is written as it was, digit for digit.
    if (key == "v" && has_xyz && v < static_cast<std::size_t>(deformed.V.rows())) {
      const Eigen::Vector3d x = deformed.V.row(static_cast<Eigen::Index>(v)).transpose();
      const bool same = v < structure.rest.size() && (x.array() == structure.rest[v].array()).all();
      ++v;
      if (!same) {
        append_vector_line(s, "v", x, line, eol);
        continue;
      }
    } else if (key == "vn" && vn < normals.size()) {
      const Eigen::Vector3d n = normals[vn++];
      if (has_xyz && n.allFinite()) {
        append_vector_line(s, "vn", n, line, eol);
        continue;
      }
    }
    s += line;
    s += eol;
  }
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
}

}  // namespace semcage::io
