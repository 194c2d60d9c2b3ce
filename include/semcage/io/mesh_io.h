#pragma once
// Triangle mesh readers and writers: OBJ, OFF, PLY (ascii, binary little and big endian).
//
// Order is preserved exactly: the i-th vertex and the f-th face of the file are V.row(i) and
// F.row(f) (annotations and weights refer to these indices). A polygon with n > 3 corners is
// fan-triangulated around its first corner into n - 2 triangles, in place, so the faces after it
// shift; files meant for annotations should therefore be triangle meshes already (info reports
// how many polygons were split). Only positions and face corners are read; texture coordinates,
// normals, colours and other PLY properties are skipped.
//
// Errors are InputError naming the file and line (or byte offset for binary PLY): bad numbers,
// NaN/Inf coordinates, out-of-range or zero indices, faces with fewer than 3 corners, truncated
// files, and element counts that the file's size cannot hold (so a hostile header cannot make the
// reader allocate gigabytes).

#include <cstddef>
#include <istream>
#include <ostream>
#include <string>

#include "semcage/core/mesh.h"

namespace semcage::io {

enum class MeshFormat { Obj, Off, Ply };

struct MeshReadInfo {
  std::size_t polygons_triangulated = 0;  ///< input faces with more than 3 corners
};

/// The format of `path` from its extension (.obj, .off, .ply; case-insensitive).
/// Throws InputError(path) for any other extension (or none), naming the ones supported.
MeshFormat mesh_format_from_path(const std::string& path);

/// Reads the mesh at `path` in the format its extension names.
///   path  file to read; messages name it
///   info  optional: reset, then filled with what reading changed (polygons triangulated)
/// Returns the mesh: V #V by 3, F #F by 3 (0-based, every index < #V), in file order.
/// Throws InputError(path[, line]) for an unknown extension, a file that cannot be opened, and
/// everything the stream readers below refuse.
Mesh read_mesh(const std::string& path, MeshReadInfo* info = nullptr);

/// Reads an OBJ, OFF or PLY mesh from a stream (binary PLY needs a binary stream).
///   in    the whole file's bytes, read to the end
///   name  the file as error messages name it (no file is opened)
///   info  optional: reset, then filled as read_mesh fills it
/// Returns V #V by 3, F #F by 3 as read_mesh. Throws InputError(name, line, ...) (for binary PLY
/// InputError(name, "byte N: ...")) for the input errors listed at the top of this file, and
/// InputError(name) when the stream cannot be read.
Mesh read_obj(std::istream& in, const std::string& name = "<obj>", MeshReadInfo* info = nullptr);
Mesh read_off(std::istream& in, const std::string& name = "<off>", MeshReadInfo* info = nullptr);
Mesh read_ply(std::istream& in, const std::string& name = "<ply>", MeshReadInfo* info = nullptr);

enum class PlyEncoding { Ascii, BinaryLittleEndian };

/// Writers: doubles written as shortest round-trip text (std::to_chars) or float64 (binary PLY), so a
/// write-read round trip is exact.
///   mesh  V #V by 3, F #F by 3 with every index in [0, #V) (not checked: the caller's to keep)
/// write_mesh chooses the format by the extension of `path` (PLY binary little endian) and throws
/// InputError(path) for an unknown extension, std::runtime_error naming the path when the file
/// cannot be opened or written. The stream writers throw nothing; `out`'s state reports failure.
void write_mesh(const std::string& path, const Mesh& mesh);
void write_obj(std::ostream& out, const Mesh& mesh);
void write_off(std::ostream& out, const Mesh& mesh);
/// `encoding`: ascii or binary little endian (vertices as double, faces as uchar count, int32 indices).
void write_ply(std::ostream& out, const Mesh& mesh, PlyEncoding encoding = PlyEncoding::BinaryLittleEndian);

}  // namespace semcage::io
