#include "semcage/io/mesh_io.h"

#include "semcage/io/atomic_file.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "semcage/core/error.h"
#include "io/deformation_gradient.h"
#include "io/gltf_io.h"
#include "io/text_reader.h"

namespace semcage::io {
namespace {

constexpr std::int64_t kMaxIndexable = std::numeric_limits<int>::max();

// face_index_error for a 0-based corner (OFF, PLY) of a mesh declaring `num_vertices`, of which
// int indices reach no further than kMaxIndexable; "" when the corner is valid.
std::string corner_error(std::int64_t index, std::int64_t num_vertices) {
  return face_index_error(index, std::min(num_vertices, kMaxIndexable + 1));
}

// face_index_error for an OBJ index counting back from the `defined` vertices so far (-1 the
// last), with that count: "face index -4 out of range (-3..-1): 3 vertices defined so far".
std::string relative_index_error(std::int64_t index, std::int64_t defined) {
  const std::int64_t reach = std::min(defined, kMaxIndexable);
  return face_index_error(index, reach, static_cast<int>(-reach)) + ": " + std::to_string(defined) +
         " vertices defined so far";
}

// Splits off the next space/tab separated token without allocating; empty when none is left.
std::string_view next_token(std::string_view& s) {
  std::size_t i = 0;
  while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
  std::size_t j = i;
  while (j < s.size() && s[j] != ' ' && s[j] != '\t' && s[j] != '\r') ++j;
  const std::string_view tok = s.substr(i, j - i);
  s.remove_prefix(j);
  return tok;
}

std::string_view strip_comment(std::string_view line) {
  const auto hash = line.find('#');
  return hash == std::string_view::npos ? line : line.substr(0, hash);
}

// Eigen matrices are column-major, the readers collect row-major; one copy at the end.
Mesh make_mesh(const std::vector<double>& coords, const std::vector<int>& tris) {
  using RowV = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
  using RowF = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
  Mesh m;
  const auto nv = static_cast<Eigen::Index>(coords.size() / 3);
  const auto nf = static_cast<Eigen::Index>(tris.size() / 3);
  m.V = Eigen::Map<const RowV>(coords.data(), nv, 3);
  m.F = Eigen::Map<const RowF>(tris.data(), nf, 3);
  return m;
}

// Fan around the first corner keeps the polygon's orientation and, for convex polygons, a valid
// triangulation; the triangles replace the polygon in place so face order is kept.
void fan_triangulate(const std::vector<int>& corners, std::vector<int>& tris, MeshReadInfo* info) {
  for (std::size_t i = 1; i + 1 < corners.size(); ++i) {
    tris.push_back(corners[0]);
    tris.push_back(corners[i]);
    tris.push_back(corners[i + 1]);
  }
  if (corners.size() > 3 && info) ++info->polygons_triangulated;
}

// ---------------------------------------------------------------------------------------------
// OBJ

Mesh read_obj_text(std::string_view text, const std::string& name, MeshReadInfo* info) {
  require_text(text, name);
  // OBJ lets a face name a vertex defined further down the file. Positive indices are therefore
  // resolved against the final vertex count; the (rare) ones beyond the count at their line are
  // remembered with the line so the error, if any, still points at the face. Negative indices
  // are relative to the vertices defined so far, as the format says, and are checked at once.
  struct ForwardRef {
    std::size_t line;
    std::int64_t index;
  };
  std::vector<ForwardRef> forward;
  std::vector<double> coords;
  std::vector<int> tris;
  std::vector<int> corners;
  coords.reserve(text.size() / 12);
  tris.reserve(text.size() / 8);

  LineCursor cur(text);
  std::string_view line;
  while (cur.next(line)) {
    std::string_view rest = strip_comment(line);
    const std::string_view key = next_token(rest);
    if (key == "v") {
      for (int k = 0; k < 3; ++k) {
        const std::string_view tok = next_token(rest);
        if (tok.empty())
          throw InputError(name, cur.line_number(), "vertex has " + std::to_string(k) + " coordinates (need 3)");
        const auto x = parse_double(tok);
        if (!x)
          throw InputError(name, cur.line_number(),
                           "bad vertex coordinate " + quote(tok) + " (expected a finite number)");
        coords.push_back(*x);
      }
      // A fourth component (w) or per-vertex colours may follow; positions are all we keep.
    } else if (key == "f") {
      const auto defined = static_cast<std::int64_t>(coords.size() / 3);
      corners.clear();
      for (std::string_view tok = next_token(rest); !tok.empty(); tok = next_token(rest)) {
        // Corner forms: v, v/vt, v//vn, v/vt/vn. Only v is used, but the others must be sane.
        const auto slash = tok.find('/');
        const std::string_view vpart = tok.substr(0, slash);
        bool ok = true;
        if (slash != std::string_view::npos) {
          std::string_view tail = tok.substr(slash + 1);
          const auto slash2 = tail.find('/');
          const std::string_view vt = tail.substr(0, slash2);
          const std::string_view vn = slash2 == std::string_view::npos ? std::string_view() : tail.substr(slash2 + 1);
          if (slash2 == std::string_view::npos && vt.empty()) ok = false;  // "v/"
          if (slash2 != std::string_view::npos && vn.empty()) ok = false;  // "v/vt/" or "v//"
          if (!vt.empty() && !parse_int(vt)) ok = false;
          if (!vn.empty() && !parse_int(vn)) ok = false;
        }
        const auto idx = ok ? parse_int(vpart) : std::nullopt;
        if (!idx) throw InputError(name, cur.line_number(), "bad face corner " + quote(tok));
        const std::int64_t i = *idx;
        if (i == 0) throw InputError(name, cur.line_number(), "face index 0 is invalid (OBJ indices start at 1)");
        if (i < 0) {
          if (defined + i < 0) throw InputError(name, cur.line_number(), relative_index_error(i, defined));
          corners.push_back(static_cast<int>(defined + i));
        } else {
          if (i > kMaxIndexable) throw InputError(name, cur.line_number(), face_index_error(i, kMaxIndexable, 1));
          if (i > defined) forward.push_back({cur.line_number(), i});
          corners.push_back(static_cast<int>(i - 1));
        }
      }
      if (corners.size() < 3)
        throw InputError(name, cur.line_number(),
                         "face with " + std::to_string(corners.size()) + " corners (need at least 3)");
      fan_triangulate(corners, tris, info);
    }
    // Everything else (vt, vn, o, g, s, usemtl, mtllib, l, unknown keywords) is not geometry we
    // keep and is ignored.
  }

  const auto total = static_cast<std::int64_t>(coords.size() / 3);
  if (total > kMaxIndexable) throw InputError(name, "too many vertices (" + std::to_string(total) + ")");
  for (const ForwardRef& r : forward)
    if (std::string e = face_index_error(r.index, total, 1); !e.empty()) throw InputError(name, r.line, e);
  return make_mesh(coords, tris);
}

// ---------------------------------------------------------------------------------------------
// OFF

// Returns true for OFF header keywords whose vertex lines start with x y z: OFF with any of the
// ST (texture), C (colour) and N (normal) prefixes. The extra per-vertex values are ignored.
bool is_off_keyword(std::string_view t) {
  if (t.size() < 3 || t.substr(t.size() - 3) != "OFF") return false;
  std::string_view prefix = t.substr(0, t.size() - 3);
  if (prefix.starts_with("ST")) prefix.remove_prefix(2);
  bool c = false, n = false;
  for (char ch : prefix) {
    if (ch == 'C' && !c) {
      c = true;
    } else if (ch == 'N' && !n) {
      n = true;
    } else {
      return false;
    }
  }
  return true;
}

// The lines of an OFF file, read past those with nothing on them once comments are removed.
struct OffLines {
  explicit OffLines(std::string_view text) : cur(text) {}
  // Next line with something on it after comments are removed.
  bool next_content(std::string_view& out) {
    while (cur.next(line)) {
      out = trim(strip_comment(line));
      if (!out.empty()) return true;
    }
    return false;
  }
  LineCursor cur;
  std::string_view line;
};

// The header ("OFF" with its prefixes, or none) and the counts: #V and #F, checked against the
// bytes left.
std::pair<std::int64_t, std::int64_t> read_off_counts(OffLines& in, const std::string& name) {
  std::string_view content;
  if (!in.next_content(content)) throw InputError(name, in.cur.line_number(), "empty OFF file");
  {
    std::string_view probe = content;
    const std::string_view first = next_token(probe);
    if (is_off_keyword(first)) {
      const std::string_view after = trim(probe);
      if (after.starts_with("BINARY")) throw InputError(name, in.cur.line_number(), "binary OFF is not supported");
      if (after.empty()) {
        if (!in.next_content(content)) throw InputError(name, in.cur.line_number(), "missing counts after OFF header");
      } else {
        content = after;
      }
    } else if (first.ends_with("OFF")) {
      throw InputError(name, in.cur.line_number(),
                       "unsupported OFF variant " + quote(first) + " (only 3D OFF is read)");
    } else if (!parse_int(first)) {
      throw InputError(name, in.cur.line_number(), "expected 'OFF' header or counts, got " + quote(first));
    }
  }

  std::int64_t counts[3] = {0, 0, 0};
  int ncounts = 0;
  for (std::string_view tok = next_token(content); !tok.empty(); tok = next_token(content)) {
    const auto v = parse_int(tok);
    if (!v || *v < 0 || ncounts == 3)
      throw InputError(name, in.cur.line_number(), "bad counts: expected 'vertices faces [edges]', got " + quote(tok));
    counts[ncounts++] = *v;
  }
  if (ncounts < 2) throw InputError(name, in.cur.line_number(), "bad counts: expected 'vertices faces [edges]'");
  const std::int64_t nv = counts[0];
  const std::int64_t nf = counts[1];

  // Smallest possible records: "0 0 0\n" and "3 0 1 2\n"; the last line may lack its newline.
  // Checked before reserving so a hostile header cannot make us allocate.
  const auto left = static_cast<std::int64_t>(in.cur.remaining_bytes());
  if (nv > (left + 1) / 6 || nv > kMaxIndexable)
    throw InputError(name, in.cur.line_number(),
                     "vertex count " + std::to_string(nv) + " exceeds what the file can hold (" + std::to_string(left) +
                         " bytes left)");
  if (nf > (left + 1 - nv * 6) / 8)
    throw InputError(name, in.cur.line_number(),
                     "face count " + std::to_string(nf) + " exceeds what the file can hold (" + std::to_string(left) +
                         " bytes left)");
  return {nv, nf};
}

// The #V vertex lines, x y z first (what follows is ignored): #V x 3 coordinates, row by row.
std::vector<double> read_off_vertices(OffLines& in, std::int64_t nv, const std::string& name) {
  std::vector<double> coords;
  coords.reserve(static_cast<std::size_t>(nv) * 3);
  std::string_view content;
  for (std::int64_t i = 0; i < nv; ++i) {
    if (!in.next_content(content))
      throw InputError(name, in.cur.line_number(),
                       "unexpected end of file: read " + std::to_string(i) + " of " + std::to_string(nv) + " vertices");
    for (int k = 0; k < 3; ++k) {
      const std::string_view tok = next_token(content);
      if (tok.empty())
        throw InputError(name, in.cur.line_number(),
                         "vertex " + std::to_string(i) + " has " + std::to_string(k) + " coordinates (need 3)");
      const auto x = parse_double(tok);
      if (!x)
        throw InputError(name, in.cur.line_number(),
                         "bad vertex coordinate " + quote(tok) + " (expected a finite number)");
      coords.push_back(*x);
    }
  }
  return coords;
}

// The #F face lines, "n i_0 ... i_n-1" (a colour may follow), fan-triangulated: the corners of
// the triangles, three by three.
std::vector<int> read_off_faces(OffLines& in, std::int64_t nv, std::int64_t nf, const std::string& name,
                                MeshReadInfo* info) {
  std::vector<int> tris;
  tris.reserve(static_cast<std::size_t>(nf) * 3);
  std::vector<int> corners;
  std::string_view content;
  for (std::int64_t f = 0; f < nf; ++f) {
    if (!in.next_content(content))
      throw InputError(name, in.cur.line_number(),
                       "unexpected end of file: read " + std::to_string(f) + " of " + std::to_string(nf) + " faces");
    const std::string_view ntok = next_token(content);
    const auto n = parse_int(ntok);
    if (!n) throw InputError(name, in.cur.line_number(), "bad face corner count " + quote(ntok));
    if (*n < 3)
      throw InputError(name, in.cur.line_number(), "face with " + std::to_string(*n) + " corners (need at least 3)");
    corners.clear();
    for (std::int64_t k = 0; k < *n; ++k) {
      const std::string_view tok = next_token(content);
      if (tok.empty())
        throw InputError(name, in.cur.line_number(),
                         "face announces " + std::to_string(*n) + " corners but has " + std::to_string(k));
      const auto idx = parse_int(tok);
      if (!idx) throw InputError(name, in.cur.line_number(), "bad face index " + quote(tok));
      if (std::string e = corner_error(*idx, nv); !e.empty()) throw InputError(name, in.cur.line_number(), e);
      corners.push_back(static_cast<int>(*idx));
    }
    // Anything left on the line is a face colour.
    fan_triangulate(corners, tris, info);
  }
  return tris;
}

Mesh read_off_text(std::string_view text, const std::string& name, MeshReadInfo* info) {
  require_text(text, name);
  OffLines in(text);
  const auto [nv, nf] = read_off_counts(in, name);
  const std::vector<double> coords = read_off_vertices(in, nv, name);
  const std::vector<int> tris = read_off_faces(in, nv, nf, name, info);
  return make_mesh(coords, tris);
}

// ---------------------------------------------------------------------------------------------
// Writing a file back as it was read, with the edit (shared by the OFF and PLY keepers)

// Where one value lies in a file: bytes (binary) or a token (text); size 0: absent.
struct Span {
  std::size_t offset = 0, size = 0;
};

// `source` with each span of `edits` (in increasing order, not overlapping) replaced by its text.
std::string replaced(std::string_view source, const std::vector<std::pair<Span, std::string>>& edits) {
  std::string s;
  s.reserve(source.size());
  std::size_t copied = 0;
  for (const auto& [span, text] : edits) {
    s.append(source.substr(copied, span.offset - copied));
    s += text;
    copied = span.offset + span.size;
  }
  s.append(source.substr(copied));
  return s;
}

// The vertices whose position changed, and those in a face with one that did (their normals
// move); `faces` gets the rest mesh's faces.
std::pair<std::vector<bool>, std::vector<bool>> moved_and_touched(const Mesh& rest, const Mesh& deformed,
                                                                  std::vector<std::array<int, 3>>& faces) {
  const auto nv = static_cast<std::size_t>(rest.V.rows());
  std::vector<bool> moved(nv, false), touched(nv, false);
  for (std::size_t i = 0; i < nv; ++i)
    moved[i] =
        (rest.V.row(static_cast<Eigen::Index>(i)).array() != deformed.V.row(static_cast<Eigen::Index>(i)).array())
            .any();
  for (Eigen::Index f = 0; f < rest.F.rows(); ++f) {
    faces.push_back({rest.F(f, 0), rest.F(f, 1), rest.F(f, 2)});
    if (moved[faces.back()[0]] || moved[faces.back()[1]] || moved[faces.back()[2]])
      for (const int v : faces.back()) touched[static_cast<std::size_t>(v)] = true;
  }
  return {moved, touched};
}

std::vector<Eigen::Vector3d> rows_of(const MatrixX3d& V) {
  std::vector<Eigen::Vector3d> out(static_cast<std::size_t>(V.rows()));
  for (Eigen::Index i = 0; i < V.rows(); ++i) out[static_cast<std::size_t>(i)] = V.row(i).transpose();
  return out;
}

// Each OFF vertex line's x y z (and, for NOFF and its kin, nx ny nz) tokens; empty unless every
// vertex has them.
std::vector<std::array<Span, 6>> off_vertex_spans(std::string_view text, bool normals) {
  OffLines in(text);
  std::int64_t nv = 0;
  try {
    nv = read_off_counts(in, "<off>").first;
  } catch (const InputError&) {
    return {};
  }
  std::vector<std::array<Span, 6>> out;
  std::string_view content;
  for (std::int64_t i = 0; i < nv && in.next_content(content); ++i) {
    std::array<Span, 6> spans{};
    for (int k = 0; k < (normals ? 6 : 3); ++k) {
      const std::string_view tok = next_token(content);
      if (tok.empty()) return {};
      spans[static_cast<std::size_t>(k)] = {static_cast<std::size_t>(tok.data() - text.data()), tok.size()};
    }
    out.push_back(spans);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// PLY

enum class PlyType { Int8, Uint8, Int16, Uint16, Int32, Uint32, Float32, Float64 };

std::optional<PlyType> ply_type(std::string_view t) {
  if (t == "char" || t == "int8") return PlyType::Int8;
  if (t == "uchar" || t == "uint8") return PlyType::Uint8;
  if (t == "short" || t == "int16") return PlyType::Int16;
  if (t == "ushort" || t == "uint16") return PlyType::Uint16;
  if (t == "int" || t == "int32") return PlyType::Int32;
  if (t == "uint" || t == "uint32") return PlyType::Uint32;
  if (t == "float" || t == "float32") return PlyType::Float32;
  if (t == "double" || t == "float64") return PlyType::Float64;
  return std::nullopt;
}

std::size_t type_size(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::Uint8:
      return 1;
    case PlyType::Int16:
    case PlyType::Uint16:
      return 2;
    case PlyType::Int32:
    case PlyType::Uint32:
    case PlyType::Float32:
      return 4;
    case PlyType::Float64:
      return 8;
  }
  return 1;
}

bool is_integral(PlyType t) { return t != PlyType::Float32 && t != PlyType::Float64; }

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;  // item type for lists
  bool is_list = false;
  PlyType count_type = PlyType::Uint8;
};

struct PlyElement {
  std::string name;
  std::int64_t count = 0;
  std::size_t line = 0;
  std::vector<PlyProperty> props;
};

enum class PlyFormat { Ascii, BinaryLE, BinaryBE };

// Which property of an element plays which role while reading.
enum class Role { Skip, X, Y, Z, Faces };

std::vector<Role> roles_for(const PlyElement& e, bool is_vertex, bool is_face, const std::string& name) {
  std::vector<Role> roles(e.props.size(), Role::Skip);
  int found[3] = {-1, -1, -1};
  int face_list = -1;
  for (std::size_t p = 0; p < e.props.size(); ++p) {
    const PlyProperty& prop = e.props[p];
    if (is_vertex && (prop.name == "x" || prop.name == "y" || prop.name == "z")) {
      const int axis = prop.name[0] - 'x';
      if (prop.is_list) throw InputError(name, e.line, "vertex property '" + prop.name + "' must not be a list");
      if (found[axis] >= 0) throw InputError(name, e.line, "duplicate vertex property '" + prop.name + "'");
      found[axis] = static_cast<int>(p);
      roles[p] = static_cast<Role>(static_cast<int>(Role::X) + axis);
    }
    if (is_face && (prop.name == "vertex_indices" || prop.name == "vertex_index")) {
      if (!prop.is_list) throw InputError(name, e.line, "face property '" + prop.name + "' must be a list");
      if (face_list >= 0) throw InputError(name, e.line, "face element has more than one vertex index list");
      if (!is_integral(prop.type))
        throw InputError(name, e.line, "face property '" + prop.name + "' must hold integers");
      face_list = static_cast<int>(p);
      roles[p] = Role::Faces;
    }
  }
  if (is_vertex) {
    for (int a = 0; a < 3; ++a)
      if (found[a] < 0)
        throw InputError(name, e.line,
                         std::string("vertex element has no '") + static_cast<char>('x' + a) + "' property");
  }
  if (is_face && face_list < 0)
    throw InputError(name, e.line, "face element has no 'vertex_indices' (or 'vertex_index') list");
  return roles;
}

// Scalar value of any PLY type, read from raw bytes in the file's byte order.
struct Scalar {
  bool integral;
  std::int64_t i;
  double d;
};

template <typename T>
Scalar as_scalar(const unsigned char* b) {
  T v;
  std::memcpy(&v, b, sizeof(T));
  if constexpr (std::is_integral_v<T>) {
    return {true, static_cast<std::int64_t>(v), static_cast<double>(v)};
  } else {
    return {false, 0, static_cast<double>(v)};
  }
}

Scalar decode(const char* p, PlyType t, bool swap) {
  unsigned char b[8];
  const std::size_t n = type_size(t);
  std::memcpy(b, p, n);
  if (swap) std::reverse(b, b + n);
  switch (t) {
    case PlyType::Int8:
      return as_scalar<std::int8_t>(b);
    case PlyType::Uint8:
      return as_scalar<std::uint8_t>(b);
    case PlyType::Int16:
      return as_scalar<std::int16_t>(b);
    case PlyType::Uint16:
      return as_scalar<std::uint16_t>(b);
    case PlyType::Int32:
      return as_scalar<std::int32_t>(b);
    case PlyType::Uint32:
      return as_scalar<std::uint32_t>(b);
    case PlyType::Float32:
      return as_scalar<float>(b);
    case PlyType::Float64:
      return as_scalar<double>(b);
  }
  return {true, 0, 0.0};
}

// Reader state shared by the ascii and binary element loops.
struct PlyTarget {
  std::int64_t num_vertices = 0;  // declared in the header, so faces can be checked at once
  std::vector<double> coords;
  std::vector<int> tris;
  std::vector<int> corners;
};

// Binary data: every error names the absolute byte offset of the value that failed.
class BinaryReader {
public:
  BinaryReader(std::string_view text, std::size_t pos, bool swap, const std::string& name)
      : text_(text), pos_(pos), swap_(swap), name_(name) {}

