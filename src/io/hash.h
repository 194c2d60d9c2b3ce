#pragma once
// Content hashes that tie a weights file to the rest mesh and cage it was computed for.

#include <cstdint>
#include <string>

#include "semcage/core/mesh.h"

namespace semcage::io {

/// 64-bit FNV-1a over the vertex count, face count, positions (as IEEE doubles) and corners.
/// Any change to a coordinate, a face or the order of either changes it.
std::uint64_t mesh_hash(const Mesh& mesh);

/// "0x" and 16 hex digits.
std::string hash_hex(std::uint64_t h);

}  // namespace semcage::io
