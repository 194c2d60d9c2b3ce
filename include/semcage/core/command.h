#pragma once
// The one command type of semcage. Typed commands, edit scripts, the mouse, voice and gestures
// all produce these, in the words a user would say:
//
//   select                         confirm the hovered target (a control point or a part)
//   discard                        remove the hovered target from the selection
//   select point 17 | discard point 17
//   select part "Index finger" | select part Flower[2] | select part #7 | discard part Nail
//   select all | discard all
//   level 2 | next level | previous level
//   threshold 0.3 | threshold auto | threshold 0.3 part Thumb | threshold auto part Thumb
//   translate dx dy dz             move the selected control points by d
//   rotate ax ay az  bx by bz      rotate the selection from axis a_s to axis a_e about its centroid
//   scale s                        scale the whole model about its centroid
//   scale s selection              scale the selected control points about their centroid
//   stretch s ax ay az [selection] scale by s along an axis (the model, or the selection)
//   undo | redo | reset
//   save out.obj | save cage c.obj | save annotations a.triant | save weights w.scw
//   save morph out.glb             glTF: the rest asset with the edit as one more morph target
//   save mesh and cage out.glb     glTF: the deformed asset with the cage as a node
//   hide cage | show cage | hide control points | show control points
//   hide texture | show texture    the asset's own look (texture, colours) or the part colours
//   stop                           end the current gesture or listening
//
// One command per line in scripts; '#' at the start of a line or followed by a space starts a
// comment ('#7' is a part index); words are case-insensitive; part names
// may be quoted ("Index finger") or given bare up to the end of the line.

#include <Eigen/Core>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

namespace semcage {

/// What a command does: its verb (the list at the top of this file).
enum class CommandKind {
  Select,
  Discard,
  Level,
  NextLevel,
  PreviousLevel,
  Threshold,
  Translate,
  Rotate,
  Scale,
  Stretch,
  Undo,
  Redo,
  Reset,
  Save,
  Show,
  Hide,
  Stop,
};

/// What select, discard, scale and stretch act on.
enum class Target {
  Hovered,    ///< select / discard with no object: what the user looks or points at
  Point,      ///< a control point by index
  Part,       ///< a part by reference (see find_parts)
  All,        ///< every control point
  Selection,  ///< scale / stretch the selection about its centroid
  Model,      ///< scale / stretch the whole model about its centroid
};

/// What `save` writes: the deformed mesh, the cage, the annotations or the weights; for glTF also
/// the rest mesh with the edit as a morph target, or the deformed mesh with the cage as a node.
enum class SaveWhat { Mesh, Cage, Annotations, Weights, Morph, MeshAndCage };
/// What `hide` and `show` act on.
enum class ViewItem { Cage, ControlPoints, Texture };

/// One command: `kind` and the fields it uses (each field says which kinds use it); the others
/// keep their defaults.
struct Command {
  CommandKind kind = CommandKind::Stop;
  Target target = Target::Model;
  int point = -1;                               ///< Target::Point
  std::string part;                             ///< Target::Part, and Threshold with a part
  int level = 0;                                ///< Level
  double value = 0.0;                           ///< Threshold (unless automatic), Scale, Stretch factor
  bool automatic = false;                       ///< threshold auto
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  ///< Translate d; Rotate a_s; Stretch axis
  Eigen::Vector3d b = Eigen::Vector3d::Zero();  ///< Rotate a_e
  SaveWhat save = SaveWhat::Mesh;
  std::string path;                ///< Save
  ViewItem view = ViewItem::Cage;  ///< Show, Hide
};

/// Parses one command. Throws InputError(source, line, ...) naming the word that is wrong and
/// what was expected (e.g. the list of commands for an unknown one).
Command parse_command(std::string_view text, const std::string& source = "<command>", std::size_t line = 0);

/// The canonical text of a command; parse_command(to_string(c)) == c.
std::string to_string(const Command& command);

/// One command of a script and the line it came from.
struct ScriptLine {
  std::size_t line = 0;  ///< 1-based line in the script
  Command command;
};

/// Parses a whole script (blank lines and '#' comments skipped). Stops at the first bad line: throws
/// InputError(source, line, ...) for it, as parse_command does.
std::vector<ScriptLine> parse_script(std::istream& in, const std::string& source = "<script>");

/// Field by field, the fields the kind does not use included.
bool operator==(const Command& a, const Command& b);

}  // namespace semcage