  std::size_t remaining() const { return text_.size() - pos_; }

  void read_element(const PlyElement& e, const std::vector<Role>& roles, PlyTarget& out, MeshReadInfo* info) {
    std::size_t min_record = 0;
    for (const PlyProperty& p : e.props) min_record += type_size(p.is_list ? p.count_type : p.type);
    if (min_record == 0 || e.count == 0) return;  // nothing stored per record
    // Checked before anything is reserved; for fixed-size records this is also where a
    // truncated file shows up, hence the record the data would end in.
    if (static_cast<std::uint64_t>(e.count) > remaining() / min_record)
      throw InputError(name_, "byte " + std::to_string(pos_) + ": element '" + e.name + "' count " +
                                  std::to_string(e.count) + " exceeds what the file can hold (" +
                                  std::to_string(remaining()) + " bytes left, at least " + std::to_string(min_record) +
                                  " per record: truncated in record " + std::to_string(remaining() / min_record) +
                                  " or a bad count)");
    const bool vertex = e.name == "vertex";
    const bool face = e.name == "face";
    if (vertex && e.count > kMaxIndexable)
      throw InputError(name_, "vertex count " + std::to_string(e.count) + " is too large for int indices");
    if (vertex) out.coords.reserve(static_cast<std::size_t>(e.count) * 3);
    if (face) out.tris.reserve(static_cast<std::size_t>(e.count) * 3);

    for (std::int64_t r = 0; r < e.count; ++r) {
      double xyz[3] = {0, 0, 0};
      for (std::size_t p = 0; p < e.props.size(); ++p) {
        const PlyProperty& prop = e.props[p];
        if (!prop.is_list) {
          const std::size_t at = pos_;
          const char* bytes = take(type_size(prop.type), e, r);
          if (roles[p] == Role::Skip) continue;
          const double v = decode(bytes, prop.type, swap_).d;
          if (!std::isfinite(v))
            throw InputError(name_, "byte " + std::to_string(at) + ": vertex " + std::to_string(r) +
                                        " has a non-finite '" + prop.name + "'");
          xyz[static_cast<int>(roles[p]) - static_cast<int>(Role::X)] = v;
          continue;
        }
        const std::size_t at = pos_;
        const Scalar c = decode(take(type_size(prop.count_type), e, r), prop.count_type, swap_);
        const std::size_t item = type_size(prop.type);
        // Beyond the bytes left even at one byte per item is nonsense; a count that merely
        // overruns the data is reported as truncation by take().
        if (!c.integral || c.i < 0 || static_cast<std::uint64_t>(c.i) > remaining())
          throw InputError(name_, "byte " + std::to_string(at) + ": element '" + e.name + "' record " +
                                      std::to_string(r) + ": list count " +
                                      (c.integral ? std::to_string(c.i) : std::to_string(c.d)) +
                                      " is negative or exceeds the " + std::to_string(remaining()) + " bytes left");
        if (roles[p] != Role::Faces) {
          take(static_cast<std::size_t>(c.i) * item, e, r);
          continue;
        }
        if (c.i < 3)
          throw InputError(name_, "byte " + std::to_string(at) + ": face " + std::to_string(r) + " has " +
                                      std::to_string(c.i) + " corners (need at least 3)");
        out.corners.clear();
        for (std::int64_t k = 0; k < c.i; ++k) {
          const std::size_t iat = pos_;
          const Scalar idx = decode(take(item, e, r), prop.type, swap_);
          if (std::string e = corner_error(idx.i, out.num_vertices); !e.empty())
            throw InputError(name_, "byte " + std::to_string(iat) + ": face " + std::to_string(r) + ": " + e);
          out.corners.push_back(static_cast<int>(idx.i));
        }
        fan_triangulate(out.corners, out.tris, info);
      }
      if (vertex) out.coords.insert(out.coords.end(), xyz, xyz + 3);
    }
  }

private:
  const char* take(std::size_t n, const PlyElement& e, std::int64_t record) {
    if (n > remaining())
      throw InputError(name_, "byte " + std::to_string(pos_) + ": truncated data in element '" + e.name + "' record " +
                                  std::to_string(record) + " (need " + std::to_string(n) + " bytes, " +
                                  std::to_string(remaining()) + " left)");
    const char* p = text_.data() + pos_;
    pos_ += n;
    return p;
  }

