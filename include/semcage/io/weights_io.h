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
#include <optional>
#include <ostream>
#include <string>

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

/// Reads a .coord file.
///   in    the whole file, read to the end
///   name  the file as error messages name it (no file is opened)
/// Returns its name and W (#V by #C, dense double) with #V and #C as the file states them
/// (load_weights checks them against a mesh and cage). Throws InputError(name, line, ...)
/// naming the line and value: bad numbers, wrong row lengths, missing rows, data after the last
/// row, sizes the file cannot hold (checked before allocating); InputError(name) when they
/// would not fit in memory.
WeightsData read_coord(std::istream& in, const std::string& name = "<coord>");
/// Writes `weights.coordinate_name` and W (#V by #C, any storage, written as dense text) as a
/// .coord file; face weights are not written (.coord cannot hold them). Throws nothing; `out`'s
/// state reports failure.
void write_coord(std::ostream& out, const WeightsData& weights);

/// Reads a .scw file, refusing it unless it was computed for exactly this rest mesh and cage.
///   rest_mesh  the mesh the weights are for (V #V by 3, F #F by 3; hashed)
///   rest_cage  the cage (V #C by 3, F #F_C by 3; hashed)
///   name       the file as error messages name it (no file is opened)
/// Returns W (#V by #C, in the storage the file holds) and, for Green coordinates, the face
/// weights (#V by #F_C). Throws InputError(name, ...) for a bad magic number or version, sizes or
/// hashes of another mesh or cage ("stale", saying which), truncated or surplus bytes, bad sparse
/// rows, NaN or Inf, and weights that would not fit in memory.
WeightsData read_weights_binary(std::istream& in, const Mesh& rest_mesh, const Mesh& rest_cage,
                                const std::string& name = "<scw>");
/// Writes `weights` (W #V by #C for `rest_mesh` and `rest_cage`, optional face weights #V by #F_C)
/// as a .scw file with the hashes of both. Throws std::invalid_argument for sparse weights with
/// face weights (a caller's mistake: the format has no such storage); `out`'s state reports
/// write failure.
void write_weights_binary(std::ostream& out, const WeightsData& weights, const Mesh& rest_mesh, const Mesh& rest_cage);

/// Reads the weights at `path` by extension (.coord or .scw; .scw memory-mapped) for `rest_mesh`
/// (#V vertices) and `rest_cage` (#C vertices); both check that the sizes match, .scw also the
/// hashes. Throws InputError(path[, line]) for an unknown extension, a file that cannot be
/// opened, a size mismatch, and everything read_coord / read_weights_binary refuse.
WeightsData load_weights(const std::string& path, const Mesh& rest_mesh, const Mesh& rest_cage);
/// Writes `weights` to `path` by extension (.coord or .scw, as write_coord /
/// write_weights_binary). Throws std::runtime_error naming `path` for another extension, face
/// weights in a .coord, and a file that cannot be opened or written; std::invalid_argument as
/// write_weights_binary.
void save_weights(const std::string& path, const WeightsData& weights, const Mesh& rest_mesh, const Mesh& rest_cage);

}  // namespace semcage::io
