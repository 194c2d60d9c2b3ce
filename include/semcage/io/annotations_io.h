#pragma once
// The authors' annotation file, `.triant` (JSON):
//   {"annotations":[{"id":0,"father":-1,"level":0,"tag":"Hand","color":[255,255,255],
//                    "triangles":[20685, 20684, ...]}, ...]}
// Triangle ids may be JSON integers or strings holding integers. id, father, level and color may
// be missing (older files). Unknown keys are ignored.

#include <istream>
#include <ostream>
#include <string>

#include "semcage/core/parts.h"

namespace semcage::io {

/// Parses the JSON. Triangles are kept in file numbering (order = Forward); the caller chooses
/// the numbering with guess_triangle_order / apply_triangle_order once the mesh is known.
///   in    the whole file, read to the end
///   name  the file as error messages name it (no file is opened)
/// Returns the annotations in file order; triangle ids are not checked against any mesh (the
/// part hierarchy does that, naming the file).
/// Throws InputError(name, line, ...) for malformed JSON (with its line), a missing or non-array
/// "annotations", and bad values (naming the annotation index and tag, the key and the value):
/// non-integer or negative triangle ids, colours outside 0-255, non-string tags.
AnnotationFile read_annotations(std::istream& in, const std::string& name = "<triant>");
/// Reads the file at `path` as above; throws InputError(path) also when it cannot be opened.
AnnotationFile read_annotations(const std::string& path);

/// Writes the file back in the same schema, triangles in file numbering (`file.order` is applied
/// in reverse), ids as ints or strings as they were read; optional fields written only when set.
///   file       the annotations, triangles in mesh numbering
///   num_faces  #F of the mesh they annotate (Reversed order counts from its last face)
/// The stream version throws nothing (`out`'s state reports failure); the path version throws
/// std::runtime_error naming `path` when it cannot be opened or written.
void write_annotations(std::ostream& out, const AnnotationFile& file, Eigen::Index num_faces);
void write_annotations(const std::string& path, const AnnotationFile& file, Eigen::Index num_faces);

}  // namespace semcage::io