  std::string_view text_;
  std::size_t pos_;
  bool swap_;
  const std::string& name_;
};

// Ascii data is a whitespace separated token stream (records usually, but not necessarily, one
// per line); the line of each token is tracked for messages.
class AsciiReader {
public:
  AsciiReader(std::string_view text, std::size_t pos, std::size_t line, const std::string& name)
      : text_(text), pos_(pos), line_(line), name_(name) {}

  void read_element(const PlyElement& e, const std::vector<Role>& roles, PlyTarget& out, MeshReadInfo* info) {
    if (e.props.empty() || e.count == 0) return;
    // Each value needs a digit and a separator; the final newline may be missing.
    const std::uint64_t min_record = 2 * e.props.size();
    if (static_cast<std::uint64_t>(e.count) > (remaining() + 1) / min_record)
      throw InputError(name_, line_,
                       "element '" + e.name + "' count " + std::to_string(e.count) +
                           " exceeds what the file can hold (" + std::to_string(remaining()) + " bytes left)");
    const bool vertex = e.name == "vertex";
    const bool face = e.name == "face";
    if (vertex && e.count > kMaxIndexable)
      throw InputError(name_, "vertex count " + std::to_string(e.count) + " is too large for int indices");
    if (vertex) out.coords.reserve(static_cast<std::size_t>(e.count) * 3);
    if (face) out.tris.reserve(static_cast<std::size_t>(e.count) * 3);

    for (std::int64_t r = 0; r < e.count; ++r) {
      double xyz[3] = {0, 0, 0};
      for (std::size_t p = 0; p < e.props.size(); ++p) {
        const PlyProperty& prop = e.props[p];
        if (!prop.is_list) {
          const std::string_view tok = token(e, r);
          if (roles[p] == Role::Skip) continue;
          const auto v = parse_double(tok);
          if (!v)
            throw InputError(
                name_, line_,
                "bad vertex coordinate " + quote(tok) + " for '" + prop.name + "' (expected a finite number)");
          xyz[static_cast<int>(roles[p]) - static_cast<int>(Role::X)] = *v;
          continue;
        }
        const std::string_view ctok = token(e, r);
        const auto c = parse_int(ctok);
        if (!c || *c < 0 || static_cast<std::uint64_t>(*c) > remaining())
          throw InputError(name_, line_,
                           "element '" + e.name + "' record " + std::to_string(r) + ": bad list count " + quote(ctok));
        if (roles[p] != Role::Faces) {
          for (std::int64_t k = 0; k < *c; ++k) token(e, r);
          continue;
        }
        if (*c < 3)
          throw InputError(name_, line_,
                           "face " + std::to_string(r) + " has " + std::to_string(*c) + " corners (need at least 3)");
        out.corners.clear();
        for (std::int64_t k = 0; k < *c; ++k) {
          const std::string_view tok = token(e, r);
          const auto idx = parse_int(tok);
          if (!idx) throw InputError(name_, line_, "bad face index " + quote(tok));
          if (std::string e = corner_error(*idx, out.num_vertices); !e.empty()) throw InputError(name_, line_, e);
          out.corners.push_back(static_cast<int>(*idx));
        }
        fan_triangulate(out.corners, out.tris, info);
      }
      if (vertex) out.coords.insert(out.coords.end(), xyz, xyz + 3);
    }
  }

private:
  std::size_t remaining() const { return text_.size() - pos_; }

