#include "core/selection_deformer.h"

#include "core/parallel.h"

namespace semcage {

void SelectionDeformer::prepare(const Weights& W, const MatrixX3d& C, const std::vector<int>& selection,
                                const MatrixX3d& V, unsigned threads) {
  n_ = V.rows();
  data_.assign(static_cast<std::size_t>(n_) * kStride, 0.0f);
  parallel_for_blocks(
      n_,
      [&](std::ptrdiff_t b, std::ptrdiff_t e) {
        // Column by column (W is column-major), accumulated in double over the block.
        const Eigen::Index m = e - b;
        Eigen::MatrixX3d P = Eigen::MatrixX3d::Zero(m, 3);
        Eigen::VectorXd w = Eigen::VectorXd::Zero(m);
        for (const int j : selection) {
          const auto col = W.col(j).segment(b, m);
          P.noalias() += col * C.row(j);
          w += col;
        }
        for (Eigen::Index k = 0; k < m; ++k) {
          float* d = data_.data() + static_cast<std::size_t>(b + k) * kStride;
          for (int c = 0; c < 3; ++c) {
            d[c] = static_cast<float>(V(b + k, c) - P(k, c));
            d[3 + c] = static_cast<float>(P(k, c));
          }
          d[6] = static_cast<float>(w(k));
        }
      },
      threads, 4096);
}

void SelectionDeformer::prepare_all(const MatrixX3d& V) {
  n_ = V.rows();
  data_.assign(static_cast<std::size_t>(n_) * kStride, 0.0f);
  for (Eigen::Index i = 0; i < n_; ++i) {
    float* d = data_.data() + static_cast<std::size_t>(i) * kStride;
    for (int c = 0; c < 3; ++c) d[3 + c] = static_cast<float>(V(i, c));
    d[6] = 1.0f;
  }
}

void SelectionDeformer::deform(const Eigen::Matrix3d& M, const Eigen::Vector3d& t, MatrixX3d& V,
                               unsigned threads) const {
  const Eigen::Matrix3f m = M.cast<float>();
  const Eigen::Vector3f tf = t.cast<float>();
  double* x = V.col(0).data();
  double* y = V.col(1).data();
  double* z = V.col(2).data();
  parallel_for_blocks(
      n_,
      [&](std::ptrdiff_t b, std::ptrdiff_t e) {
        const float* d = data_.data() + static_cast<std::size_t>(b) * kStride;
        for (std::ptrdiff_t i = b; i < e; ++i, d += kStride) {
          const float px = d[3], py = d[4], pz = d[5], w = d[6];
          x[i] = d[0] + (m(0, 0) * px + m(0, 1) * py + m(0, 2) * pz + w * tf.x());
          y[i] = d[1] + (m(1, 0) * px + m(1, 1) * py + m(1, 2) * pz + w * tf.y());
          z[i] = d[2] + (m(2, 0) * px + m(2, 1) * py + m(2, 2) * pz + w * tf.z());
        }
      },
      threads, 16384);
}

}  // namespace semcage
