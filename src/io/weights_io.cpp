#include "semcage/io/weights_io.h"

#include "semcage/io/atomic_file.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <string_view>
#include <vector>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "semcage/core/error.h"
#include "semcage/core/memory.h"
#include "io/hash.h"
#include "io/text_reader.h"

namespace semcage::io {
namespace {

constexpr char kMagic[8] = {'S', 'C', 'W', 'G', 'H', 'T', '\r', '\n'};
constexpr std::uint32_t kVersion = 2;
static_assert(std::endian::native == std::endian::little, "weights_io assumes a little-endian host");

std::string lower_extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

void check_sizes(const std::string& name, const WeightMatrix& W, const Mesh& mesh, const Mesh& cage) {
  if (W.rows() != mesh.num_vertices() || W.cols() != cage.num_vertices())
    throw InputError(name, "weights are " + std::to_string(W.rows()) + " by " + std::to_string(W.cols()) +
                               " but the mesh has " + std::to_string(mesh.num_vertices()) + " vertices and the cage " +
                               std::to_string(cage.num_vertices()));
}

class ByteReader {
public:
  ByteReader(std::string_view data, const std::string& name) : data_(data), name_(name) {}
  template <class T>
  T read(const char* what) {
    T v;
    need(sizeof v, what);
    std::memcpy(&v, data_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  void need(std::size_t n, const char* what) const {
    if (n > data_.size() - pos_)
      throw InputError(name_, "truncated at byte " + std::to_string(pos_) + ": " + what + " needs " +
                                  std::to_string(n) + " bytes, " + std::to_string(data_.size() - pos_) + " left");
  }
  const char* take(std::size_t n, const char* what) {
    need(n, what);
    const char* p = data_.data() + pos_;
    pos_ += n;
    return p;
  }
  std::size_t remaining() const { return data_.size() - pos_; }

private:
  std::string_view data_;
  const std::string& name_;
  std::size_t pos_ = 0;
};

}  // namespace

WeightsData read_coord(std::istream& in, const std::string& name) {
  const std::string text = read_all(in, name);
  require_text(text, name);
  LineCursor lines(text);
  std::string_view line;
  WeightsData out;
  if (!lines.next(line)) throw InputError(name, 1, "empty file: expected the coordinate name");
  // A byte order mark after leading blanks is no part of the name either (written first in a
  // file, it would be skipped when read back: the name must not depend on it).
  std::string_view coordinate_name = trim(line);
  while (coordinate_name.substr(0, 3) == "\xEF\xBB\xBF") coordinate_name = trim(coordinate_name.substr(3));
  // The name is UTF-8 text (as in .scw): a stray byte such as 0xFE would be written first in the
  // file and read back as a UTF-16 byte order mark.
  if (const auto bad = invalid_utf8_offset(coordinate_name))
    throw InputError(name, 1,
                     "the coordinate name " + quote(coordinate_name) + " is not UTF-8 text (byte " +
                         std::to_string(*bad + 1) + "); save the file as UTF-8");
  out.coordinate_name = std::string(coordinate_name);
  if (!lines.next(line)) throw InputError(name, 2, "missing 'nModelVerts nCageVerts'");
  const auto sizes = split_whitespace(line);
  const auto nv = sizes.size() == 2 ? parse_int(sizes[0]) : std::nullopt;
  const auto nc = sizes.size() == 2 ? parse_int(sizes[1]) : std::nullopt;
  if (!nv || !nc || *nv < 0 || *nc < 0)
    throw InputError(name, 2, "expected 'nModelVerts nCageVerts', got " + quote(line));
  if (*nv == 0 || *nc == 0)
    throw InputError(name, 2, "weights need at least one model vertex and one cage vertex, got " + quote(line));
  // Each weight takes at least two bytes ("0 "), so the file bounds the allocation.
  const auto bytes_left = static_cast<std::int64_t>(lines.remaining_bytes());
  if (*nv > (bytes_left / 2) / *nc)
    throw InputError(name, 2,
                     std::to_string(*nv) + " x " + std::to_string(*nc) + " weights cannot fit in the " +
                         std::to_string(bytes_left) + " bytes that follow");
  require_memory(dense_weight_bytes(static_cast<double>(*nv), static_cast<double>(*nc)),
                 std::to_string(*nv) + " x " + std::to_string(*nc) + " dense weights", name);
  Weights W(*nv, *nc);
  for (std::int64_t i = 0; i < *nv; ++i) {
    if (!lines.next(line))
      throw InputError(name, lines.line_number() + 1,
                       "truncated: expected " + std::to_string(*nv) + " rows of weights, found " + std::to_string(i));
    std::int64_t j = 0;
    for (const auto token : split_whitespace(line)) {
      if (j == *nc)
        throw InputError(name, lines.line_number(),
                         "more than " + std::to_string(*nc) + " weights in row " + std::to_string(i));
      const auto v = parse_double(token);
      if (!v) throw InputError(name, lines.line_number(), "bad weight " + quote(token));
      W(i, j++) = *v;
    }
    if (j != *nc)
      throw InputError(
          name, lines.line_number(),
          "row " + std::to_string(i) + " has " + std::to_string(j) + " weights, expected " + std::to_string(*nc));
  }
  while (lines.next(line))
    if (!trim(line).empty())
      throw InputError(name, lines.line_number(), "unexpected data after the last row: " + quote(line));
  out.W = std::move(W);
  return out;
}

void write_coord(std::ostream& out, const WeightsData& weights) {
  out << weights.coordinate_name << "\n" << weights.W.rows() << " " << weights.W.cols() << "\n";
  std::array<char, 32> buf;
  std::string row;
  for (Eigen::Index i = 0; i < weights.W.rows(); ++i) {
    row.clear();
    for (Eigen::Index j = 0; j < weights.W.cols(); ++j) {
      const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), weights.W(i, j));
      if (j) row += ' ';
      row.append(buf.data(), r.ptr);
    }
    row += '\n';
    out.write(row.data(), static_cast<std::streamsize>(row.size()));
  }
}

namespace {

// What a .scw header says, once checked against the rest mesh and cage.
struct ScwHeader {
  std::string coordinate_name;
  std::uint64_t nv = 0, nc = 0;
  std::uint32_t storage = 0;  // 0 dense, 1 sparse, 2 dense with face weights, 3 float, 4 float with face weights
};

// The header up to the storage kind, refused unless it was written for exactly this rest mesh and
// cage; `r` is left at the weights.
ScwHeader read_scw_header(ByteReader& r, const Mesh& rest_mesh, const Mesh& rest_cage, const std::string& name) {
  if (std::memcmp(r.take(8, "the magic number"), kMagic, 8) != 0)
    throw InputError(name, "not a semcage weights file (bad magic number)");
  const auto version = r.read<std::uint32_t>("the version");
  if (version != 1 && version != kVersion)
    throw InputError(name, "format version " + std::to_string(version) + " is not supported (this build reads 1 to " +
                               std::to_string(kVersion) + ")");
  const auto name_len = r.read<std::uint32_t>("the name length");
  ScwHeader h;
  h.coordinate_name.assign(r.take(name_len, "the coordinate name"), name_len);
  // The name is one line of UTF-8 text, so that it can also head a .coord file.
  const auto bad = invalid_utf8_offset(h.coordinate_name);
  if (bad || h.coordinate_name.find_first_of(std::string_view("\r\n\0", 3)) != std::string::npos)
    throw InputError(name, "the coordinate name " + quote(h.coordinate_name) + " is not one line of UTF-8 text");
  const auto nv = r.read<std::uint64_t>("#V"), nc = r.read<std::uint64_t>("#C");
  const auto mesh_h = r.read<std::uint64_t>("the mesh hash"), cage_h = r.read<std::uint64_t>("the cage hash");
  if (nv != static_cast<std::uint64_t>(rest_mesh.num_vertices()) ||
      nc != static_cast<std::uint64_t>(rest_cage.num_vertices()))
    throw InputError(name, "stale: computed for " + std::to_string(nv) + " mesh vertices and " + std::to_string(nc) +
                               " cage vertices, but the mesh has " + std::to_string(rest_mesh.num_vertices()) +
                               " and the cage " + std::to_string(rest_cage.num_vertices()) +
                               "; recompute with `semcage weights`");
  const auto mh = mesh_hash(rest_mesh), ch = mesh_hash(rest_cage);
  if (mesh_h != mh)
    throw InputError(name, "stale: computed for another rest mesh (hash " + hash_hex(mesh_h) + ", this mesh is " +
                               hash_hex(mh) + "); recompute with `semcage weights`");
  if (cage_h != ch)
    throw InputError(name, "stale: computed for another rest cage (hash " + hash_hex(cage_h) + ", this cage is " +
                               hash_hex(ch) + "); recompute with `semcage weights`");
  std::uint32_t storage = 0;
  if (version >= 2) storage = r.read<std::uint32_t>("the storage kind");
  if (storage > 4)
    throw InputError(name, "unknown storage kind " + std::to_string(storage) +
                               " (0 dense, 1 sparse, 2 dense with face weights, 3 float, 4 float with face weights)");
  h.nv = nv;
  h.nc = nc;
  h.storage = storage;
  return h;
}

// Sparse weights (storage 1), straight into compressed rows once every row start, column and
// weight is checked.
WeightMatrix read_sparse_weights(ByteReader& r, std::uint64_t nv, std::uint64_t nc, const std::string& name) {
  const std::string dims = std::to_string(nv) + " x " + std::to_string(nc);
  // Sizes match real meshes; nnz is checked against them and against the bytes present
  // before anything is allocated.
  const auto nnz = r.read<std::uint64_t>("the number of weights kept");
  if (nnz > nv * nc) throw InputError(name, std::to_string(nnz) + " weights kept of a " + dims + " matrix");
  const std::size_t bytes = (nv + 1) * sizeof(std::int64_t) + nnz * (sizeof(std::uint32_t) + sizeof(double));
  if (r.remaining() != bytes)
    throw InputError(
        name, "expected " + std::to_string(bytes) + " bytes of sparse weights, found " + std::to_string(r.remaining()));
  require_memory(
      static_cast<double>(nnz * (sizeof(std::int64_t) + sizeof(double)) + (nv + 1) * sizeof(std::int64_t) * 2),
      dims + " sparse weights (" + std::to_string(nnz) + " kept)", name);
  std::vector<std::int64_t> starts(nv + 1);
  std::memcpy(starts.data(), r.take(starts.size() * sizeof(std::int64_t), "the row starts"),
              starts.size() * sizeof(std::int64_t));
  const char* cols = r.take(nnz * sizeof(std::uint32_t), "the column indices");
  const char* vals = r.take(nnz * sizeof(double), "the weights");
  if (starts.front() != 0 || starts.back() != static_cast<std::int64_t>(nnz))
    throw InputError(name, "row starts run from " + std::to_string(starts.front()) + " to " +
                               std::to_string(starts.back()) + ", expected 0 to " + std::to_string(nnz));
  // Straight into compressed rows: the file's layout is Eigen's, once checked.
  SparseWeights S(static_cast<Eigen::Index>(nv), static_cast<Eigen::Index>(nc));
  S.resizeNonZeros(static_cast<Eigen::Index>(nnz));
  for (std::uint64_t i = 0; i < nv; ++i)  // all of them first: a row must not run past nnz
    if (starts[i + 1] < starts[i])
      throw InputError(name, "row " + std::to_string(i) + " ends before it starts (" + std::to_string(starts[i]) +
                                 " > " + std::to_string(starts[i + 1]) + ")");
  std::copy(starts.begin(), starts.end(), S.outerIndexPtr());
  for (std::uint64_t i = 0; i < nv; ++i) {
    std::int64_t previous = -1;
    for (std::int64_t k = starts[i]; k < starts[i + 1]; ++k) {
      std::uint32_t j;
      double w;
      std::memcpy(&j, cols + k * sizeof j, sizeof j);
      std::memcpy(&w, vals + k * sizeof w, sizeof w);
      if (j >= nc || std::int64_t(j) <= previous)
        throw InputError(name, "row " + std::to_string(i) + ": column " + std::to_string(j) +
                                   (j >= nc ? " is out of range (" + std::to_string(nc) + " cage vertices)"
                                            : " is not after the previous one"));
      if (!std::isfinite(w))
        throw InputError(name, "row " + std::to_string(i) + ": weight " + std::to_string(w) + " is not finite");
      previous = j;
      S.innerIndexPtr()[k] = j;
      S.valuePtr()[k] = w;
    }
  }
  return WeightMatrix(std::move(S));
}

// Dense weights (storage 0, 2, 3, 4) in double or float, then Green's face weights where stored.
void read_dense_weights(ByteReader& r, const ScwHeader& h, const Mesh& rest_cage, const std::string& name,
                        WeightsData& out) {
  const std::uint64_t nv = h.nv, nc = h.nc;
  const std::uint32_t storage = h.storage;
  const std::string dims = std::to_string(nv) + " x " + std::to_string(nc);
  // Sizes now match real meshes, so nv * nc cannot be hostile; the byte count still must match.
  const bool single = storage >= 3;
  const bool with_faces = storage == 2 || storage == 4;
  const std::size_t count = static_cast<std::size_t>(nv * nc), entry = single ? sizeof(float) : sizeof(double);
  const std::size_t nf = static_cast<std::size_t>(rest_cage.num_faces());
  const std::size_t face_bytes = with_faces ? sizeof(std::uint64_t) + nv * nf * sizeof(double) : 0;
  if (r.remaining() != count * entry + face_bytes)
    throw InputError(name, "expected " + std::to_string(count * entry + face_bytes) + " bytes of weights, found " +
                               std::to_string(r.remaining()));
  require_memory(static_cast<double>(count * entry), dims + (single ? " dense float weights" : " dense weights"), name);
  if (single) {
    Eigen::MatrixXf W(static_cast<Eigen::Index>(nv), static_cast<Eigen::Index>(nc));
    advise_huge_pages(W.data(), count * entry);
    std::memcpy(W.data(), r.take(count * entry, "the weights"), count * entry);
    if (!W.allFinite()) throw InputError(name, "weights contain NaN or Inf");
    out.W = WeightMatrix(std::move(W));
  } else {
    Weights W(static_cast<Eigen::Index>(nv), static_cast<Eigen::Index>(nc));
    advise_huge_pages(W.data(), count * entry);
    std::memcpy(W.data(), r.take(count * entry, "the weights"), count * entry);
    if (!W.allFinite()) throw InputError(name, "weights contain NaN or Inf");
    out.W = std::move(W);
  }
  if (with_faces) {
    const auto file_nf = r.read<std::uint64_t>("#F");
    if (file_nf != nf)
      throw InputError(name, "stale: face weights for " + std::to_string(file_nf) + " cage faces, but the cage has " +
                                 std::to_string(nf) + "; recompute with `semcage weights`");
    require_memory(static_cast<double>(nv * nf * sizeof(double)),
                   std::to_string(nv) + " x " + std::to_string(nf) + " face weights", name);
    Eigen::MatrixXd psi(static_cast<Eigen::Index>(nv), static_cast<Eigen::Index>(nf));
    std::memcpy(psi.data(), r.take(nv * nf * sizeof(double), "the face weights"), nv * nf * sizeof(double));
    if (!psi.allFinite()) throw InputError(name, "face weights contain NaN or Inf");
    out.face_weights = std::move(psi);
  }
}

// A whole .scw file in memory (a stream's contents or a memory map), as read_weights_binary.
WeightsData parse_weights_binary(std::string_view data, const Mesh& rest_mesh, const Mesh& rest_cage,
                                 const std::string& name) {
  ByteReader r(data, name);
  const ScwHeader h = read_scw_header(r, rest_mesh, rest_cage, name);
  WeightsData out;
  out.coordinate_name = h.coordinate_name;
  if (h.storage == 1) {
    out.W = read_sparse_weights(r, h.nv, h.nc, name);
  } else {
    read_dense_weights(r, h, rest_cage, name, out);
  }
  return out;
}

/// A read-only memory map of a whole file, unmapped on destruction.
class MappedFile {
public:
  explicit MappedFile(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw InputError(path, "cannot open file");
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd);
      throw InputError(path, "not a regular file");
    }
    size_ = static_cast<std::size_t>(st.st_size);
    if (size_ > 0) {
      void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
      if (p == MAP_FAILED) {
        ::close(fd);
        throw InputError(path, "cannot map file into memory");
      }
      data_ = static_cast<const char*>(p);
      ::madvise(p, size_, MADV_SEQUENTIAL);
    }
    ::close(fd);
  }
  ~MappedFile() {
    if (data_ != nullptr) ::munmap(const_cast<char*>(data_), size_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  std::string_view view() const { return {data_ == nullptr ? "" : data_, size_}; }

private:
  const char* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace

WeightsData read_weights_binary(std::istream& in, const Mesh& rest_mesh, const Mesh& rest_cage,
                                const std::string& name) {
  const std::string data = read_all(in, name);
  return parse_weights_binary(data, rest_mesh, rest_cage, name);
}

void write_weights_binary(std::ostream& out, const WeightsData& weights, const Mesh& rest_mesh, const Mesh& rest_cage) {
  auto put = [&](const auto& v) { out.write(reinterpret_cast<const char*>(&v), sizeof v); };
  out.write(kMagic, 8);
  put(kVersion);
  put(static_cast<std::uint32_t>(weights.coordinate_name.size()));
  out.write(weights.coordinate_name.data(), static_cast<std::streamsize>(weights.coordinate_name.size()));
  put(static_cast<std::uint64_t>(weights.W.rows()));
  put(static_cast<std::uint64_t>(weights.W.cols()));
  put(mesh_hash(rest_mesh));
  put(mesh_hash(rest_cage));
  const WeightMatrix& W = weights.W;
  const bool faces = !weights.face_weights.empty();
  if (W.storage() == WeightStorage::Sparse && faces)
    throw std::invalid_argument("write_weights_binary: sparse weights with face weights are not supported");
  switch (W.storage()) {
    case WeightStorage::Sparse: {
      put(std::uint32_t{1});
      const SparseWeights& S = W.as_sparse();  // compressed (WeightMatrix keeps it so)
      put(static_cast<std::uint64_t>(S.nonZeros()));
      for (Eigen::Index i = 0; i <= S.rows(); ++i) put(static_cast<std::int64_t>(S.outerIndexPtr()[i]));
      for (Eigen::Index k = 0; k < S.nonZeros(); ++k) put(static_cast<std::uint32_t>(S.innerIndexPtr()[k]));
      out.write(reinterpret_cast<const char*>(S.valuePtr()),
                static_cast<std::streamsize>(S.nonZeros() * sizeof(double)));
      return;
    }
    case WeightStorage::Float:
      put(static_cast<std::uint32_t>(faces ? 4 : 3));
      out.write(reinterpret_cast<const char*>(W.as_float().data()),
                static_cast<std::streamsize>(W.as_float().size() * sizeof(float)));
      break;
    case WeightStorage::Double:
      put(static_cast<std::uint32_t>(faces ? 2 : 0));
      out.write(reinterpret_cast<const char*>(W.as_double().data()),
                static_cast<std::streamsize>(W.as_double().size() * sizeof(double)));
      break;
  }
  if (faces) {  // always float64 in the file; float ones are widened a column at a time
    const WeightMatrix& psi = weights.face_weights;
    put(static_cast<std::uint64_t>(psi.cols()));
    if (psi.storage() == WeightStorage::Double) {
      out.write(reinterpret_cast<const char*>(psi.as_double().data()),
                static_cast<std::streamsize>(psi.as_double().size() * sizeof(double)));
    } else {
      for (Eigen::Index f = 0; f < psi.cols(); ++f) {
        const Eigen::VectorXd column = psi.col(f);
        out.write(reinterpret_cast<const char*>(column.data()),
                  static_cast<std::streamsize>(column.size() * sizeof(double)));
      }
    }
  }
}

WeightsData load_weights(const std::string& path, const Mesh& rest_mesh, const Mesh& rest_cage) {
  const std::string ext = lower_extension(path);
  // Binary weights straight from a memory map into the matrix: one copy, at disk speed.
  if (ext == ".scw") return parse_weights_binary(MappedFile(path).view(), rest_mesh, rest_cage, path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file");
  if (ext == ".coord") {
    WeightsData w = read_coord(in, path);
    check_sizes(path, w.W, rest_mesh, rest_cage);
    return w;
  }
  throw InputError(path, "unknown weights format '" + ext + "' (expected .coord or .scw)");
}

void save_weights(const std::string& path, const WeightsData& weights, const Mesh& rest_mesh, const Mesh& rest_cage) {
  const std::string ext = lower_extension(path);
  if (ext != ".scw" && ext != ".coord")
    throw std::runtime_error(path + ": unknown weights format '" + ext + "' (expected .coord or .scw)");
  if (ext == ".coord" && !weights.face_weights.empty())
    throw std::runtime_error(path + ": " + weights.coordinate_name +
                             " have face weights, which .coord cannot hold; use .scw");
  write_file_atomically(path, [&](std::ostream& out) {
    if (ext == ".scw")
      write_weights_binary(out, weights, rest_mesh, rest_cage);
    else
      write_coord(out, weights);
  });
}

}  // namespace semcage::io