  std::string_view token(const PlyElement& e, std::int64_t record) {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++line_;
      } else if (c != ' ' && c != '\t' && c != '\r') {
        break;
      }
      ++pos_;
    }
    if (pos_ >= text_.size())
      throw InputError(name_, line_,
                       "unexpected end of file in element '" + e.name + "' record " + std::to_string(record) + " of " +
                           std::to_string(e.count));
    const std::size_t b = pos_;
    while (pos_ < text_.size() && text_[pos_] != ' ' && text_[pos_] != '\t' && text_[pos_] != '\r' &&
           text_[pos_] != '\n')
      ++pos_;
    return text_.substr(b, pos_ - b);
  }

  std::string_view text_;
  std::size_t pos_;
  std::size_t line_;  // line of the current position (1-based)
  const std::string& name_;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
  std::size_t data_offset = 0;  ///< byte offset of the first element's data
  std::size_t data_line = 0;    ///< the line the data starts on (ascii)
};

PlyHeader read_ply_header(std::string_view text, const std::string& name) {
  require_text(text, name, /*binary_allowed=*/true);  // the body of a binary PLY is binary
  LineCursor cur(text);
  std::string_view line;
  if (!cur.next(line) || trim(line) != "ply") throw InputError(name, 1, "not a PLY file (first line must be 'ply')");
  std::optional<PlyFormat> format;
  std::vector<PlyElement> elements;
  bool ended = false;
  while (cur.next(line)) {
    const std::vector<std::string_view> tok = split_whitespace(trim(line));
    if (tok.empty()) continue;
    const std::size_t ln = cur.line_number();
    const std::string_view key = tok[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "end_header") {
      ended = true;
      break;
    }
    if (key == "format") {
      if (tok.size() != 3) throw InputError(name, ln, "expected 'format TYPE 1.0'");
      if (tok[1] == "ascii") {
        format = PlyFormat::Ascii;
      } else if (tok[1] == "binary_little_endian") {
        format = PlyFormat::BinaryLE;
      } else if (tok[1] == "binary_big_endian") {
        format = PlyFormat::BinaryBE;
      } else {
        throw InputError(name, ln, "unknown PLY format " + quote(tok[1]));
      }
      if (parse_double(tok[2]) != 1.0) throw InputError(name, ln, "unsupported PLY version " + quote(tok[2]));
    } else if (key == "element") {
      if (tok.size() != 3) throw InputError(name, ln, "expected 'element NAME COUNT'");
      const auto n = parse_int(tok[2]);
      if (!n || *n < 0) throw InputError(name, ln, "bad element count " + quote(tok[2]));
      for (const PlyElement& e : elements)
        if (e.name == tok[1]) throw InputError(name, ln, "duplicate element " + quote(tok[1]));
      elements.push_back({std::string(tok[1]), *n, ln, {}});
    } else if (key == "property") {
      if (elements.empty()) throw InputError(name, ln, "property before any element");
      PlyProperty prop;
      if (tok.size() >= 2 && tok[1] == "list") {
        if (tok.size() != 5) throw InputError(name, ln, "expected 'property list COUNTTYPE ITEMTYPE NAME'");
        const auto ct = ply_type(tok[2]);
        const auto it = ply_type(tok[3]);
        if (!ct) throw InputError(name, ln, "unknown property type " + quote(tok[2]));
        if (!it) throw InputError(name, ln, "unknown property type " + quote(tok[3]));
        if (!is_integral(*ct)) throw InputError(name, ln, "list count type " + quote(tok[2]) + " is not an integer");
        prop = {std::string(tok[4]), *it, true, *ct};
      } else {
        if (tok.size() != 3) throw InputError(name, ln, "expected 'property TYPE NAME'");
        const auto t = ply_type(tok[1]);
        if (!t) throw InputError(name, ln, "unknown property type " + quote(tok[1]));
        prop = {std::string(tok[2]), *t, false, PlyType::Uint8};
      }
      elements.back().props.push_back(std::move(prop));
    } else {
      throw InputError(name, ln, "unknown PLY header line " + quote(key));
    }
  }
  if (!ended) throw InputError(name, cur.line_number(), "missing 'end_header'");
  if (!format) throw InputError(name, cur.line_number(), "missing 'format' line in PLY header");

  return {*format, std::move(elements), cur.offset(), cur.line_number() + 1};
}

