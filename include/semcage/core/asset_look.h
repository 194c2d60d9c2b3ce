#pragma once
// How an asset looks as its author made it -- texture coordinates, vertex colours, materials'
// base colours and textures -- for the front ends to show the model as it is, beside the part
// colours. Plain data: io fills it from a glTF (io::asset_look), the renderer draws it.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace semcage {

/// An RGBA8 image, rows top to bottom (glTF's texture convention: (0, 0) is the top left).
struct Texture {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  ///< width * height * 4
};

struct AssetMaterial {
  std::array<float, 4> base_color{1, 1, 1, 1};  ///< linear factor, multiplied with the texture
  int texture = -1;                             ///< index into AssetLook::textures; -1: none
};

/// The look of a mesh of #V vertices and #F faces.
struct AssetLook {
  Eigen::Matrix<float, Eigen::Dynamic, 2, Eigen::RowMajor> uv;           ///< #V by 2 (0 where none)
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 4, Eigen::RowMajor> tint;  ///< #V by 4 vertex colours (white: none)
  std::vector<int> face_material;                                        ///< #F, index into materials; -1: none
  std::vector<AssetMaterial> materials;
  std::vector<Texture> textures;
  /// True when there is something to show beyond a plain grey model.
  bool has_look() const { return !textures.empty() || !materials.empty() || (tint.array() != 255).any(); }
};

}  // namespace semcage
