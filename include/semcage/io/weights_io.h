#pragma once
// Weights files.
//
// `.coord` -- the authors' text format:
//   line 1: the coordinate name, e.g. "Mean Value Coordinates"
//   line 2: nModelVerts nCageVerts
//   then nModelVerts lines of nCageVerts weights (row i: the weights of mesh vertex i).
// It records nothing about the meshes, so only the sizes can be checked against them.
//
// `.scw` -- semcage's binary format, fast to load and safe against stale files:
//   bytes 0-7   magic "SCWGHT\r\n" (the CR LF catches text-mode transfers)
//   u32         format version (2; version 1 files, dense and without the next field, still load)
//   u32         length L of the coordinate name, then L bytes of UTF-8
//   u64 u64     #V, #C
//   u64 u64     hash of the rest mesh, hash of the rest cage (io::mesh_hash)
//   u32         storage: 0 dense, 1 sparse, 2 dense with face weights, 3 float, 4 float with
//               face weights (version 2 only)
//   dense:  f64 * #V*#C weights, column-major (W(:,0), then W(:,1), ...)
//   float:  f32 * #V*#C weights, column-major
//   2, 4:   the dense or float weights, then u64 #F and f64 * #V*#F face weights, column-major
//           (Green coordinates: phi, then psi)
//   sparse: u64 nnz; i64 * (#V+1) row starts; u32 * nnz column indices (increasing within a
//           row); f64 * nnz weights (compressed sparse rows)
// all little-endian. Loading it for a mesh or cage whose hash differs is refused with a message
// that says which one changed.

#include <istream>
#include <ostream>
#include <string>

#include <optional>

#include "semcage/core/mean_value_coordinates.h"
#include "semcage/core/mesh.h"
#include "semcage/core/sparse_weights.h"
#include "semcage/core/weight_matrix.h"

namespace semcage::io {

struct WeightsData {
  std::string coordinate_name;  ///< e.g. "Mean Value Coordinates"
  WeightMatrix W;               ///< #V by #C, stored as double, float or sparse rows
  /// Green coordinates' face weights psi (#V by #F of the cage), or empty: then V = W C' + psi
  /// (s N(C')) (EditSession::set_face_weights, which shares it). Double, or float with
  /// --storage float.
  WeightMatrix face_weights;
};

/// Reads a .coord file. Errors name the line and value: bad numbers, wrong row lengths, missing
/// rows, sizes the file cannot hold (checked before allocating).
WeightsData read_coord(std::istream& in, const std::string& name = "<coord>");
void write_coord(std::ostream& out, const WeightsData& weights);

/// Reads a .scw file, refusing it unless it was computed for exactly this rest mesh and cage.
WeightsData read_weights_binary(std::istream& in, const Mesh& rest_mesh, const Mesh& rest_cage,
                                const std::string& name = "<scw>");
void write_weights_binary(std::ostream& out, const WeightsData& weights, const Mesh& rest_mesh, const Mesh& rest_cage);

/// By extension (.coord or .scw). Both check that the sizes match the mesh and cage.
WeightsData load_weights(const std::string& path, const Mesh& rest_mesh, const Mesh& rest_cage);
void save_weights(const std::string& path, const WeightsData& weights, const Mesh& rest_mesh, const Mesh& rest_cage);

}  // namespace semcage::io
