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

#include <istream>
#include <ostream>
#include <string>

#include "semcage/core/mesh.h"

namespace semcage::io {

enum class MeshFormat { Obj, Off, Ply };

struct MeshReadInfo {
  std::size_t polygons_triangulated = 0;  ///< input faces with more than 3 corners
};

/// Guesses the format from the extension (.obj, .off, .ply; case-insensitive). Throws InputError.
MeshFormat mesh_format_from_path(const std::string& path);

/// Reads `path`, format chosen by extension. `name` in messages is the path.
Mesh read_mesh(const std::string& path, MeshReadInfo* info = nullptr);

/// Stream overloads; `name` is used in error messages only. Binary PLY needs a binary stream.
Mesh read_obj(std::istream& in, const std::string& name = "<obj>", MeshReadInfo* info = nullptr);
Mesh read_off(std::istream& in, const std::string& name = "<off>", MeshReadInfo* info = nullptr);
Mesh read_ply(std::istream& in, const std::string& name = "<ply>", MeshReadInfo* info = nullptr);

enum class PlyEncoding { Ascii, BinaryLittleEndian };

/// Writers: doubles written as shortest round-trip text (std::to_chars) or float64 (binary PLY), so a
/// write-read round trip is exact. Throw std::runtime_error naming the path on I/O failure.
void write_mesh(const std::string& path, const Mesh& mesh);  ///< by extension; PLY binary
void write_obj(std::ostream& out, const Mesh& mesh);
void write_off(std::ostream& out, const Mesh& mesh);
void write_ply(std::ostream& out, const Mesh& mesh, PlyEncoding encoding = PlyEncoding::BinaryLittleEndian);

}  // namespace semcage::io
