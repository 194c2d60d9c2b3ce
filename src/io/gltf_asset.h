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
  Mesh rest;  ///< the mesh as read (world space)
};

/// The mesh of `asset->model` (its default scene flattened, as mesh_io.h describes), filling
/// `source` (not null) with the asset and the parts in its extras; `format` is what the source
/// records. Throws InputError(name) for bad geometry, as read_gltf.
Mesh adopt_gltf(std::shared_ptr<GltfAsset> asset, MeshFormat format, const std::string& name, MeshReadInfo* info,
                MeshSource* source);

}  // namespace semcage::io
