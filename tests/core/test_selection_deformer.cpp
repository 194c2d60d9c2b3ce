// The O(#V) per-frame path of interactive edits against the full product W C', and the session's
// preview protocol built on it.
#include "semcage/core/selection_deformer.h"

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "semcage/core/edit_session.h"
#include "semcage/core/error.h"
#include "test_support.h"

namespace semcage {
namespace {

Eigen::Matrix3d random_affine(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
  const Eigen::Matrix3d R = Eigen::AngleAxisd(3 * u(rng), axis).toRotationMatrix();
  return R * Eigen::Vector3d(1.5 + u(rng), 1.5 + u(rng), 1.5 + u(rng)).asDiagonal();
}

struct Ball {
  Mesh mesh = test::icosahedron(0.6);
  Mesh cage = test::box();
  Weights W = mean_value_coordinates(mesh.V, cage);
  PartHierarchy parts = build_part_hierarchy({}, mesh, "ball", "ball.triant");
};

}  // namespace

TEST(SelectionDeformer, EqualsTheFullProductToFloatRounding) {
  std::mt19937 rng(7);
  // 5000: the output columns all 32-byte aligned (streamed); 5003 and 13: not, with scalar tails;
  // 600000: two threads really split it.
  for (const Eigen::Index n : {Eigen::Index{5000}, Eigen::Index{5003}, Eigen::Index{13}, Eigen::Index{600000}}) {
    const Eigen::Index c = 60;
    const Weights W = test::random_weights(n, c, rng);
    MatrixX3d C = MatrixX3d::Random(c, 3) * 3.0;
    const MatrixX3d V = W * C;
    std::vector<int> S;
    for (int j = 0; j < c; j += 3) S.push_back(j);
    for (unsigned threads : {1u, 2u}) {
      SelectionDeformer d;
      d.prepare(W, C, S, V, threads);
      for (int trial = 0; trial < 3; ++trial) {
        const Eigen::Matrix3d M = random_affine(rng);
        const Eigen::Vector3d t = Eigen::Vector3d::Random() * 2.0;
        MatrixX3d C2 = C;
        for (const int j : S) C2.row(j) = (M * C.row(j).transpose() + t).transpose();
        const MatrixX3d full = W * C2;
        MatrixX3d fast = MatrixX3d::Constant(n, 3, std::nan(""));
        d.deform(M, t, fast, threads);
        // float: 2^-24 relative to the magnitudes summed (the weights' absolute sum times |C|).
        const double scale = W.cwiseAbs().rowwise().sum().maxCoeff() * C2.cwiseAbs().maxCoeff();
        ASSERT_TRUE(fast.allFinite()) << "n " << n << " threads " << threads;
        EXPECT_LT((fast - full).cwiseAbs().maxCoeff(), 64 * scale * 0x1p-24) << "n " << n << " threads " << threads;
        EXPECT_GT((full - V).cwiseAbs().maxCoeff(), 0.1);  // the edit did move things
      }
    }
  }
}

TEST(SelectionDeformer, PrepareAllMovesTheWholeModel) {
  std::mt19937 rng(3);
  const Weights W = test::random_weights(300, 10, rng);
  const MatrixX3d C = MatrixX3d::Random(10, 3);
  const MatrixX3d V = W * C;
  SelectionDeformer d;
  d.prepare_all(V);
  const Eigen::Matrix3d M = random_affine(rng);
  const Eigen::Vector3d t(0.3, -0.2, 0.1);
  MatrixX3d out(V.rows(), 3);
  d.deform(M, t, out);
  const MatrixX3d expected = (V * M.transpose()).rowwise() + t.transpose();
  EXPECT_LT((out - expected).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(EditSessionPreview, ALongInteractionEndsAsTheExactCommandOnce) {
  const Ball b;
  EditSession s(b.mesh, b.cage, b.W, b.parts);
  EditSession reference(b.mesh, b.cage, b.W, b.parts);
  for (EditSession* e : {&s, &reference}) e->apply(parse_command("select point 0"));
  for (EditSession* e : {&s, &reference}) e->apply(parse_command("select point 5"));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  // A thousand frames of a drag, each previewed from the drag's start: the deformed mesh tracks
  // the exact product of that frame's edit, with no drift.
  Command last;
  for (int frame = 0; frame < 1000; ++frame) {
    last = parse_command("translate " + std::to_string(u(rng)) + " " + std::to_string(u(rng)) + " " +
                         std::to_string(u(rng)));
    s.preview(last);
    EditSession exact(b.mesh, b.cage, b.W, b.parts);
    if (frame % 100 == 0) {  // spot checks against a session that applies the frame's edit
      exact.apply(parse_command("select point 0"));
      exact.apply(parse_command("select point 5"));
      exact.apply(last);
      EXPECT_LT((s.deformed_vertices() - exact.deformed_vertices()).cwiseAbs().maxCoeff(), 1e-5);
      EXPECT_EQ(s.cage_positions(), exact.cage_positions());
    }
    EXPECT_EQ(s.history_position(), 0u);
  }
  s.commit_preview();
  reference.apply(last);
  EXPECT_FALSE(s.previewing());
  EXPECT_EQ(s.history_position(), 1u);
  EXPECT_EQ(s.history()[1].label, to_string(last));
  EXPECT_EQ(s.cage_positions(), reference.cage_positions());
  EXPECT_LT((s.deformed_vertices() - reference.deformed_vertices()).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(EditSessionPreview, RandomInteractionsNeverDriftFromTheFullProduct) {
  const Ball b;
  EditSession s(b.mesh, b.cage, b.W, b.parts);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> point(0, static_cast<int>(b.cage.num_vertices()) - 1), op(0, 9);
  s.apply(parse_command("select point 0"));
  auto rnd = [&] { return std::to_string(0.2 * u(rng)); };
  double worst = 0.0;
  for (int step = 0; step < 3000; ++step) {
    const int o = op(rng);
    if (o == 0) {  // the selection changes: the deformer re-anchors
      s.apply(parse_command((u(rng) > 0 ? "select point " : "discard point ") + std::to_string(point(rng))));
      if (s.selection().empty()) s.apply(parse_command("select point " + std::to_string(point(rng))));
    } else if (o == 1) {
      s.commit_preview();
    } else if (o == 2) {
      s.cancel_preview();
    } else if (o == 3) {
      s.preview(parse_command("rotate 1 0 0  " + rnd() + " 1 " + rnd()));
    } else if (o == 4) {
      s.preview(parse_command("scale " + std::to_string(1.0 + 0.3 * u(rng)) + " selection"));
    } else {
      s.preview(parse_command("translate " + rnd() + " " + rnd() + " " + rnd()));
    }
    const MatrixX3d full = b.W * s.cage_positions();
    worst = std::max(worst, (s.deformed_vertices() - full).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-5) << "float rounding of the per-frame path, relative to a unit-size model";
  EXPECT_GT(s.history_position(), 100u);
}

TEST(EditSessionPreview, RotationScaleAndStretchPreviewWhatApplyDoes) {
  const Ball b;
  for (const char* c : {"rotate 1 0 0  0.6 0.8 0", "scale 1.4 selection", "stretch 0.5 0 1 1 selection", "scale 0.8",
                        "stretch 1.3 1 0 0"}) {
    EditSession s(b.mesh, b.cage, b.W, b.parts), exact(b.mesh, b.cage, b.W, b.parts);
    for (EditSession* e : {&s, &exact}) {
      e->apply(parse_command("select point 1"));
      e->apply(parse_command("select point 2"));
      e->apply(parse_command("select point 6"));
    }
    s.preview(parse_command("translate 0.1 0 0"));  // a different edit first, then the real one
    s.preview(parse_command(c));
    exact.apply(parse_command(c));
    EXPECT_LT((s.cage_positions() - exact.cage_positions()).cwiseAbs().maxCoeff(), 1e-14) << c;
    EXPECT_LT((s.deformed_vertices() - exact.deformed_vertices()).cwiseAbs().maxCoeff(), 1e-5) << c;
  }
}

TEST(EditSessionPreview, UndoCancelsItAndOtherCommandsCommitIt) {
  const Ball b;
  EditSession s(b.mesh, b.cage, b.W, b.parts);
  s.apply(parse_command("select point 3"));
  s.preview(parse_command("translate 0.2 0 0"));
  const auto r = s.apply(parse_command("undo"));
  EXPECT_FALSE(s.previewing());
  EXPECT_EQ(s.history_position(), 0u);
  EXPECT_EQ(s.cage_positions(), b.cage.V);
  EXPECT_LT((s.deformed_vertices() - b.W * b.cage.V).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_NE(r.message.find("cancelled"), std::string::npos);

  s.preview(parse_command("translate 0.2 0 0"));
  s.apply(parse_command("select point 4"));  // committed first, then the selection grows
  EXPECT_EQ(s.history_position(), 1u);
  EXPECT_EQ(s.history()[1].label, "translate 0.2 0 0");
  EXPECT_EQ(s.selection(), (std::vector<int>{3, 4}));

  // Nothing selected: a preview fails like apply, and changes nothing.
  EditSession empty(b.mesh, b.cage, b.W, b.parts);
  EXPECT_THROW(empty.preview(parse_command("translate 1 0 0")), InputError);
  EXPECT_FALSE(empty.previewing());
  EXPECT_EQ(empty.cage_positions(), b.cage.V);
}

}  // namespace semcage