Mesh read_ply_text(std::string_view text, const std::string& name, MeshReadInfo* info) {
  const PlyHeader header = read_ply_header(text, name);
  const std::vector<PlyElement>& elements = header.elements;
  PlyTarget target;
  const PlyElement* vertex = nullptr;
  for (const PlyElement& e : elements)
    if (e.name == "vertex") vertex = &e;
  if (!vertex) throw InputError(name, header.data_line - 1, "PLY file has no 'vertex' element");
  target.num_vertices = vertex->count;

  std::vector<std::vector<Role>> roles;
  for (const PlyElement& e : elements) roles.push_back(roles_for(e, &e == vertex, e.name == "face", name));

  if (header.format == PlyFormat::Ascii) {
    AsciiReader reader(text, header.data_offset, header.data_line, name);
    for (std::size_t i = 0; i < elements.size(); ++i) reader.read_element(elements[i], roles[i], target, info);
  } else {
    const bool file_le = header.format == PlyFormat::BinaryLE;
    const bool swap = file_le != (std::endian::native == std::endian::little);
    BinaryReader reader(text, header.data_offset, swap, name);
    for (std::size_t i = 0; i < elements.size(); ++i) reader.read_element(elements[i], roles[i], target, info);
  }
  // Trailing bytes after the last element are tolerated (some writers pad).
  return make_mesh(target.coords, target.tris);
}

