#include "semcage/core/mesh.h"

#include "test_support.h"

namespace semcage {

TEST(Mesh, BoxAreasCentroidDiagonal) {
  const Mesh m = test::box(-1.0, 1.0);
  EXPECT_NEAR(face_areas(m).sum(), 24.0, 1e-12);
  EXPECT_NEAR(bounding_box_diagonal(m.V), 2.0 * std::sqrt(3.0), 1e-12);
  EXPECT_LT(surface_centroid(m).norm(), 1e-12);
}

}  // namespace semcage
