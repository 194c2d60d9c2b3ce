// The look of a glTF (or Assimp) asset for display: per-vertex texture coordinates and colours of
// the flattened mesh, each face's material, and the materials' base colours and textures decoded
// with stb_image (Debian's libstb).

#include <stb/stb_image.h>

#include <algorithm>
#include <cmath>

#include "io/gltf_asset.h"

namespace semcage::io {
namespace {

constexpr int kMaxTextureSide = 8192;  // larger images are shown without their texture

// The bytes of an image as the file holds them: read beside the asset, in a data URI, or in a
// buffer view. Empty when unavailable.
std::vector<unsigned char> image_bytes(const tinygltf::Model& m, const tinygltf::Image& image) {
  if (image.as_is && !image.image.empty()) return image.image;
  if (image.bufferView < 0 || image.bufferView >= static_cast<int>(m.bufferViews.size())) return {};
  const tinygltf::BufferView& v = m.bufferViews[static_cast<std::size_t>(image.bufferView)];
  if (v.buffer < 0 || v.buffer >= static_cast<int>(m.buffers.size())) return {};
  const auto& data = m.buffers[static_cast<std::size_t>(v.buffer)].data;
  if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset) return {};
  return {data.begin() + static_cast<std::ptrdiff_t>(v.byteOffset),
          data.begin() + static_cast<std::ptrdiff_t>(v.byteOffset + v.byteLength)};
}

// The image decoded to RGBA8; nullopt when it cannot be decoded or is too large to show.
std::optional<Texture> decode(const std::vector<unsigned char>& bytes) {
  if (bytes.empty() || bytes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) return std::nullopt;
  int w = 0, h = 0, n = 0;
  const int size = static_cast<int>(bytes.size());
  if (!stbi_info_from_memory(bytes.data(), size, &w, &h, &n) || w <= 0 || h <= 0 || w > kMaxTextureSide ||
      h > kMaxTextureSide)
    return std::nullopt;
  stbi_uc* pixels = stbi_load_from_memory(bytes.data(), size, &w, &h, &n, 4);
  if (!pixels) return std::nullopt;
  Texture t;
  t.width = w;
  t.height = h;
  t.rgba.assign(pixels, pixels + static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4);
  stbi_image_free(pixels);
  return t;
}

// The attribute `name` (a VEC2 or VEC3/VEC4 accessor) of the block's primitives written into the
// block's rows of `out` (cols components each); rows of primitives without it stay as they are.
template <typename Matrix, typename Convert>
void fill_attribute(const GltfAsset& asset, const GltfBlock& b, const std::string& name, Matrix& out, Convert convert) {
  const tinygltf::Model& m = asset.model;
  const auto& prims = m.meshes[static_cast<std::size_t>(m.nodes[static_cast<std::size_t>(b.node)].mesh)].primitives;
  for (const int pi : b.primitives) {
    const auto it = prims[static_cast<std::size_t>(pi)].attributes.find(name);
    if (it == prims[static_cast<std::size_t>(pi)].attributes.end()) continue;
    std::vector<double> x;
    try {
      x = read_accessor(m, it->second, "");
    } catch (const InputError&) {
      continue;  // shown without it
    }
    const std::size_t count = static_cast<std::size_t>(b.count);
    if (count == 0 || x.size() % count != 0) continue;
    const std::size_t components = x.size() / count;
    for (std::size_t i = 0; i < count; ++i)
      convert(out, b.first + static_cast<Eigen::Index>(i), &x[i * components], components);
  }
}

}  // namespace

std::optional<AssetLook> asset_look(const MeshSource& source) {
  if (!source.gltf) return std::nullopt;
  const GltfAsset& asset = *source.gltf;
  const tinygltf::Model& m = asset.model;
  AssetLook look;
  const Eigen::Index nv = asset.rest.V.rows();
  look.uv.setZero(nv, 2);
  look.tint.setConstant(nv, 4, 255);
  look.face_material = asset.face_material;
  for (const GltfBlock& b : asset.blocks) {
    fill_attribute(asset, b, "TEXCOORD_0", look.uv, [](auto& out, Eigen::Index row, const double* x, std::size_t n) {
      if (n >= 2) out.row(row) << static_cast<float>(x[0]), static_cast<float>(x[1]);
    });
    fill_attribute(asset, b, "COLOR_0", look.tint, [](auto& out, Eigen::Index row, const double* x, std::size_t n) {
      for (std::size_t k = 0; k < 4; ++k) {
        const double c = k < n ? x[k] : 1.0;  // a VEC3 colour is opaque
        out(row, static_cast<Eigen::Index>(k)) = static_cast<std::uint8_t>(std::lround(255 * std::clamp(c, 0.0, 1.0)));
      }
    });
  }
  std::vector<int> texture_of_image(m.images.size(), -2);  // -2: not decoded yet, -1: cannot be
  for (const tinygltf::Material& mat : m.materials) {
    AssetMaterial out;
    const auto& f = mat.pbrMetallicRoughness.baseColorFactor;
    for (std::size_t k = 0; k < 4 && k < f.size(); ++k)
      out.base_color[k] = static_cast<float>(std::clamp(f[k], 0.0, 1.0));
    const int t = mat.pbrMetallicRoughness.baseColorTexture.index;
    const int image =
        t >= 0 && t < static_cast<int>(m.textures.size()) ? m.textures[static_cast<std::size_t>(t)].source : -1;
    if (image >= 0 && image < static_cast<int>(m.images.size())) {
      int& decoded = texture_of_image[static_cast<std::size_t>(image)];
      if (decoded == -2) {
        const auto tex = decode(image_bytes(m, m.images[static_cast<std::size_t>(image)]));
        decoded = tex ? static_cast<int>(look.textures.size()) : -1;
        if (tex) look.textures.push_back(*tex);
      }
      out.texture = decoded;
    }
    look.materials.push_back(out);
  }
  return look;
}

}  // namespace semcage::io