// ---------------------------------------------------------------------------------------------
// A PLY written back as it was read (every element, property and type, comments, byte order),
// with the edit: x y z of moved vertices, and nx ny nz moved by the deformation gradient (J^-T,
// as for OBJ) where their faces moved; every other byte is the file's.

constexpr const char* kKept[6] = {"x", "y", "z", "nx", "ny", "nz"};

struct PlyVertexLayout {
  std::vector<std::array<Span, 6>> spans;  ///< per vertex: x y z nx ny nz
  std::array<PlyType, 6> types{};
  bool normals = false;
};

// The spans of the vertex element's values, walking every element before it. Empty when the data
// ends early (it was read before, so it does not).
PlyVertexLayout ply_vertex_layout(std::string_view text, const PlyHeader& h) {
  PlyVertexLayout out;
  const bool swap =
      h.format != PlyFormat::Ascii && (h.format == PlyFormat::BinaryLE) != (std::endian::native == std::endian::little);
  std::size_t pos = h.data_offset;
  const auto token = [&]() -> Span {
    while (pos < text.size() && std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
    const std::size_t b = pos;
    while (pos < text.size() && !std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
    return {b, pos - b};
  };
  for (const PlyElement& e : h.elements) {
    const bool vertex = e.name == "vertex";
    std::array<int, 6> role;
    role.fill(-1);
    if (vertex)
      for (std::size_t p = 0; p < e.props.size(); ++p)
        for (int k = 0; k < 6; ++k)
          if (!e.props[p].is_list && e.props[p].name == kKept[k])
            role[static_cast<std::size_t>(k)] = static_cast<int>(p), out.types[k] = e.props[p].type;
    out.normals = vertex ? role[3] >= 0 && role[4] >= 0 && role[5] >= 0 : out.normals;
    for (std::int64_t r = 0; r < e.count; ++r) {
      std::array<Span, 6> spans{};
      for (std::size_t p = 0; p < e.props.size(); ++p) {
        const PlyProperty& prop = e.props[p];
        Span value;
        if (h.format == PlyFormat::Ascii && prop.is_list) {
          const Span c = token();
          const auto n = parse_int(text.substr(c.offset, c.size));
          if (!n || *n < 0) return {};
          for (std::int64_t k = 0; k < *n; ++k) token();
          continue;
        }
        if (h.format == PlyFormat::Ascii) {
          value = token();
          if (value.size == 0) return {};
        } else if (prop.is_list) {
          const std::size_t cs = type_size(prop.count_type);
          if (pos + cs > text.size()) return {};
          const std::int64_t n = decode(text.data() + pos, prop.count_type, swap).i;
          pos += cs;
          if (n < 0 || static_cast<std::uint64_t>(n) * type_size(prop.type) > text.size() - pos) return {};
          pos += static_cast<std::size_t>(n) * type_size(prop.type);
          continue;
        } else {
          value = {pos, type_size(prop.type)};
          if (pos + value.size > text.size()) return {};
          pos += value.size;
        }
        for (int k = 0; k < 6; ++k)
          if (role[static_cast<std::size_t>(k)] == static_cast<int>(p)) spans[static_cast<std::size_t>(k)] = value;
      }
      if (vertex) out.spans.push_back(spans);
    }
    if (vertex) return out;
  }
  return out;
}

double value_at(std::string_view text, const Span& s, PlyType t, bool ascii, bool swap) {
  if (ascii) return parse_double(text.substr(s.offset, s.size)).value_or(0.0);
  return decode(text.data() + s.offset, t, swap).d;
}

// `v` in the property's type: as bytes in the file's order, or as ascii text.
std::string encoded(double v, PlyType t, bool ascii, bool swap) {
  constexpr double kFloatMax = std::numeric_limits<float>::max();
  if (t == PlyType::Float32) v = std::clamp(v, -kFloatMax, kFloatMax);  // a float property holds no more
  char buf[32];
  if (ascii) {
    const auto r = t == PlyType::Float32   ? std::to_chars(buf, buf + sizeof buf, static_cast<float>(v))
                   : t == PlyType::Float64 ? std::to_chars(buf, buf + sizeof buf, v)
                                           : std::to_chars(buf, buf + sizeof buf, std::llround(v));
    return std::string(buf, r.ptr);
  }
  unsigned char b[8];
  const auto put = [&](auto x) { std::memcpy(b, &x, sizeof x); };
  const double c = std::isfinite(v) ? v : 0.0;
  switch (t) {
    case PlyType::Int8:
      put(static_cast<std::int8_t>(std::clamp(std::llround(c), -128LL, 127LL)));
      break;
    case PlyType::Uint8:
      put(static_cast<std::uint8_t>(std::clamp(std::llround(c), 0LL, 255LL)));
      break;
    case PlyType::Int16:
      put(static_cast<std::int16_t>(std::clamp(std::llround(c), -32768LL, 32767LL)));
      break;
    case PlyType::Uint16:
      put(static_cast<std::uint16_t>(std::clamp(std::llround(c), 0LL, 65535LL)));
      break;
    case PlyType::Int32:
      put(static_cast<std::int32_t>(std::clamp(std::llround(c), -2147483648LL, 2147483647LL)));
      break;
    case PlyType::Uint32:
      put(static_cast<std::uint32_t>(std::clamp(std::llround(c), 0LL, 4294967295LL)));
      break;
    case PlyType::Float32:
      put(static_cast<float>(v));
      break;
    case PlyType::Float64:
      put(v);
      break;
  }
  const std::size_t n = type_size(t);
  if (swap) std::reverse(b, b + n);
  return std::string(reinterpret_cast<const char*>(b), n);
}

// ---------------------------------------------------------------------------------------------
// Writers

// Shortest representation that parses back to the same double: exact round trips, small files.
void append_double(std::string& s, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  s.append(buf, r.ptr);
}

void append_int(std::string& s, long long v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  s.append(buf, r.ptr);
}

template <typename T>
void append_le(std::string& s, T v) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
  s.append(reinterpret_cast<const char*>(b), sizeof(T));
}

void append_vertices(std::string& s, const Mesh& mesh) {
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (k) s += ' ';
      append_double(s, mesh.V(i, k));
    }
    s += '\n';
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public API

const char* assimp_extensions() {
  return ".fbx .dae .3ds .stl .x3d .x .lwo .lws .ase .ms3d .b3d .ac .md2 .md3 .md5mesh .smd .3mf .dxf .cob .irrmesh "
         ".ogex .q3o .nff";
}

MeshFormat mesh_format_from_path(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".obj") return MeshFormat::Obj;
  if (ext == ".off") return MeshFormat::Off;
  if (ext == ".ply") return MeshFormat::Ply;
  if (ext == ".gltf") return MeshFormat::Gltf;
  if (ext == ".glb") return MeshFormat::Glb;
  if (!ext.empty() && (std::string(assimp_extensions()) + " ").find(ext + " ") != std::string::npos)
    return MeshFormat::Assimp;
  throw InputError(path, "unknown mesh format " + quote(ext.empty() ? std::string("(none)") : ext) +
                             " (supported: .obj, .off, .ply, .gltf, .glb; through Assimp: " + assimp_extensions() +
                             ")");
}

