#pragma once
// Triangle mesh readers and writers: OBJ, OFF, PLY (ascii, binary little and big endian), and
// glTF 2.0 (.gltf with .bin files or data URIs, and .glb; see "glTF" below).
//
// Order is preserved exactly: the i-th vertex and the f-th face of the file are V.row(i) and
// F.row(f) (annotations and weights refer to these indices). A polygon with n > 3 corners is
// fan-triangulated around its first corner into n - 2 triangles, in place, so the faces after it
// shift; files meant for annotations should therefore be triangle meshes already (info reports
// how many polygons were split). Only positions and face corners become the Mesh; an OBJ's other
// lines (texture coordinates, normals, materials, groups, colours) and a PLY's other properties
// and an OFF's colours and normals are kept in a MeshSource so that write_mesh can write the
// asset back whole.
//
// Errors are InputError naming the file and line (or byte offset for binary PLY): bad numbers,
// NaN/Inf coordinates, out-of-range or zero indices, faces with fewer than 3 corners, truncated
// files, and element counts that the file's size cannot hold (so a hostile header cannot make the
// reader allocate gigabytes).
//
// glTF: the mesh is the whole default scene in world space, one vertex per element of each
// POSITION accessor placed by a node (nodes depth first from the scene's roots, children in order;
// a mesh's primitives in order; primitives of one node sharing an accessor share its vertices),
// triangles in that order (strips and fans split into triangles; points and lines are kept in the
// file but are not part of the mesh). Skinned meshes are taken in their bind pose (the mesh's own
// space, as the glTF specification says of their nodes' transforms). Everything else in the file
// -- materials, textures, images, samplers, other attributes, animations, extras and extensions --
// is kept in the MeshSource and written back; semantic parts are stored in the file's top-level
// extras (docs/formats.md) and read back from there.

#include <cstddef>
#include <istream>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "semcage/core/asset_look.h"
#include "semcage/core/error.h"
#include "semcage/core/mesh.h"
#include "semcage/core/parts.h"

