#include "semcage/io/annotations_io.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "semcage/core/error.h"
#include "test_support.h"

namespace semcage {
namespace {

AnnotationFile parse(const std::string& text) {
  std::istringstream in(text);
  return io::read_annotations(in, "test.triant");
}

// The message of the InputError that reading `text` throws ("<no error>" if none).
std::string read_error(const std::string& text, std::size_t* line = nullptr) {
  try {
    parse(text);
  } catch (const InputError& e) {
    if (line) *line = e.line();
    return e.what();
  }
  return "<no error>";
}

std::string wrap(const std::string& entry) { return R"({"annotations": [)" + entry + "]}"; }

void expect_same(const AnnotationFile& a, const AnnotationFile& b) {
  ASSERT_EQ(a.annotations.size(), b.annotations.size());
  EXPECT_EQ(a.order, b.order);
  for (std::size_t i = 0; i < a.annotations.size(); ++i) {
    const Annotation &x = a.annotations[i], &y = b.annotations[i];
    EXPECT_EQ(x.id, y.id) << i;
    EXPECT_EQ(x.father, y.father) << i;
    EXPECT_EQ(x.level, y.level) << i;
    EXPECT_EQ(x.tag, y.tag) << i;
    EXPECT_EQ(x.color, y.color) << i;
    EXPECT_EQ(x.triangles, y.triangles) << i;
    EXPECT_EQ(x.triangle_ids_as_strings, y.triangle_ids_as_strings) << i;
  }
}

AnnotationFile round_trip(const AnnotationFile& file, Eigen::Index num_faces) {
  std::ostringstream out;
  io::write_annotations(out, file, num_faces);
  AnnotationFile back = parse(out.str());
  back.order = file.order;
  apply_triangle_order(back.annotations, file.order, num_faces);
  return back;
}

#define EXPECT_CONTAINS(haystack, needle) EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << (haystack)

}  // namespace

TEST(AnnotationsIo, ReadsFullSchema) {
  const AnnotationFile f = parse(R"({
    "annotations": [
      {"id": 0, "tag": "Hand", "level": 0, "father": -1, "color": [255, 255, 255],
       "triangles": [11, 10, 9]},
      {"id": 1, "father": 0, "tag": "Little finger", "color": [114, 159, 207], "triangles": [3]}
    ]})");
  ASSERT_EQ(f.annotations.size(), 2u);
  EXPECT_EQ(f.order, TriangleOrder::Forward);
  const Annotation& a = f.annotations[0];
  EXPECT_EQ(a.id, 0);
  EXPECT_EQ(a.father, -1);
  EXPECT_EQ(a.level, 0);
  EXPECT_EQ(a.tag, "Hand");
  EXPECT_EQ(a.color, (Rgb{255, 255, 255}));
  EXPECT_EQ(a.triangles, (std::vector<int>{11, 10, 9}));  // file order kept
  EXPECT_FALSE(a.triangle_ids_as_strings);
  EXPECT_EQ(f.annotations[1].father, 0);
  EXPECT_FALSE(f.annotations[1].level.has_value());
}

TEST(AnnotationsIo, ReadsLegacyStringIdsAndIgnoresUnknownKeys) {
  const AnnotationFile f = parse(
      R"({"version": 2, "annotations": [{"tag": "Palm", "triangles": ["4", "7", "0"],
          "extra": {"x": [1]}}, {"tag": "", "triangles": []}]})");
  ASSERT_EQ(f.annotations.size(), 2u);
  const Annotation& a = f.annotations[0];
  EXPECT_FALSE(a.id || a.father || a.level || a.color);
  EXPECT_EQ(a.triangles, (std::vector<int>{4, 7, 0}));
  EXPECT_TRUE(a.triangle_ids_as_strings);
  EXPECT_EQ(f.annotations[1].tag, "");
  EXPECT_TRUE(f.annotations[1].triangles.empty());
  EXPECT_TRUE(parse(R"({"annotations": []})").annotations.empty());
}

