#pragma once
// glTF 2.0 reading and writing (src/io/gltf_io.cpp, the one translation unit that includes
// tiny_gltf.h), behind read_mesh and write_mesh.

#include <string>

#include "semcage/io/mesh_io.h"

namespace semcage::io {

/// read_mesh for a .gltf or .glb file: fills `source` (not null) with the parsed file.
Mesh read_gltf_file(const std::string& path, MeshReadInfo* info, MeshSource* source);
/// read_mesh for the formats Assimp reads (src/io/assimp_import.cpp): the scene converted to a glTF
/// model, so it flattens and saves as a glTF does.
Mesh read_with_assimp(const std::string& path, MeshReadInfo* info, MeshSource* source);
/// write_mesh for a .gltf or .glb path.
void write_gltf_file(const std::string& path, const Mesh& mesh, const MeshSource& source,
                     const MeshWriteOptions& options);

}  // namespace semcage::io
