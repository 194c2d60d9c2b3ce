#pragma once
// Annotations and the part hierarchy (Scalas et al. 2020, §3 and §4.2.1).
//
// An annotation names a set of mesh triangles ("Index finger"). Annotations form a hierarchy
// whose root is the whole object: hand -> fingers -> nails. The file may give the hierarchy by
// `father` links, or (older files) not at all, in which case it is rebuilt by containment.
// Levels are depths in that tree: the root is level 0.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "semcage/core/mesh.h"

namespace semcage {

using Rgb = std::array<std::uint8_t, 3>;

/// One entry of an annotation file, as written there. Optional fields are absent in older files.
struct Annotation {
  std::optional<int> id;                 ///< what other annotations' `father` names; unique within a file
  std::optional<int> father;             ///< id of the parent annotation; -1 (or absent) for none
  std::optional<int> level;              ///< as written; the hierarchy recomputes levels as depths
  std::string tag;                       ///< not unique: the teapot has five "Flower"s
  std::optional<Rgb> color;              ///< 0..255 per channel; absent: palette_color of the part index
  std::vector<int> triangles;            ///< face indices into the mesh, in file order (after renumbering)
  bool triangle_ids_as_strings = false;  ///< the file wrote "12" instead of 12; kept on write
};

/// How the file numbers triangles. The authors' older tool (files without ids, such as
/// hand_flat_legacy.triant) counted faces from the last one: file id t is face #F-1-t.
enum class TriangleOrder { Forward, Reversed };

/// An annotation file as read: its annotations and how it numbers triangles.
struct AnnotationFile {
  std::vector<Annotation> annotations;           ///< in file order
  TriangleOrder order = TriangleOrder::Forward;  ///< triangles above are already in mesh order
};

/// What guess_triangle_order found: the better order and the coherence under each.
struct TriangleOrderGuess {
  TriangleOrder order = TriangleOrder::Forward;  ///< Reversed only when it scores strictly higher
  double forward_coherence = 0.0;                ///< in [0, 1]: reading file id t as face t
  double reversed_coherence = 0.0;               ///< in [0, 1]: reading file id t as face #F-1-t
};

/// Chooses the triangle numbering under which the annotations are spatially coherent: the
/// fraction of each annotation's triangles that share an edge with another triangle of the same
/// annotation (area-weighted over all annotations). Returns the better order and both scores.
/// Each annotation's distinct in-range triangles count once; out-of-range ids are ignored (they
/// are reported later by build_part_hierarchy). If every counted face has zero area, faces count
/// 1 each instead. Ties (including "nothing to count") choose Forward: renumbering needs evidence.
///
/// Inputs:
///   annotations  triangle ids as the file wrote them (any int)
///   mesh         #V by 3 positions, #F by 3 faces; F's indices must be in [0, #V)
/// Throws nothing.
TriangleOrderGuess guess_triangle_order(const std::vector<Annotation>& annotations, const Mesh& mesh);

/// Renumbers triangles between file order and mesh order (the map is its own inverse). Reversed
/// maps t -> num_faces-1-t for 0 <= t < num_faces and leaves any other id unchanged, so no value
/// is invented and build_part_hierarchy reports an out-of-range id exactly as the file wrote it.
/// Validates nothing; Forward changes nothing.
///
/// Inputs:
///   annotations  triangle ids to renumber, in place
///   order        the file's numbering
///   num_faces    #F of the mesh the ids refer to
/// Throws nothing.
void apply_triangle_order(std::vector<Annotation>& annotations, TriangleOrder order, Eigen::Index num_faces);

/// One node of the part hierarchy: an annotation (or the created root) with its place in the tree.
struct Part {
  std::string tag;             ///< the annotation's tag, or the mesh name for a created root
  std::string path;            ///< tags from the root, '/'-separated: "Hand/Index finger/Nail"
  int annotation = -1;         ///< index into the annotation list; -1 for a created root
  int parent = -1;             ///< index into PartHierarchy::parts; -1 for the root
  std::vector<int> children;   ///< in annotation order
  int level = 0;               ///< depth: root 0
  Rgb color{200, 200, 200};    ///< the annotation's, else palette_color(part index)
  std::vector<int> triangles;  ///< sorted, unique face indices
  std::vector<int> vertices;   ///< sorted, unique vertex indices of those faces
};

/// Options of build_part_hierarchy.
struct HierarchyOptions {
  /// Containment rule for files without father links: A becomes a child of the smallest-area
  /// annotation B (B != A, area(B) > area(A)) that holds at least this fraction of A's area.
  double containment_fraction = 0.9;
};

/// The tree of parts. parts[0] is the root. Every annotation becomes exactly one part.
/// Part order: the root first, then every other annotation in file order. So when the root is
/// created, part k is annotation k-1; when annotation r is the root (usually r = 0, as in the
/// authors' files) the others keep their file order after it. annotation_part gives the map.
struct PartHierarchy {
  std::vector<Part> parts;           ///< #annotations (+1 for a created root) entries; parts[0] is the root
  std::vector<int> annotation_part;  ///< one entry per annotation: its part index (added to the contract)
  std::vector<std::string> notes;    ///< what was inferred: created root, containment, renumbering
  int max_level() const;             ///< deepest level; -1 when there are no parts
  /// Indices of parts at depth `level` (any int; none match a negative one), in part order.
  std::vector<int> parts_at_level(int level) const;
};

/// Builds the hierarchy. The root is the annotation with no father that covers every face if
/// there is one, else a created part named `mesh_name` covering every face. With father links
/// (every annotation has `id`, and at least one non-root has `father`), they are used; otherwise
/// containment. Throws InputError(source, ...) naming the annotation (index and tag) and the value
/// for: triangle ids out of range, duplicate ids, a father id that does not exist, father cycles.
///
/// Details:
///  - Root: the first annotation (file order) whose father is absent or -1 and whose distinct
///    triangles are all #F faces. Otherwise a part is created: tag `mesh_name` ("root" if empty),
///    annotation -1, colour 200,200,200, every face; a note says so. Any other whole-mesh
///    annotation is an ordinary part (under the root unless its father says otherwise).
///  - Father links: father -1 (or absent) puts an annotation under the root; so does naming the
///    root annotation's id. Duplicate ids are an error in both modes. When some fathers are
///    given but an id is missing, the links are ignored (with a note) and containment is used.
///  - Containment: A goes under the smallest B that is "larger" (area, then triangle count, then
///    lower file index) and holds >= containment_fraction of A's area (of its triangle count
///    when A has zero area); with no such B, under the root. An empty annotation goes under the
///    root. "Larger" is a strict order, so containment never makes cycles.
///  - Levels are depths (root 0); a file "level" that disagrees gives a note, not an error.
///  - Colour: the annotation's, else palette_color(part index).
///  - Part::vertices are the vertices of the part's faces (isolated mesh vertices belong to none).
///  - Notes also report annotations that list a triangle more than once and, with father links,
///    children lying less than containment_fraction inside their father (a sign of a wrong
///    triangle numbering).
///
/// Inputs:
///   annotations  the file's annotations, triangles already in mesh order (apply_triangle_order)
///   mesh         #V by 3 positions, #F by 3 faces; F's indices must be in [0, #V)
///   mesh_name    tag of a created root ("root" when empty)
///   source       the annotation file's name, for the errors: they are about the user's file
///   options      the containment rule
/// Returns the tree (parts, annotation_part, notes).
/// Throws InputError(source, detail) for a triangle id outside [0, #F), a duplicate id, a father
/// naming no annotation's id, and a cycle of father links; each detail names the annotation by
/// index and tag, and the value, e.g. "annotation 3 ('Nail'): triangle id 12 is out of range
/// (the mesh has 12 faces, 0 to 11)".
PartHierarchy build_part_hierarchy(const std::vector<Annotation>& annotations, const Mesh& mesh,
                                   const std::string& mesh_name, const std::string& source,
                                   const HierarchyOptions& options = {});

/// The colour given to part `part_index` when its annotation has none: hues stepped by the
/// golden ratio (h = 0.1 + 0.618 k mod 1, s 0.55, v 0.92), so neighbours in the list differ.
/// A negative part_index counts as 0. Throws nothing.
Rgb palette_color(int part_index);

/// Resolves a user's part reference to part indices. Accepted forms:
///   "Index finger"      a tag (case-insensitive); may match several parts
///   "Hand/Index finger/Nail"  a path (case-insensitive); may still match several
///   "Flower[2]"         the 2nd (1-based) part with that tag or path, in part order
///   "#7"                part index 7 (as listed by `semcage parts`)
/// Surrounding spaces are trimmed, and spaces around '/' in a path. "#n" always means a part
/// index (empty when out of range). A reference that literally matches a tag or path wins over
/// the "[k]" reading, so a tag that itself ends in "[2]" stays reachable. k counts from 1.
/// Returns every match (in part order), empty for none; the caller reports ambiguity.
/// Throws nothing: any text is a reference, most match nothing.
std::vector<int> find_parts(const PartHierarchy& hierarchy, const std::string& reference);

}  // namespace semcage