TEST(AnnotationsIo, MalformedJsonNamesTheLine) {
  std::size_t line = 0;
  const std::string e = read_error(
      "{\n  \"annotations\": [\n    {\"tag\": \"A\",\n"
      "     \"triangles\": [1, 2,, 3]}\n  ]\n}\n",
      &line);
  EXPECT_EQ(line, 4u) << e;
  EXPECT_CONTAINS(e, "test.triant:4: malformed JSON");
  EXPECT_CONTAINS(read_error(""), "test.triant:1: malformed JSON");
  EXPECT_CONTAINS(read_error("{\"annotations\": [] } // comment"), "malformed JSON");
  EXPECT_CONTAINS(read_error("{\"annotations\": [],}"), "malformed JSON");
  // A number too large for a double is an out_of_range error in nlohmann, without a position.
  const std::string big = read_error("{\"annotations\": [\n{\"tag\": \"A\",\n \"triangles\": [8E978]}]}", &line);
  EXPECT_EQ(line, 3u) << big;
  EXPECT_CONTAINS(big, "test.triant:3: malformed JSON at column");
  EXPECT_CONTAINS(big, "number overflow parsing '8E978'");
  // Raw control bytes in the input stay escaped in the message.
  const std::string ctl = read_error(std::string("{\"a\x01\": 1}"));
  EXPECT_CONTAINS(ctl, "malformed JSON");
  EXPECT_EQ(ctl.find('\x01'), std::string::npos);
}

TEST(AnnotationsIo, TopLevelErrors) {
  EXPECT_CONTAINS(read_error("[1, 2]"), "test.triant: top level is not a JSON object");
  EXPECT_CONTAINS(read_error(R"({"annotation": []})"), "missing \"annotations\" array");
  EXPECT_CONTAINS(read_error(R"({"annotations": {"tag": "A"}})"), "\"annotations\" {\"tag\":\"A\"} is not an array");
  EXPECT_CONTAINS(read_error(R"({"annotations": [{"tag": "A", "triangles": []}, 5]})"),
                  "annotation 1: expected an object, got 5");
}

TEST(AnnotationsIo, TagAndTrianglesAreRequired) {
  EXPECT_CONTAINS(read_error(wrap(R"({"triangles": [1]})")), "annotation 0: missing \"tag\"");
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": 7, "triangles": [1]})")), "annotation 0: \"tag\" 7 is not a string");
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "Palm"})")), "annotation 0 ('Palm'): missing \"triangles\"");
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "Palm", "triangles": 3})")),
                  "annotation 0 ('Palm'): \"triangles\" 3 is not an array");
}

TEST(AnnotationsIo, BadTriangleIds) {
  const std::string entries = R"({"tag": "Hand", "triangles": [0]},
      {"tag": "Thumb", "triangles": [1]}, {"tag": "Wrist", "triangles": [2]},)";
  EXPECT_CONTAINS(read_error(wrap(entries + R"({"tag": "Index finger", "triangles": ["1", "abc"]})")),
                  "test.triant: annotation 3 ('Index finger'): triangle id 'abc' (triangles[1]) "
                  "is not an integer");
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "A", "triangles": [1.5]})")),
                  "annotation 0 ('A'): triangle id 1.5 (triangles[0]) is not an integer");
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "A", "triangles": [2.0]})")), "is not an integer");
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "A", "triangles": [true]})")),
                  "triangle id true (triangles[0]) is not an integer");
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "A", "triangles": [3, -2]})")),
                  "annotation 0 ('A'): triangle id -2 (triangles[1]) is negative");
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "A", "triangles": ["-2"]})")), "is negative");
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "A", "triangles": [99999999999]})")),
                  "triangle id 99999999999 (triangles[0]) is too large");
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "A", "triangles": [18446744073709551615]})")), "is too large");
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "A", "triangles": [" 4"]})")), "is not an integer");
}

TEST(AnnotationsIo, BadColour) {
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "Palm", "color": [300, 0, 0], "triangles": []})")),
                  "test.triant: annotation 0 ('Palm'): \"color\" [300,0,0]: component 300 is not "
                  "an integer in 0-255");
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "Palm", "color": [0.5, 0, 0], "triangles": []})")),
                  "component 0.5 is not an integer in 0-255");
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "Palm", "color": [-1, 0, 0], "triangles": []})")), "component -1");
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "Palm", "color": [1, 2], "triangles": []})")),
                  "annotation 0 ('Palm'): \"color\" [1,2] is not [r, g, b]");
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "Palm", "color": "red", "triangles": []})")),
                  "\"color\" 'red' is not [r, g, b]");
}

