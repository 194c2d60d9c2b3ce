#include "semcage/core/memory.h"

#include <gtest/gtest.h>

#include "semcage/core/error.h"

namespace semcage {

TEST(Memory, RefusesWhatDoesNotFitAndSaysHowMuchItNeeds) {
  const std::size_t available = std::size_t{1} << 30;  // 1.07 GB
  EXPECT_NO_THROW(require_memory(0.5e9, "weights", "big.obj", available));
  try {
    require_memory(dense_weight_bytes(1e6, 1e3), "1000000 x 1000 dense weights", "big.obj", available);
    FAIL() << "8 GB fitted in 1 GB";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "big.obj");
    const std::string m = e.what();
    EXPECT_NE(m.find("8.0 GB"), std::string::npos) << m;
    EXPECT_NE(m.find("1.1 GB"), std::string::npos) << m;
    EXPECT_NE(m.find("1000000 x 1000"), std::string::npos) << m;
  }
  // Hostile sizes do not overflow on the way to the check.
  EXPECT_THROW(require_memory(dense_weight_bytes(1e18, 1e18), "weights", "f", available), InputError);
}

TEST(Memory, ReadsTheMachinesAvailableMemory) {
  const auto a = available_memory();
  ASSERT_TRUE(a.has_value()) << "/proc/meminfo has no MemAvailable";
  EXPECT_GT(*a, std::size_t{1} << 20);
  EXPECT_EQ(format_bytes(1.5e9), "1.5 GB");
  EXPECT_EQ(format_bytes(2.5e6), "2 MB");  // %.0f rounds half to even
  EXPECT_EQ(format_bytes(512), "512 bytes");
}

}  // namespace semcage
