#pragma once
// An 8-bit RGB image, rows top to bottom, and PNG output.

#include <cstdint>
#include <string>
#include <vector>

namespace semcage {

/// width by height pixels, 3 bytes each.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< width * height * 3, row 0 at the top
  /// The 3 bytes of pixel (x, y), (0, 0) at the top left; x in [0, width), y in [0, height).
  const std::uint8_t* at(int x, int y) const { return rgb.data() + 3 * (static_cast<std::size_t>(y) * width + x); }
};

/// Writes a PNG; throws std::runtime_error naming the path on failure.
void write_png(const std::string& path, const Image& image);

}  // namespace semcage