namespace semcage::io {

/// Assimp: read only (FBX, COLLADA, 3DS, STL, X3D, ...; see assimp_extensions()), through a glTF
/// model of the scene: saving goes to glTF (every attribute kept) or OBJ, OFF, PLY (positions).
enum class MeshFormat { Obj, Off, Ply, Gltf, Glb, Assimp };

/// The extensions read through Assimp, as ".fbx .dae ..." (a static string).
const char* assimp_extensions();

struct MeshReadInfo {
  std::size_t polygons_triangulated = 0;  ///< input faces with more than 3 corners
  std::vector<std::string> notes;         ///< what reading left out or assumed (glTF), for the user
};

struct GltfAsset;  ///< a glTF file as read (src/io/gltf_io.cpp)

/// What a mesh file holds beyond its triangles, kept to write the user's asset back whole after
/// an edit: for an OBJ, PLY or OFF, the file's bytes (everything but positions and normals is
/// written back as it was); for glTF, the whole parsed file.
struct MeshSource {
  MeshFormat format = MeshFormat::Obj;
  std::string text;                       ///< the whole OBJ file as read; empty: nothing kept
  std::shared_ptr<const GltfAsset> gltf;  ///< the glTF file as read
  std::optional<AnnotationFile> parts;    ///< the parts a glTF file carries in its extras
  bool empty() const { return text.empty() && !gltf; }
};

/// How a glTF is saved after an edit.
enum class GltfExport {
  Deformed,     ///< the deformed asset: new positions, normals and tangents
  MorphTarget,  ///< the rest asset with the edit as one more morph target per primitive (weight 1)
};

/// What write_mesh adds to the formats that can carry it (glTF).
struct MeshWriteOptions {
  const AnnotationFile* parts = nullptr;  ///< written into the file's extras (triangles in mesh order)
  GltfExport gltf_export = GltfExport::Deformed;
  const Mesh* cage = nullptr;  ///< also written, as a node named "semcage_cage" (world space)
};

/// The format of `path` from its extension (.obj, .off, .ply, .gltf, .glb, or one of
/// assimp_extensions(); case-insensitive).
/// Throws InputError(path) for any other extension (or none), naming the ones supported.
MeshFormat mesh_format_from_path(const std::string& path);

/// Reads the mesh at `path` in the format its extension names.
///   path  file to read; messages name it
///   info  optional: reset, then filled with what reading changed (polygons triangulated)
/// Returns the mesh: V #V by 3, F #F by 3 (0-based, every index < #V), in file order.
/// Throws InputError(path[, line]) for an unknown extension, a file that cannot be opened, and
/// everything the stream readers below refuse.
Mesh read_mesh(const std::string& path, MeshReadInfo* info = nullptr);
/// read_mesh, also filling `source` (not null) with what write_mesh needs to keep the file's
/// other attributes.
Mesh read_mesh(const std::string& path, MeshReadInfo* info, MeshSource* source);

/// How the asset `source` came from looks (texture coordinates, vertex colours, materials, decoded
/// base colour textures), for display; nullopt for a source that keeps none (OBJ, PLY, OFF). A
/// texture that cannot be decoded (or is larger than 8192 pixels a side) is left out. Throws nothing.
std::optional<AssetLook> asset_look(const MeshSource& source);

/// Reads a glTF from memory, as read_mesh reads a .gltf (binary: a .glb) file.
///   bytes     the file's bytes
///   base_dir  where its relative URIs (.bin files, images) are found; empty: none may be used
///   name      the file as error messages name it
/// Throws InputError(name) for what the glTF parser refuses and for bad geometry: accessors that
/// overrun their buffers, indices past their positions, non-finite positions, node cycles,
/// compression extensions this build cannot decode.
Mesh read_gltf(std::string_view bytes, bool binary, const std::string& base_dir, const std::string& name,
               MeshReadInfo* info, MeshSource* source);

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
/// write_mesh for a mesh read with `source` (mesh.V: its positions, deformed or not; the same #V):
/// an OBJ written over an OBJ source (a PLY over a PLY) is the source asset with the new positions,
/// its normals moved with the surface (write_obj_keeping, write_ply_keeping); any other pair is
/// written as write_mesh does.
void write_mesh(const std::string& path, const Mesh& mesh, const MeshSource& source);
/// write_mesh with what a glTF can also carry: a glTF written over a glTF source is that asset with
/// the edit (options.gltf_export) -- normals and tangents moved by the deformation gradient as for
/// OBJ, accessors' min/max recomputed, a mesh placed by several nodes split so each keeps its own
/// shape, everything else as read; over any other source, a new glTF of the triangles. Files are
/// replaced atomically, .bin files (named after the output) first; external images are copied
/// beside the output when it goes to another folder. Throws std::runtime_error naming the file.
void write_mesh(const std::string& path, const Mesh& mesh, const MeshSource& source, const MeshWriteOptions& options);
/// The OBJ `source` (the text of the file `deformed` was read from) with deformed.V (#V by 3) as
/// its positions: every other line as it was -- vt, mtllib/usemtl, g/o/s, vertex colours after
/// the coordinates, comments, polygons and their corners, order and line ends -- and each vn
/// moved by the deformation gradient (J^-T) of the triangles it shades, averaged by deformed
/// area, so authored and split normals follow the surface and a rigid motion rotates them
/// exactly. Positions and normals that did not move are written digit for digit as they were.
/// Throws nothing.
void write_obj_keeping(std::ostream& out, const Mesh& deformed, std::string_view source);
/// The PLY `source` (the bytes of the file `deformed` was read from: the same vertices and faces)
/// with deformed.V as its positions: every element, property, type, comment and the byte order as
/// they were; x y z of the vertices that moved written in their own type, and nx ny nz (when the
/// vertex element has them) moved by J^-T where a face around them moved (as write_obj_keeping).
/// Every other byte -- colours, texture coordinates, quality, other elements and lists -- is the
/// file's, so an unedited PLY comes back byte for byte. Throws nothing.
void write_ply_keeping(std::ostream& out, const Mesh& deformed, std::string_view source);
/// The OFF `source` (COFF, NOFF, STOFF and their combinations too) with deformed.V as its
/// positions: every line and token as it was (colours, texture coordinates, face colours,
/// comments), x y z of moved vertices replaced, NOFF's normals moved by J^-T where a face around
/// them moved. Throws nothing.
void write_off_keeping(std::ostream& out, const Mesh& deformed, std::string_view source);
void write_obj(std::ostream& out, const Mesh& mesh);
void write_off(std::ostream& out, const Mesh& mesh);
/// `encoding`: ascii or binary little endian (vertices as double, faces as uchar count, int32 indices).
void write_ply(std::ostream& out, const Mesh& mesh, PlyEncoding encoding = PlyEncoding::BinaryLittleEndian);

}  // namespace semcage::io
