#include "semcage/core/command.h"

#include <sstream>

#include "semcage/core/error.h"
#include "test_support.h"

namespace semcage {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_command(text, "s.txt", 7);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(Command, ParsesEveryForm) {
  Command c = parse_command("select part \"Index finger\"");
  EXPECT_EQ(c.kind, CommandKind::Select);
  EXPECT_EQ(c.target, Target::Part);
  EXPECT_EQ(c.part, "Index finger");
  EXPECT_EQ(parse_command("SELECT PART Index finger").part, "Index finger");
  EXPECT_EQ(parse_command("select part Flower[2]").part, "Flower[2]");
  c = parse_command("select point 17");
  EXPECT_EQ(c.target, Target::Point);
  EXPECT_EQ(c.point, 17);
  EXPECT_EQ(parse_command("select").target, Target::Hovered);
  EXPECT_EQ(parse_command("discard all").target, Target::All);
  EXPECT_EQ(parse_command("level 2").level, 2);
  EXPECT_EQ(parse_command("next level").kind, CommandKind::NextLevel);
  c = parse_command("threshold 0.3 part Thumb");
  EXPECT_EQ(c.value, 0.3);
  EXPECT_EQ(c.part, "Thumb");
  EXPECT_TRUE(parse_command("threshold auto").automatic);
  EXPECT_EQ(parse_command("translate 0 0.1 -2").a, Eigen::Vector3d(0, 0.1, -2));
  c = parse_command("rotate 1 0 0  0 1 0");
  EXPECT_EQ(c.a, Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(c.b, Eigen::Vector3d(0, 1, 0));
  c = parse_command("scale 1.2");
  EXPECT_EQ(c.target, Target::Model);
  EXPECT_EQ(parse_command("scale 0.5 selection").target, Target::Selection);
  c = parse_command("stretch 2 0 1 0 selection");
  EXPECT_EQ(c.value, 2.0);
  EXPECT_EQ(c.a, Eigen::Vector3d(0, 1, 0));
  c = parse_command("save out dir/my mesh.obj");
  EXPECT_EQ(c.path, "out dir/my mesh.obj");
  EXPECT_EQ(parse_command("save cage c.obj").save, SaveWhat::Cage);
  EXPECT_EQ(parse_command("hide control points").view, ViewItem::ControlPoints);
  EXPECT_EQ(parse_command("show cage  # comment").kind, CommandKind::Show);
  EXPECT_EQ(parse_command("select part #7").part, "#7");
  EXPECT_EQ(parse_command("threshold 0.2 part #3 # why").part, "#3");
  EXPECT_THROW(parse_command("  # only a comment"), InputError);
}

TEST(Command, ToStringRoundTrips) {
  for (const char* text : {"select",
                           "discard part \"Nail\"",
                           "select point 3",
                           "select all",
                           "level 1",
                           "previous level",
                           "threshold 0.25",
                           "threshold auto part \"Index finger\"",
                           "translate 0.1 -0.2 3",
                           "rotate 1 0 0  0 0 1",
                           "scale 1.5",
                           "scale 0.5 selection",
                           "stretch 2 1 0 0",
                           "stretch 0.5 0 0 1 selection",
                           "undo",
                           "redo",
                           "reset",
                           "save \"a b.obj\"",
                           "save annotations \"x.triant\"",
                           "hide cage",
                           "show control points",
                           "stop",
                           "select part a\"b",
                           "save a\"b\"",
                           "select part \"say \\\"hi\\\"\"",
                           "save \"c:\\\\x\"",
                           "select part #7"}) {
    const Command c = parse_command(text);
    EXPECT_EQ(parse_command(to_string(c)), c) << text << " -> " << to_string(c);
  }
}

TEST(Command, QuotesAndBackslashesInNames) {
  EXPECT_EQ(parse_command("select part \"say \\\"hi\\\"\"").part, "say \"hi\"");
  EXPECT_EQ(parse_command("select part a\"b").part, "a\"b");
  EXPECT_EQ(parse_command("save \"dir\\\\file.obj\"").path, "dir\\file.obj");
  EXPECT_EQ(parse_command("save C:\\dir\\f.obj").path, "C:\\dir\\f.obj");  // bare: as written
}

TEST(Command, ErrorsNameLineAndWhatIsExpected) {
  EXPECT_NE(error_of("jump 3").find("s.txt:7: unknown command 'jump'; commands are: select"), std::string::npos);
  EXPECT_NE(error_of("translate 1 2").find("s.txt:7: expected three numbers"), std::string::npos);
  EXPECT_NE(error_of("translate 1 2 x").find("got 'x'"), std::string::npos);
  EXPECT_NE(error_of("translate 1 2 nan").find("got 'nan'"), std::string::npos);
  EXPECT_NE(error_of("select point -1").find(">= 0"), std::string::npos);
  EXPECT_NE(error_of("select point 1.5").find("got '1.5'"), std::string::npos);
  EXPECT_NE(error_of("threshold 2").find("[0, 1]"), std::string::npos);
  EXPECT_NE(error_of("scale 0").find("> 0"), std::string::npos);
  EXPECT_NE(error_of("rotate 0 0 0 1 0 0").find("non-zero"), std::string::npos);
  EXPECT_NE(error_of("select part \"Index").find("unterminated quote"), std::string::npos);
  EXPECT_NE(error_of("hide everything").find("'cage', 'control points' or 'texture'"), std::string::npos);
  EXPECT_NE(error_of("undo twice").find("unexpected 'twice'"), std::string::npos);
  EXPECT_NE(error_of("").find("empty command"), std::string::npos);
}

TEST(Command, ScriptSkipsCommentsAndKeepsLineNumbers) {
  std::istringstream s("# header\n\nselect all\n  # indented comment\ntranslate 1 0 0\n");
  const auto lines = parse_script(s, "x.script");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].line, 3u);
  EXPECT_EQ(lines[1].line, 5u);
  std::istringstream bad("select all\nfly\n");
  try {
    parse_script(bad, "x.script");
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2u);
  }
}

}  // namespace semcage
