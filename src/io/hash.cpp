#include "io/hash.h"

#include <cstring>

namespace semcage::io {
namespace {

struct Fnv1a {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  }
  template <class T>
  void value(T v) {
    bytes(&v, sizeof v);
  }
};

}  // namespace

std::uint64_t mesh_hash(const Mesh& mesh) {
  Fnv1a f;
  f.value<std::int64_t>(mesh.num_vertices());
  f.value<std::int64_t>(mesh.num_faces());
  for (Eigen::Index i = 0; i < mesh.num_vertices(); ++i)
    for (int k = 0; k < 3; ++k) f.value<double>(mesh.V(i, k) == 0.0 ? 0.0 : mesh.V(i, k));  // -0 == 0
  for (Eigen::Index i = 0; i < mesh.num_faces(); ++i)
    for (int k = 0; k < 3; ++k) f.value<std::int32_t>(mesh.F(i, k));
  return f.h;
}

std::string hash_hex(std::uint64_t h) {
  static const char* hex = "0123456789abcdef";
  std::string s = "0x";
  for (int i = 15; i >= 0; --i) s += hex[(h >> (4 * i)) & 15];
  return s;
}

}  // namespace semcage::io
