// libFuzzer target for the weights readers: every input is read both as a .coord text file and
// as a .scw binary file (for a small fixed mesh and cage, so the hash and size checks can pass).
// Malformed input must surface as InputError. Whatever is read must survive a write-read round
// trip exactly; a .scw file that was accepted must be byte-for-byte what the writer produces for
// it, and must be refused (InputError) for another mesh. Anything else -- a crash, another
// exception, a sanitizer report, a huge allocation -- is a bug.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "semcage/core/error.h"
#include "semcage/io/weights_io.h"

namespace {

// A tetrahedron (4 vertices) as the rest mesh, the unit box (8 vertices, 12 triangles) as its
// cage: a valid .scw file for them holds 4 x 8 weights, 256 bytes.
const semcage::Mesh& fixed_mesh() {
  static const semcage::Mesh mesh = [] {
    semcage::Mesh m;
    m.V.resize(4, 3);
    m.V << 0.25, 0.25, 0.25, 0.75, 0.25, 0.25, 0.25, 0.75, 0.25, 0.25, 0.25, 0.75;
    m.F.resize(4, 3);
    m.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
    return m;
  }();
  return mesh;
}

const semcage::Mesh& fixed_cage() {
  static const semcage::Mesh cage = [] {
    semcage::Mesh m;
    m.V.resize(8, 3);
    for (int i = 0; i < 8; ++i) m.V.row(i) << (i & 1), ((i >> 1) & 1), ((i >> 2) & 1);
    m.F.resize(12, 3);
    m.F << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
    return m;
  }();
  return cage;
}

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz_weights_io: %s\n", what);
  std::abort();
}

// Over the stored coefficients, not Eigen's allFinite(): that walks every column even when there
// are no rows, and read_coord accepts "0 333333333333338" (0 rows, 3e14 columns).
bool all_finite(const semcage::WeightMatrix& W) {
  const auto finite = [](const auto* data, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k)
      if (!std::isfinite(data[k])) return false;
    return true;
  };
  switch (W.storage()) {
    case semcage::WeightStorage::Float:
      return finite(W.as_float().data(), W.stored());
    case semcage::WeightStorage::Sparse:
      return finite(W.as_sparse().valuePtr(), W.stored());
    default:
      return finite(W.as_double().data(), W.stored());
  }
}

// Exact equality, bit for bit where it matters (-0.0 vs 0.0 is a difference too).
bool same(const semcage::io::WeightsData& a, const semcage::io::WeightsData& b) {
  if (a.coordinate_name != b.coordinate_name || a.W.rows() != b.W.rows() || a.W.cols() != b.W.cols()) return false;
  auto same_values = [](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
    if (x.rows() != y.rows() || x.cols() != y.cols()) return false;
    for (Eigen::Index k = 0; k < x.size(); ++k)
      if (x.data()[k] != y.data()[k] || std::signbit(x.data()[k]) != std::signbit(y.data()[k])) return false;
    return true;
  };
  if (a.W.storage() != b.W.storage() || a.W.stored() != b.W.stored() ||
      !same_values(a.face_weights.to_dense(), b.face_weights.to_dense()))  // read back as double, always
    return false;
  switch (a.W.storage()) {  // float to double is exact, sign included
    case semcage::WeightStorage::Float:
      return same_values(a.W.as_float().cast<double>(), b.W.as_float().cast<double>());
    case semcage::WeightStorage::Sparse:
      return same_values(a.W.to_dense(), b.W.to_dense());
    default:
      return same_values(a.W.as_double(), b.W.as_double());
  }
}

std::string to_scw(const semcage::io::WeightsData& w) {
  std::ostringstream out(std::ios::out | std::ios::binary);
  semcage::io::write_weights_binary(out, w, fixed_mesh(), fixed_cage());
  return out.str();
}

void fuzz_coord(const std::string& bytes) {
  semcage::io::WeightsData w;
  try {
    std::istringstream in(bytes, std::ios::in | std::ios::binary);
    w = semcage::io::read_coord(in, "fuzz.coord");
  } catch (const semcage::InputError&) {
    return;
  }
  if (!all_finite(w.W)) fail("read_coord accepted a NaN or Inf weight");
  // An InputError from here on escapes on purpose: the writer produced a file its reader refuses.
  std::ostringstream out(std::ios::out | std::ios::binary);
  semcage::io::write_coord(out, w);
  std::istringstream again(out.str(), std::ios::in | std::ios::binary);
  if (!same(semcage::io::read_coord(again, "again.coord"), w)) fail(".coord write-read round trip changed the weights");
  // Weights of the right size for the fixed mesh and cage also go through the binary format.
  if (w.W.rows() == fixed_mesh().num_vertices() && w.W.cols() == fixed_cage().num_vertices()) {
    std::istringstream scw(to_scw(w), std::ios::in | std::ios::binary);
    if (!same(semcage::io::read_weights_binary(scw, fixed_mesh(), fixed_cage(), "again.scw"), w))
      fail(".coord -> .scw round trip changed the weights");
  }
}

void fuzz_scw(const std::string& bytes) {
  semcage::io::WeightsData w;
  try {
    std::istringstream in(bytes, std::ios::in | std::ios::binary);
    w = semcage::io::read_weights_binary(in, fixed_mesh(), fixed_cage(), "fuzz.scw");
  } catch (const semcage::InputError&) {
    return;
  }
  if (w.W.rows() != fixed_mesh().num_vertices() || w.W.cols() != fixed_cage().num_vertices())
    fail("read_weights_binary returned weights of the wrong size");
  if (!all_finite(w.W)) fail("read_weights_binary accepted a NaN or Inf weight");
  // A current (version 2) file is exactly what the writer makes of what was read; a version 1
  // file (still read) is rewritten as version 2 with the same weights.
  const bool version_1 = bytes.size() >= 12 && bytes.compare(8, 4, std::string("\x01\0\0\0", 4)) == 0;
  const std::string rewritten = to_scw(w);
  if (!version_1 && rewritten != bytes) fail("an accepted .scw file differs from what the writer produces for it");
  if (version_1) {
    std::istringstream again(rewritten, std::ios::in | std::ios::binary);
    if (!same(semcage::io::read_weights_binary(again, fixed_mesh(), fixed_cage(), "again.scw"), w))
      fail("a version 1 .scw file rewritten as version 2 changed the weights");
  }
  // The same file for another rest mesh (here: mesh and cage swapped) is stale.
  try {
    std::istringstream in(bytes, std::ios::in | std::ios::binary);
    semcage::io::read_weights_binary(in, fixed_cage(), fixed_mesh(), "swapped.scw");
    fail("read_weights_binary accepted a file computed for another mesh");
  } catch (const semcage::InputError&) {}
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  fuzz_coord(bytes);
  fuzz_scw(bytes);
  return 0;
}