TEST(AnnotationsIo, BadIdFatherLevel) {
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "A", "id": "3", "triangles": []})")),
                  "annotation 0 ('A'): \"id\" '3' is not a non-negative integer");
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "A", "id": -1, "triangles": []})")),
                  "\"id\" -1 is not a non-negative integer");
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "A", "father": -2, "triangles": []})")),
                  "\"father\" -2 is not an annotation id or -1");
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "A", "level": 1.5, "triangles": []})")),
                  "\"level\" 1.5 is not a non-negative integer");
  EXPECT_CONTAINS(read_error(wrap(R"({"tag": "A", "id": null, "triangles": []})")), "\"id\" null is not");
}

TEST(AnnotationsIo, LongAndOddTagsAreQuotedSafely) {
  const std::string e = read_error(wrap(R"({"tag": "a\u0001b very long tag that goes on and on and on and on",
                "triangles": [-1]})"));
  EXPECT_CONTAINS(e, "annotation 0 ('a\\x01b very long");
  EXPECT_CONTAINS(e, "...')");
}

// Hierarchy errors, end to end from file text: they name the annotation and the value.
TEST(AnnotationsIo, HierarchyErrorsFromFile) {
  const Mesh m = test::box();
  auto build_error = [&](const std::string& text) -> std::string {
    try {
      build_part_hierarchy(parse(text).annotations, m, "box", "test.triant");
    } catch (const InputError& e) {
      return e.what();
    }
    return "<no error>";
  };
  const std::string root = R"({"id": 0, "father": -1, "tag": "Box",
      "triangles": [0,1,2,3,4,5,6,7,8,9,10,11]},)";
  EXPECT_CONTAINS(build_error(wrap(root + R"({"id": 1, "father": 9, "tag": "Lid", "triangles": [1]})")),
                  "test.triant: annotation 1 ('Lid'): father 9 is not the id of any annotation");
  EXPECT_CONTAINS(build_error(wrap(root + R"({"id": 1, "father": 2, "tag": "A", "triangles": [1]},
                                 {"id": 2, "father": 1, "tag": "B", "triangles": [1]})")),
                  "father links form a cycle: annotation 1 ('A') id 1 -> annotation 2 ('B') id 2 "
                  "-> annotation 1 ('A')");
  EXPECT_CONTAINS(build_error(wrap(root + R"({"id": 1, "father": 0, "tag": "Lid", "triangles": [12]})")),
                  "annotation 1 ('Lid'): triangle id 12 is out of range (the mesh has 12 faces");
  EXPECT_CONTAINS(build_error(wrap(root + R"({"id": 0, "father": 0, "tag": "Lid", "triangles": [1]})")),
                  "annotation 1 ('Lid'): duplicate id 0 (also annotation 0 ('Box'))");
}

TEST(AnnotationsIo, WriteSchemaAndKeyOrder) {
  AnnotationFile f;
  Annotation full;
  full.id = 0;
  full.father = -1;
  full.level = 0;
  full.tag = "Hand";
  full.color = Rgb{1, 2, 3};
  full.triangles = {2, 0};
  Annotation bare;
  bare.tag = "Palm";
  bare.triangles = {1};
  bare.triangle_ids_as_strings = true;
  f.annotations = {full, bare};
  std::ostringstream out;
  io::write_annotations(out, f, 3);
  const std::string s = out.str();
  const std::size_t id = s.find("\"id\""), father = s.find("\"father\""), level = s.find("\"level\""),
                    tag = s.find("\"tag\""), color = s.find("\"color\""), tris = s.find("\"triangles\"");
  ASSERT_NE(id, std::string::npos);
  EXPECT_LT(id, father);
  EXPECT_LT(father, level);
  EXPECT_LT(level, tag);
  EXPECT_LT(tag, color);
  EXPECT_LT(color, tris);
  EXPECT_CONTAINS(s, "\n    \"annotations\": [\n");        // 4-space indent like the authors' files
  EXPECT_CONTAINS(s, "\"1\"");                             // string ids stay strings
  EXPECT_EQ(s.find("\"id\"", id + 1), std::string::npos);  // unset fields are not written
  EXPECT_EQ(s.back(), '\n');
  expect_same(parse(s), f);
}