Mesh read_obj(std::istream& in, const std::string& name, MeshReadInfo* info) {
  if (info) *info = MeshReadInfo{};
  const std::string text = read_all(in, name);
  return read_obj_text(text, name, info);
}

Mesh read_off(std::istream& in, const std::string& name, MeshReadInfo* info) {
  if (info) *info = MeshReadInfo{};
  const std::string text = read_all(in, name);
  return read_off_text(text, name, info);
}

Mesh read_ply(std::istream& in, const std::string& name, MeshReadInfo* info) {
  if (info) *info = MeshReadInfo{};
  const std::string text = read_all(in, name);
  return read_ply_text(text, name, info);
}

Mesh read_mesh(const std::string& path, MeshReadInfo* info, MeshSource* source) {
  const MeshFormat format = mesh_format_from_path(path);
  if (format == MeshFormat::Gltf || format == MeshFormat::Glb || format == MeshFormat::Assimp) {
    MeshSource ignored;
    return format == MeshFormat::Assimp ? read_with_assimp(path, info, source ? source : &ignored)
                                        : read_gltf_file(path, info, source ? source : &ignored);
  }
  if (source && (format == MeshFormat::Obj || format == MeshFormat::Ply || format == MeshFormat::Off)) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "cannot open file");
    if (info) *info = MeshReadInfo{};
    *source = MeshSource{};
    source->format = format;
    source->text = read_all(in, path);
    return format == MeshFormat::Obj   ? read_obj_text(source->text, path, info)
           : format == MeshFormat::Ply ? read_ply_text(source->text, path, info)
                                       : read_off_text(source->text, path, info);
  }
  if (source) {
    *source = MeshSource{};
    source->format = format;
  }
  return read_mesh(path, info);
}

Mesh read_mesh(const std::string& path, MeshReadInfo* info) {
  const MeshFormat format = mesh_format_from_path(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file");
  switch (format) {
    case MeshFormat::Obj:
      return read_obj(in, path, info);
    case MeshFormat::Off:
      return read_off(in, path, info);
    case MeshFormat::Ply:
      return read_ply(in, path, info);
    case MeshFormat::Gltf:
    case MeshFormat::Glb:
    case MeshFormat::Assimp:
      break;
  }
  return read_mesh(path, info, nullptr);
}

void write_obj(std::ostream& out, const Mesh& mesh) {
  std::string s;
  s.reserve(static_cast<std::size_t>(mesh.V.rows() * 64 + mesh.F.rows() * 24));
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    s += "v ";
    for (int k = 0; k < 3; ++k) {
      if (k) s += ' ';
      append_double(s, mesh.V(i, k));
    }
    s += '\n';
  }
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    s += 'f';
    for (int k = 0; k < 3; ++k) {
      s += ' ';
      append_int(s, static_cast<long long>(mesh.F(f, k)) + 1);
    }
    s += '\n';
  }
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
}

void write_off(std::ostream& out, const Mesh& mesh) {
  std::string s = "OFF\n";
  s.reserve(static_cast<std::size_t>(mesh.V.rows() * 64 + mesh.F.rows() * 24));
  append_int(s, mesh.V.rows());
  s += ' ';
  append_int(s, mesh.F.rows());
  s += " 0\n";
  append_vertices(s, mesh);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    s += '3';
    for (int k = 0; k < 3; ++k) {
      s += ' ';
      append_int(s, mesh.F(f, k));
    }
    s += '\n';
  }
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
}

void write_ply(std::ostream& out, const Mesh& mesh, PlyEncoding encoding) {
  const bool ascii = encoding == PlyEncoding::Ascii;
  std::string s = "ply\n";
  s += ascii ? "format ascii 1.0\n" : "format binary_little_endian 1.0\n";
  s += "comment written by semcage\nelement vertex ";
  append_int(s, mesh.V.rows());
  s += "\nproperty double x\nproperty double y\nproperty double z\nelement face ";
  append_int(s, mesh.F.rows());
  s += "\nproperty list uchar int vertex_indices\nend_header\n";
  if (ascii) {
    append_vertices(s, mesh);
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
      s += '3';
      for (int k = 0; k < 3; ++k) {
        s += ' ';
        append_int(s, mesh.F(f, k));
      }
      s += '\n';
    }
  } else {
    s.reserve(s.size() + static_cast<std::size_t>(mesh.V.rows() * 24 + mesh.F.rows() * 13));
    for (Eigen::Index i = 0; i < mesh.V.rows(); ++i)
      for (int k = 0; k < 3; ++k) append_le<double>(s, mesh.V(i, k));
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
      s += static_cast<char>(3);
      for (int k = 0; k < 3; ++k) append_le<std::int32_t>(s, mesh.F(f, k));
    }
  }
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
}

