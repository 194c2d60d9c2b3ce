#pragma once
// A glTF file as read (or an Assimp scene converted to one): the parsed model and how the mesh was
// flattened from it. Internal to src/io: only the translation units that deal with tinygltf
// include it.

#include <tiny_gltf.h>

#include <memory>
#include <string>
#include <vector>

#include "semcage/io/mesh_io.h"

namespace semcage::io {

// The vertices one node places: the elements of one POSITION accessor, in world space.
struct GltfBlock {
  int node = -1;
  int accessor = -1;
  Eigen::Matrix4d world = Eigen::Matrix4d::Identity();
  Eigen::Index first = 0, count = 0;  ///< rows of the mesh
  std::vector<int> primitives;        ///< of the node's mesh, in order, that use the accessor
};

struct GltfAsset {
  tinygltf::Model model;
  std::string dir;  ///< the folder relative URIs resolve against (empty: read from memory)
  std::vector<GltfBlock> blocks;
  Mesh rest;                       ///< the mesh as read (world space)
  std::vector<int> face_material;  ///< #F: the material of each face's primitive (-1: none)
};

/// Accessor `index` of `m` as count x components doubles (row major; normalized integers mapped to
/// [0, 1] or [-1, 1], sparse substitutions applied), every byte checked against its view and
/// buffer. Throws InputError(name, "accessor N: ...") for one that overruns its data.
std::vector<double> read_accessor(const tinygltf::Model& m, int index, const std::string& name);

/// Appends `size` bytes to buffer 0 (made if there is none), 4-aligned, as a new buffer view with
/// `target` (0: none); returns the view's index.
int append_view(tinygltf::Model& m, const void* bytes, std::size_t size, int target);
/// Appends `values` (count x the type's components floats) as a new accessor of `type` (a
/// TINYGLTF_TYPE_) in a new view; min and max are filled when `bounds`. Returns its index.
int append_accessor(tinygltf::Model& m, const std::vector<float>& values, int type, int target, bool bounds);
/// "image/png" or "image/jpeg" by the file's extension (any case); empty for others.
std::string mime_type_of(const std::string& path);

/// The mesh of `asset->model` (its default scene flattened, as mesh_io.h describes), filling
/// `source` (not null) with the asset and the parts in its extras; `format` is what the source
/// records. Throws InputError(name) for bad geometry, as read_gltf.
Mesh adopt_gltf(std::shared_ptr<GltfAsset> asset, MeshFormat format, const std::string& name, MeshReadInfo* info,
                MeshSource* source);

}  // namespace semcage::io