TEST(AnnotationsIo, WriteReversedConvertsBackToFileNumbering) {
  // A legacy file: file id t is face F-1-t. After reading and renumbering, writing restores it.
  const std::string text = wrap(R"({"tag": "A", "triangles": [0, 1, 9]},
                                    {"tag": "B", "triangles": ["3", "12"]})");
  AnnotationFile f = parse(text);
  apply_triangle_order(f.annotations, TriangleOrder::Reversed, 10);
  f.order = TriangleOrder::Reversed;
  EXPECT_EQ(f.annotations[0].triangles, (std::vector<int>{9, 8, 0}));
  EXPECT_EQ(f.annotations[1].triangles, (std::vector<int>{6, 12}));  // out of range: kept
  std::ostringstream out;
  io::write_annotations(out, f, 10);
  const AnnotationFile raw = parse(out.str());
  EXPECT_EQ(raw.annotations[0].triangles, (std::vector<int>{0, 1, 9}));
  EXPECT_EQ(raw.annotations[1].triangles, (std::vector<int>{3, 12}));
  EXPECT_TRUE(raw.annotations[1].triangle_ids_as_strings);
  expect_same(round_trip(f, 10), f);
  EXPECT_EQ(f.annotations[0].triangles, (std::vector<int>{9, 8, 0}));  // input untouched
}

TEST(AnnotationsIo, ReadWritePathsAndUtf8Tags) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("semcage_annotations_io_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "x.triant").string();
  AnnotationFile f = parse(wrap(R"({"id": 4, "tag": "Pouce \u00e9 \u624b", "triangles": [5]})"));
  io::write_annotations(path, f, 6);
  expect_same(io::read_annotations(path), f);
  EXPECT_EQ(io::read_annotations(path).annotations[0].tag, "Pouce \xc3\xa9 \xe6\x89\x8b");
  try {
    io::read_annotations((dir / "missing.triant").string());
    ADD_FAILURE() << "no error for a missing file";
  } catch (const InputError& e) {
    EXPECT_CONTAINS(e.what(), "missing.triant: cannot open");
  }
  EXPECT_THROW(io::write_annotations((dir / "no/such/dir.triant").string(), f, 6), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST(AnnotationsIoSeed, RoundTripEverySeedFile) {
  SEMCAGE_REQUIRE_SEED();
  const struct {
    const char* file;
    std::size_t count;
    int faces;
  } seeds[] = {{"hand.triant", 13, 20686},
               {"hand_flat_legacy.triant", 7, 20686},
               {"bob.triant", 6, 10688},
               {"teapot.triant", 11, 23294}};
  for (const auto& s : seeds) {
    AnnotationFile f = io::read_annotations(test::seed_path(s.file));
    ASSERT_EQ(f.annotations.size(), s.count) << s.file;
    expect_same(round_trip(f, s.faces), f);
    // And under the legacy numbering, which the writer must undo.
    apply_triangle_order(f.annotations, TriangleOrder::Reversed, s.faces);
    f.order = TriangleOrder::Reversed;
    expect_same(round_trip(f, s.faces), f);
  }
}

TEST(AnnotationsIoSeed, HandFile) {
  SEMCAGE_REQUIRE_SEED();
  const AnnotationFile f = io::read_annotations(test::seed_path("hand.triant"));
  ASSERT_EQ(f.annotations.size(), 13u);
  EXPECT_EQ(f.annotations[0].tag, "Hand");
  EXPECT_EQ(f.annotations[0].triangles.size(), 20686u);
  EXPECT_EQ(f.annotations[0].triangles.front(), 20685);
  EXPECT_EQ(f.annotations[4].tag, "Index finger");
  EXPECT_EQ(f.annotations[4].color, (Rgb{245, 121, 0}));
  EXPECT_EQ(f.annotations[12].father, 5);
  const AnnotationFile legacy = io::read_annotations(test::seed_path("hand_flat_legacy.triant"));
  ASSERT_EQ(legacy.annotations.size(), 7u);
  for (const Annotation& a : legacy.annotations) EXPECT_FALSE(a.id || a.father || a.level || a.color) << a.tag;
}

}  // namespace semcage
