// libFuzzer target: annotation files (.triant) and the part hierarchy built from them.
// Any input must either parse or throw InputError; a parsed file must either build a hierarchy
// against a small fixed mesh or throw InputError. Anything else (a crash, another exception, a
// sanitizer report) is a bug.

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "semcage/core/error.h"
#include "semcage/core/parts.h"
#include "semcage/io/annotations_io.h"

namespace {

// A unit box as 12 triangles (8 vertices), so triangle ids 0-11 are valid and the rest are not.
const semcage::Mesh& fixed_mesh() {
  static const semcage::Mesh mesh = [] {
    semcage::Mesh m;
    m.V.resize(8, 3);
    for (int i = 0; i < 8; ++i) m.V.row(i) << (i & 1), ((i >> 1) & 1), ((i >> 2) & 1);
    m.F.resize(12, 3);
    m.F << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
    return m;
  }();
  return mesh;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  semcage::AnnotationFile file;
  try {
    file = semcage::io::read_annotations(in, "fuzz.triant");
  } catch (const semcage::InputError&) {
    return 0;
  }
  const semcage::Mesh& mesh = fixed_mesh();
  // The order guess and renumbering must cope with any ids, in range or not.
  const semcage::TriangleOrderGuess guess = semcage::guess_triangle_order(file.annotations, mesh);
  if (guess.forward_coherence < 0.0 || guess.forward_coherence > 1.0 || guess.reversed_coherence < 0.0 ||
      guess.reversed_coherence > 1.0)
    __builtin_trap();
  try {
    const semcage::PartHierarchy h = semcage::build_part_hierarchy(file.annotations, mesh, "box", "fuzz.triant");
    if (h.parts.empty() || h.parts.size() != file.annotations.size() + (h.parts[0].annotation < 0)) __builtin_trap();
    for (const semcage::Part& p : h.parts) semcage::find_parts(h, p.path);
  } catch (const semcage::InputError&) {}
  // Whatever was read must be written back readably, with the same triangle ids. An InputError
  // here escapes on purpose: the writer produced a file its own reader refuses.
  std::ostringstream out;
  semcage::io::write_annotations(out, file, mesh.num_faces());
  std::istringstream again(out.str());
  const semcage::AnnotationFile back = semcage::io::read_annotations(again, "again");
  if (back.annotations.size() != file.annotations.size()) __builtin_trap();
  for (std::size_t i = 0; i < back.annotations.size(); ++i)
    if (back.annotations[i].triangles != file.annotations[i].triangles ||
        back.annotations[i].tag != file.annotations[i].tag)
      __builtin_trap();
  return 0;
}