namespace {
[[noreturn]] void refuse_assimp_output(const std::string& path) {
  throw InputError(path,
                   "semcage reads this format through Assimp but does not write it: save as .gltf or .glb "
                   "(every attribute kept), or .obj, .off, .ply");
}
}  // namespace

void write_ply_keeping(std::ostream& out, const Mesh& deformed, std::string_view source) {
  PlyHeader header;
  Mesh rest;
  try {
    header = read_ply_header(source, "<ply>");
    rest = read_ply_text(source, "<ply>", nullptr);
  } catch (const InputError&) {
    return write_ply(out, deformed);  // not a PLY semcage reads: nothing to keep
  }
  const PlyVertexLayout layout = ply_vertex_layout(source, header);
  if (static_cast<Eigen::Index>(layout.spans.size()) != deformed.V.rows() || rest.V.rows() != deformed.V.rows() ||
      rest.F != deformed.F)
    return write_ply(out, deformed);
  const bool ascii = header.format == PlyFormat::Ascii;
  const bool swap = !ascii && (header.format == PlyFormat::BinaryLE) != (std::endian::native == std::endian::little);
  const auto nv = static_cast<std::size_t>(rest.V.rows());
  std::vector<std::array<int, 3>> faces;
  const auto [moved, touched] = moved_and_touched(rest, deformed, faces);
  std::vector<Eigen::Vector3d> normals;
  if (layout.normals) {
    std::vector<Eigen::Vector3d> n(nv);
    for (std::size_t i = 0; i < nv; ++i)
      for (int k = 0; k < 3; ++k) n[i][k] = value_at(source, layout.spans[i][3 + k], layout.types[3 + k], ascii, swap);
    normals = moved_vertex_vectors(rows_of(rest.V), rows_of(deformed.V), faces, n, true);
  }
  // The changed values put where theirs were (binary values keep their size, ascii tokens may not).
  std::vector<std::pair<Span, std::string>> edits;
  for (std::size_t i = 0; i < nv; ++i)
    for (int k = 0; k < 6; ++k) {
      const bool position = k < 3;
      if (position ? !moved[i] : !(layout.normals && touched[i])) continue;
      const double v = position ? deformed.V(static_cast<Eigen::Index>(i), k) : normals[i][k - 3];
      edits.emplace_back(layout.spans[i][static_cast<std::size_t>(k)],
                         encoded(v, layout.types[static_cast<std::size_t>(k)], ascii, swap));
    }
  const std::string s = replaced(source, edits);
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
}

void write_off_keeping(std::ostream& out, const Mesh& deformed, std::string_view source) {
  Mesh rest;
  try {
    rest = read_off_text(source, "<off>", nullptr);
  } catch (const InputError&) {
    return write_off(out, deformed);
  }
  std::string_view first;
  {
    OffLines in(source);
    std::string_view content;
    if (in.next_content(content)) first = next_token(content);
  }
  const bool normals = is_off_keyword(first) && first.substr(0, first.size() - 3).find('N') != std::string_view::npos;
  const std::vector<std::array<Span, 6>> spans = off_vertex_spans(source, normals);
  if (static_cast<Eigen::Index>(spans.size()) != deformed.V.rows() || rest.V.rows() != deformed.V.rows() ||
      rest.F != deformed.F)
    return write_off(out, deformed);
  const auto nv = static_cast<std::size_t>(rest.V.rows());
  std::vector<std::array<int, 3>> faces;
  const auto [moved, touched] = moved_and_touched(rest, deformed, faces);
  std::vector<Eigen::Vector3d> n(nv, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; normals && i < nv; ++i)
    for (int k = 0; k < 3; ++k)
      n[i][k] = parse_double(source.substr(spans[i][3 + k].offset, spans[i][3 + k].size)).value_or(0.0);
  if (normals) n = moved_vertex_vectors(rows_of(rest.V), rows_of(deformed.V), faces, n, true);
  std::vector<std::pair<Span, std::string>> edits;
  for (std::size_t i = 0; i < nv; ++i)
    for (int k = 0; k < 6; ++k) {
      if (k < 3 ? !moved[i] : !(normals && touched[i])) continue;
      std::string number;
      append_double(number, k < 3 ? deformed.V(static_cast<Eigen::Index>(i), k) : n[i][k - 3]);
      edits.emplace_back(spans[i][static_cast<std::size_t>(k)], number);
    }
  const std::string s = replaced(source, edits);
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
}

void write_mesh(const std::string& path, const Mesh& mesh, const MeshSource& source) {
  write_mesh(path, mesh, source, MeshWriteOptions{source.parts ? &*source.parts : nullptr});
}

void write_mesh(const std::string& path, const Mesh& mesh, const MeshSource& source, const MeshWriteOptions& options) {
  const MeshFormat format = mesh_format_from_path(path);  // InputError is a runtime_error
  if (format == MeshFormat::Assimp) refuse_assimp_output(path);
  if (format == MeshFormat::Gltf || format == MeshFormat::Glb) return write_gltf_file(path, mesh, source, options);
  if (!source.text.empty() && source.format == MeshFormat::Ply && format == MeshFormat::Ply)
    return write_file_atomically(path, [&](std::ostream& out) { write_ply_keeping(out, mesh, source.text); });
  if (!source.text.empty() && source.format == MeshFormat::Off && format == MeshFormat::Off)
    return write_file_atomically(path, [&](std::ostream& out) { write_off_keeping(out, mesh, source.text); });
  if (source.empty() || source.format != MeshFormat::Obj || format != MeshFormat::Obj) return write_mesh(path, mesh);
  write_file_atomically(path, [&](std::ostream& out) { write_obj_keeping(out, mesh, source.text); });
}

void write_mesh(const std::string& path, const Mesh& mesh) {
  const MeshFormat format = mesh_format_from_path(path);  // InputError is a runtime_error
  if (format == MeshFormat::Assimp) refuse_assimp_output(path);
  if (format == MeshFormat::Gltf || format == MeshFormat::Glb) return write_gltf_file(path, mesh, MeshSource{}, {});
  write_file_atomically(path, [&](std::ostream& out) {
    switch (format) {
      case MeshFormat::Obj:
        write_obj(out, mesh);
        break;
      case MeshFormat::Off:
        write_off(out, mesh);
        break;
      case MeshFormat::Ply:
        write_ply(out, mesh, PlyEncoding::BinaryLittleEndian);
        break;
      case MeshFormat::Gltf:
      case MeshFormat::Glb:
      case MeshFormat::Assimp:
        break;  // written (or refused) above
    }
  });
}

}  // namespace semcage::io
