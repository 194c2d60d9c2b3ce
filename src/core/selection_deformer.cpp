#include "semcage/core/selection_deformer.h"

#include <cstdint>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define SEMCAGE_DEFORM_X86 1
#endif

#include "core/parallel.h"

namespace semcage {
namespace {

// The per-vertex planes, in the order data_ keeps them.
enum Plane { kRx, kRy, kRz, kPx, kPy, kPz, kW };

struct DeformArgs {
  const float* plane[SelectionDeformer::kStride];
  float m[9];  ///< row-major
  float t[3];
  double *x, *y, *z;
};

inline void deform_one(const DeformArgs& a, std::ptrdiff_t i) {
  const float px = a.plane[kPx][i], py = a.plane[kPy][i], pz = a.plane[kPz][i], w = a.plane[kW][i];
  a.x[i] = a.plane[kRx][i] + (a.m[0] * px + a.m[1] * py + a.m[2] * pz + w * a.t[0]);
  a.y[i] = a.plane[kRy][i] + (a.m[3] * px + a.m[4] * py + a.m[5] * pz + w * a.t[1]);
  a.z[i] = a.plane[kRz][i] + (a.m[6] * px + a.m[7] * py + a.m[8] * pz + w * a.t[2]);
}

void deform_portable(const DeformArgs& a, std::ptrdiff_t b, std::ptrdiff_t e) {
  for (std::ptrdiff_t i = b; i < e; ++i) deform_one(a, i);
}

#if SEMCAGE_DEFORM_X86
// Eight vertices a step: 7 float loads, 9 FMAs per coordinate triple, and the results widened to
// double and written with non-temporal stores (the output is written once per frame and read by
// the upload, so bringing its old contents into the cache first, as a plain store does, is a
// third of the traffic wasted).
__attribute__((target("avx2,fma"))) void deform_avx2(const DeformArgs& a, std::ptrdiff_t b, std::ptrdiff_t e) {
  // Peel until the outputs are 32-byte aligned; stream only when all three columns are.
  std::ptrdiff_t i = b;
  while (i < e && (reinterpret_cast<std::uintptr_t>(a.x + i) & 31) != 0) deform_one(a, i++);
  const bool stream =
      ((reinterpret_cast<std::uintptr_t>(a.y + i) | reinterpret_cast<std::uintptr_t>(a.z + i)) & 31) == 0;
  __m256 m[9], t[3];
  for (int k = 0; k < 9; ++k) m[k] = _mm256_set1_ps(a.m[k]);
  for (int k = 0; k < 3; ++k) t[k] = _mm256_set1_ps(a.t[k]);
  double* out[3] = {a.x, a.y, a.z};
  for (; i + 8 <= e; i += 8) {
    const __m256 px = _mm256_loadu_ps(a.plane[kPx] + i), py = _mm256_loadu_ps(a.plane[kPy] + i),
                 pz = _mm256_loadu_ps(a.plane[kPz] + i), w = _mm256_loadu_ps(a.plane[kW] + i);
    for (int c = 0; c < 3; ++c) {
      __m256 v = _mm256_mul_ps(w, t[c]);
      v = _mm256_fmadd_ps(m[3 * c], px, v);
      v = _mm256_fmadd_ps(m[3 * c + 1], py, v);
      v = _mm256_fmadd_ps(m[3 * c + 2], pz, v);
      v = _mm256_add_ps(_mm256_loadu_ps(a.plane[kRx + c] + i), v);
      const __m256d lo = _mm256_cvtps_pd(_mm256_castps256_ps128(v));
      const __m256d hi = _mm256_cvtps_pd(_mm256_extractf128_ps(v, 1));
      if (stream) {
        _mm256_stream_pd(out[c] + i, lo);
        _mm256_stream_pd(out[c] + i + 4, hi);
      } else {
        _mm256_storeu_pd(out[c] + i, lo);
        _mm256_storeu_pd(out[c] + i + 4, hi);
      }
    }
  }
  for (; i < e; ++i) deform_one(a, i);
  if (stream) _mm_sfence();
}
#endif

using DeformKernel = void (*)(const DeformArgs&, std::ptrdiff_t, std::ptrdiff_t);

DeformKernel best_deform_kernel() {
#if SEMCAGE_DEFORM_X86
  static const DeformKernel k =
      __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") ? deform_avx2 : deform_portable;
  return k;
#else
  return deform_portable;
#endif
}

}  // namespace

void SelectionDeformer::allocate(Eigen::Index n) {
  n_ = n;
  // Planes padded to 16 floats (64 bytes) so that each starts as aligned as the first.
  stride_ = (n + 15) / 16 * 16;
  data_.assign(static_cast<std::size_t>(stride_) * kStride, 0.0f);
}

void SelectionDeformer::prepare(const WeightMatrix& W, const MatrixX3d& C, const std::vector<int>& selection,
                                const MatrixX3d& V, unsigned threads) {
  allocate(V.rows());
  std::vector<char> in_selection(static_cast<std::size_t>(W.cols()), 0);
  for (const int j : selection) in_selection[static_cast<std::size_t>(j)] = 1;
  parallel_for_blocks(
      n_,
      [&](std::ptrdiff_t b, std::ptrdiff_t e) {
        // Accumulated in double over the block.
        const Eigen::Index m = e - b;
        Eigen::MatrixX3d P(m, 3);
        Eigen::VectorXd w(m);
        W.selection_sums(selection, in_selection, C, b, P, w);
        for (int c = 0; c < 3; ++c) {
          float* r = plane(kRx + c);
          float* p = plane(kPx + c);
          for (Eigen::Index k = 0; k < m; ++k) {
            r[b + k] = static_cast<float>(V(b + k, c) - P(k, c));
            p[b + k] = static_cast<float>(P(k, c));
          }
        }
        float* wp = plane(kW);
        for (Eigen::Index k = 0; k < m; ++k) wp[b + k] = static_cast<float>(w(k));
      },
      threads, 4096);
}

void SelectionDeformer::prepare_all(const MatrixX3d& V) {
  allocate(V.rows());
  for (int c = 0; c < 3; ++c) {
    float* p = plane(kPx + c);
    for (Eigen::Index i = 0; i < n_; ++i) p[i] = static_cast<float>(V(i, c));
  }
  float* w = plane(kW);
  for (Eigen::Index i = 0; i < n_; ++i) w[i] = 1.0f;
}

void SelectionDeformer::deform(const Eigen::Matrix3d& M, const Eigen::Vector3d& t, MatrixX3d& V,
                               unsigned threads) const {
  DeformArgs a{};
  for (int k = 0; k < kStride; ++k) a.plane[k] = plane(k);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) a.m[3 * r + c] = static_cast<float>(M(r, c));
    a.t[r] = static_cast<float>(t(r));
  }
  a.x = V.col(0).data();
  a.y = V.col(1).data();
  a.z = V.col(2).data();
  const DeformKernel kernel = best_deform_kernel();
  // Blocks of a multiple of 8 vertices, so that only the last one has a scalar tail. A second
  // thread is started per call, which costs about what a thread does with 100K vertices here:
  // below 2^18 vertices a thread, one is faster.
  parallel_for_blocks(
      (n_ + 7) / 8, [&](std::ptrdiff_t b, std::ptrdiff_t e) { kernel(a, 8 * b, std::min<std::ptrdiff_t>(8 * e, n_)); },
      threads, std::ptrdiff_t{1} << 15);
}

}  // namespace semcage
