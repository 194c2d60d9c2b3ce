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
/// Throws InputError(name, line, ...) for malformed JSON (with its line), a missing or non-array
/// "annotations", and bad values (naming the annotation index and tag, the key and the value):
/// non-integer or negative triangle ids, colours outside 0-255, non-string tags.
AnnotationFile read_annotations(std::istream& in, const std::string& name = "<triant>");
AnnotationFile read_annotations(const std::string& path);

/// Writes the file back in the same schema, triangles in file numbering (`file.order` is applied
/// in reverse), ids as ints or strings as they were read; optional fields written only when set.
void write_annotations(std::ostream& out, const AnnotationFile& file, Eigen::Index num_faces);
void write_annotations(const std::string& path, const AnnotationFile& file, Eigen::Index num_faces);

}  // namespace semcage::io
