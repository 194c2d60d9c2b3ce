#pragma once
// Interactive edits in O(#V) per frame (issue 8). Every drag, gesture or scroll moves the
// selected control points S by one affine map p -> M p + t. Since V = W C,
//
//   V'_i = sum_{j not in S} W_ij C_j + sum_{j in S} W_ij (M C_j + t) = R_i + M P_i + w_i t
//
// with P_i = sum_{j in S} W_ij C_j, w_i = sum_{j in S} W_ij and R_i = V_i - P_i, all fixed while
// the selection and the other control points stay put. prepare() computes them once (#V x |S|
// work); each deform() is then 7 numbers read and 3 written per vertex, whatever the cage size.
// They are kept as floats (28 bytes a vertex, in seven planes so that deform() runs 8 vertices
// a step): deform() agrees with the full product W C' to float rounding, and the session
// recomputes the exact product when the edit is committed.

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "semcage/core/mesh.h"
#include "semcage/core/weight_matrix.h"

namespace semcage {

/// R, P and w of one selection (see the top of this file): prepared once, read by every deform().
class SelectionDeformer {
public:
  /// W (#V by #C, any storage), the cage C (#C by 3) before the edit, the selection S (cage indices), and
  /// V = W C (#V by 3). `threads` as in parallel_for_blocks (0: all cores).
  void prepare(const WeightMatrix& W, const MatrixX3d& C, const std::vector<int>& selection, const MatrixX3d& V,
               unsigned threads = 0);
  /// The same when S is every control point (the whole model): P = V, w = 1, R = 0, in O(#V).
  void prepare_all(const MatrixX3d& V);

  /// The deformed vertices when every selected point p becomes M p + t. V must be #V by 3;
  /// `threads` as in prepare.
  void deform(const Eigen::Matrix3d& M, const Eigen::Vector3d& t, MatrixX3d& V, unsigned threads = 0) const;

  bool prepared() const { return n_ > 0; }      ///< prepare() or prepare_all() was called, for #V > 0
  Eigen::Index vertices() const { return n_; }  ///< #V prepared for
  /// Bytes deform() reads and writes per call (for bandwidth figures).
  std::size_t bytes_per_deform() const {
    return static_cast<std::size_t>(n_) * (kStride * sizeof(float) + 3 * sizeof(double));
  }

  static constexpr int kStride = 7;  ///< R (3), P (3), w per vertex

private:
  void allocate(Eigen::Index n);
  float* plane(int k) { return data_.data() + static_cast<std::size_t>(k) * static_cast<std::size_t>(stride_); }
  const float* plane(int k) const {
    return data_.data() + static_cast<std::size_t>(k) * static_cast<std::size_t>(stride_);
  }

  std::vector<float> data_;  ///< kStride planes of stride_ floats: R x, y, z, P x, y, z, w
  Eigen::Index n_ = 0, stride_ = 0;
};

}  // namespace semcage
