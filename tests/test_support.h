#pragma once
// Shared test helpers: where the seed data and samples are, small meshes built in code.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "core/mesh.h"

namespace semcage::test {

inline std::string seed_path(const std::string& file) {
  return std::string(SEMCAGE_SEED_DIR) + "/" + file;
}

/// Skips the current test, with the reason, when the authors' seed data is not beside the repo.
#define SEMCAGE_REQUIRE_SEED()                                                              \
  do {                                                                                     \
    if (!std::filesystem::exists(::semcage::test::seed_path("hand.obj")))                  \
      GTEST_SKIP() << "seed data not found at " SEMCAGE_SEED_DIR                           \
                      " (the authors' models are read from ../shared/data/seed)";          \
  } while (0)

/// An axis-aligned box [lo, hi]^3 as 12 outward-facing triangles (8 vertices).
inline Mesh box(double lo = -1.0, double hi = 1.0) {
  Mesh m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i)
    m.V.row(i) << ((i & 1) ? hi : lo), ((i & 2) ? hi : lo), ((i & 4) ? hi : lo);
  m.F.resize(12, 3);
  m.F << 0, 2, 1, 1, 2, 3,  // z = lo
      4, 5, 6, 5, 7, 6,     // z = hi
      0, 1, 4, 1, 5, 4,     // y = lo
      2, 6, 3, 3, 6, 7,     // y = hi
      0, 4, 2, 2, 4, 6,     // x = lo
      1, 3, 5, 3, 7, 5;     // x = hi
  return m;
}

}  // namespace semcage::test
