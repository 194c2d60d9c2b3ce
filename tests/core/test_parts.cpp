#include "semcage/core/parts.h"

#include <algorithm>
#include <fstream>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include "semcage/core/error.h"
#include "semcage/io/annotations_io.h"
#include "test_support.h"

namespace semcage {
namespace {

// n x n unit quads in the z = 0 plane, two triangles each (all of area 0.5). With `shuffle`,
// faces are put in a fixed pseudo-random order, so face numbers carry no spatial meaning and a
// wrong numbering scatters a part (a plain grid is symmetric under t -> F-1-t).
Mesh grid(int n, bool shuffle = false) {
  Mesh m;
  m.V.resize((n + 1) * (n + 1), 3);
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x) m.V.row(y * (n + 1) + x) << x, y, 0.0;
  std::vector<std::array<int, 3>> faces;
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const int a = y * (n + 1) + x, b = a + 1, c = a + n + 1, d = c + 1;
      faces.push_back({a, b, d});
      faces.push_back({a, d, c});
    }
  }
  if (shuffle) std::shuffle(faces.begin(), faces.end(), std::mt19937(12345));
  m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f)
    m.F.row(static_cast<Eigen::Index>(f)) << faces[f][0], faces[f][1], faces[f][2];
  return m;
}

Annotation ann(const std::string& tag, std::vector<int> triangles) {
  Annotation a;
  a.tag = tag;
  a.triangles = std::move(triangles);
  return a;
}

Annotation ann(int id, int father, const std::string& tag, std::vector<int> triangles) {
  Annotation a = ann(tag, std::move(triangles));
  a.id = id;
  a.father = father;
  return a;
}

std::vector<int> range(int begin, int end) {
  std::vector<int> v(static_cast<std::size_t>(end - begin));
  std::iota(v.begin(), v.end(), begin);
  return v;
}

std::string error_of(const std::vector<Annotation>& a, const Mesh& m) {
  try {
    build_part_hierarchy(a, m, "mesh", "test.triant");
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no error>";
}

// The seed meshes are read here with a minimal OBJ parser ("v x y z", "f a//a b//b c//c"), so
// these tests do not depend on the general mesh reader.
Mesh read_seed_obj(const std::string& file) {
  std::ifstream in(test::seed_path(file));
  std::vector<double> v;
  std::vector<int> f;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string kind;
    s >> kind;
    if (kind == "v") {
      double x, y, z;
      s >> x >> y >> z;
      v.insert(v.end(), {x, y, z});
    } else if (kind == "f") {
      std::string c;
      for (int k = 0; k < 3 && (s >> c); ++k) f.push_back(std::stoi(c) - 1);
    }
  }
  Mesh m;
  m.V.resize(static_cast<Eigen::Index>(v.size() / 3), 3);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) m.V.row(i) << v[3 * i], v[3 * i + 1], v[3 * i + 2];
  m.F.resize(static_cast<Eigen::Index>(f.size() / 3), 3);
  for (Eigen::Index i = 0; i < m.F.rows(); ++i) m.F.row(i) << f[3 * i], f[3 * i + 1], f[3 * i + 2];
  return m;
}

bool has_note(const PartHierarchy& h, const std::string& needle) {
  return std::any_of(h.notes.begin(), h.notes.end(),
                     [&](const std::string& n) { return n.find(needle) != std::string::npos; });
}

}  // namespace

TEST(Parts, CreatedRootAndContainmentOnBox) {
  const Mesh m = test::box();
  // No ids, no fathers, nothing covers all 12 faces: a root is created, parents by containment.
  const std::vector<Annotation> a = {ann("Bottom", {0, 1}), ann("Sides", range(4, 12)), ann("Left", {8, 9})};
  const PartHierarchy h = build_part_hierarchy(a, m, "box", "box.triant");
  ASSERT_EQ(h.parts.size(), 4u);
  EXPECT_EQ(h.parts[0].tag, "box");
  EXPECT_EQ(h.parts[0].annotation, -1);
  EXPECT_EQ(h.parts[0].parent, -1);
  EXPECT_EQ(h.parts[0].triangles, range(0, 12));
  EXPECT_EQ(h.parts[0].vertices, range(0, 8));
  EXPECT_EQ(h.parts[0].color, (Rgb{200, 200, 200}));
  EXPECT_EQ(h.annotation_part, (std::vector<int>{1, 2, 3}));  // created root: part = ann + 1
  for (int k = 1; k <= 3; ++k) EXPECT_EQ(h.parts[k].annotation, k - 1);
  EXPECT_EQ(h.parts[1].parent, 0);
  EXPECT_EQ(h.parts[2].parent, 0);
  EXPECT_EQ(h.parts[3].parent, 2);
  EXPECT_EQ(h.parts[0].children, (std::vector<int>{1, 2}));
  EXPECT_EQ(h.parts[2].children, (std::vector<int>{3}));
  EXPECT_EQ(h.parts[3].level, 2);
  EXPECT_EQ(h.parts[3].path, "box/Sides/Left");
  EXPECT_EQ(h.max_level(), 2);
  EXPECT_EQ(h.parts_at_level(1), (std::vector<int>{1, 2}));
  EXPECT_TRUE(has_note(h, "created root part 'box'"));
  EXPECT_TRUE(has_note(h, "containment"));
}

TEST(Parts, ContainmentFraction) {
  const Mesh m = grid(10);                // 200 triangles of equal area
  std::vector<int> in95 = range(80, 99);  // 19 inside the parent, 1 outside
  in95.push_back(150);
  std::vector<int> in80 = range(60, 76);  // 16 inside, 4 outside (and disjoint from In95)
  for (int t : {151, 152, 153, 154}) in80.push_back(t);
  const std::vector<Annotation> a = {ann("Parent", range(0, 100)), ann("In95", in95), ann("In80", in80)};
  const PartHierarchy h = build_part_hierarchy(a, m, "grid", "grid.triant");
  EXPECT_EQ(h.parts[h.annotation_part[1]].parent, h.annotation_part[0]);
  EXPECT_EQ(h.parts[h.annotation_part[2]].parent, 0);  // 80% < 90%: under the root
  EXPECT_EQ(h.parts[h.annotation_part[2]].level, 1);

  HierarchyOptions loose;
  loose.containment_fraction = 0.75;
  const PartHierarchy h2 = build_part_hierarchy(a, m, "grid", "grid.triant", loose);
  EXPECT_EQ(h2.parts[h2.annotation_part[2]].parent, h2.annotation_part[0]);
}

TEST(Parts, ContainmentPicksSmallestContainerAndIsAreaWeighted) {
  Mesh m = grid(10);
  // Stretch triangle 150 to area 5 (the others have 0.5), so a child holding it and 19 triangles
  // of Mid lies 95% inside Mid by count but only 66% by area.
  m.V.row(m.F(150, 2)) << 6.0, 17.0, 0.0;
  std::vector<int> child = range(60, 79);
  child.push_back(150);
  const std::vector<Annotation> a = {ann("Big", range(0, 100)), ann("Mid", range(50, 100)), ann("Small", range(80, 99)),
                                     ann("Child", child), ann("Leaf", {81, 82})};
  const PartHierarchy h = build_part_hierarchy(a, m, "grid", "grid.triant");
  auto parent_tag = [&](int ann_index) { return h.parts[h.parts[h.annotation_part[ann_index]].parent].tag; };
  EXPECT_EQ(parent_tag(1), "Big");
  EXPECT_EQ(parent_tag(2), "Mid");
  EXPECT_EQ(parent_tag(3), "grid");   // 95% inside Mid by count, 66% by area
  EXPECT_EQ(parent_tag(4), "Small");  // the smallest of Big, Mid, Small that contains it
  EXPECT_EQ(h.parts[h.annotation_part[4]].path, "grid/Big/Mid/Small/Leaf");
}

TEST(Parts, IdenticalSetsTieBreakByFileOrderAndEmptyGoesUnderRoot) {
  const Mesh m = test::box();
  const std::vector<Annotation> a = {ann("First", {0, 1, 2}), ann("Second", {2, 1, 0}), ann("Empty", {})};
  const PartHierarchy h = build_part_hierarchy(a, m, "box", "box.triant");
  EXPECT_EQ(h.parts[2].parent, 1);  // same triangles: the later one goes under the earlier
  EXPECT_EQ(h.parts[1].parent, 0);
  EXPECT_EQ(h.parts[3].parent, 0);
  EXPECT_TRUE(h.parts[3].triangles.empty());
  EXPECT_TRUE(h.parts[3].vertices.empty());
}

TEST(Parts, RootAnnotationDetected) {
  const Mesh m = test::box();
  Annotation whole = ann(0, -1, "Box", range(0, 12));
  whole.level = 0;
  whole.color = Rgb{1, 2, 3};
  Annotation top = ann(1, -1, "Top", {2, 3});  // father -1 but not everything: under the root
  Annotation top_half = ann(2, 1, "Half", {2});
  const PartHierarchy h = build_part_hierarchy({whole, top, top_half}, m, "box", "box.triant");
  ASSERT_EQ(h.parts.size(), 3u);
  EXPECT_EQ(h.parts[0].annotation, 0);
  EXPECT_EQ(h.parts[0].tag, "Box");
  EXPECT_EQ(h.parts[0].color, (Rgb{1, 2, 3}));
  EXPECT_EQ(h.annotation_part, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(h.parts[1].parent, 0);
  EXPECT_EQ(h.parts[2].parent, 1);
  EXPECT_EQ(h.parts[2].path, "Box/Top/Half");
  EXPECT_FALSE(has_note(h, "created root"));
  EXPECT_TRUE(h.notes.empty()) << h.notes.front();
}

TEST(Parts, RootNotFirstInFileAndFathersPointingForward) {
  const Mesh m = test::box();
  // The child comes before its father, and the root is third.
  const std::vector<Annotation> a = {ann(10, 11, "Nail", {4}), ann(11, 12, "Finger", {4, 5}),
                                     ann(12, -1, "Hand", range(0, 12)), ann(13, 12, "Palm", {0, 1})};
  const PartHierarchy h = build_part_hierarchy(a, m, "hand", "hand.triant");
  EXPECT_EQ(h.annotation_part, (std::vector<int>{1, 2, 0, 3}));
  EXPECT_EQ(h.parts[0].tag, "Hand");
  EXPECT_EQ(h.parts[1].tag, "Nail");
  EXPECT_EQ(h.parts[1].parent, 2);
  EXPECT_EQ(h.parts[1].level, 2);
  EXPECT_EQ(h.parts[1].path, "Hand/Finger/Nail");
  EXPECT_EQ(h.parts[0].children, (std::vector<int>{2, 3}));
}

TEST(Parts, LevelMismatchIsANoteAndFatherOutsideIsANote) {
  const Mesh m = test::box();
  Annotation root = ann(0, -1, "Box", range(0, 12));
  Annotation child = ann(1, 0, "Bottom", {0, 1});
  child.level = 3;
  Annotation stray = ann(2, 1, "Stray", {6, 7});  // not inside its father at all
  const PartHierarchy h = build_part_hierarchy({root, child, stray}, m, "box", "box.triant");
  EXPECT_EQ(h.parts[1].level, 1);
  EXPECT_TRUE(has_note(h, "annotation 1 ('Bottom'): level 3 in the file, depth 1"));
  EXPECT_TRUE(has_note(h, "annotation 2 ('Stray') lies only 0% inside its father"));
}

TEST(Parts, CreatedRootWithFatherLinks) {
  const Mesh m = test::box();
  // "Hand" is the top annotation but misses faces: it is a child of a created root.
  const std::vector<Annotation> a = {ann(0, -1, "Hand", range(0, 11)), ann(1, 0, "Finger", {1, 2})};
  const PartHierarchy h = build_part_hierarchy(a, m, "hand", "hand.triant");
  EXPECT_EQ(h.parts[0].tag, "hand");
  EXPECT_EQ(h.parts[2].path, "hand/Hand/Finger");
}

TEST(Parts, FathersIgnoredWhenAnIdIsMissing) {
  const Mesh m = test::box();
  std::vector<Annotation> a = {ann(0, -1, "Box", range(0, 12)), ann(1, 0, "Bottom", {0, 1})};
  a.push_back(ann("NoId", {0}));
  a.back().father = 1;
  const PartHierarchy h = build_part_hierarchy(a, m, "box", "box.triant");
  EXPECT_TRUE(has_note(h, "father links ignored: annotation 2 ('NoId') has no id"));
  EXPECT_EQ(h.parts[2].parent, 1);  // by containment, which agrees here
}

TEST(Parts, OutOfRangeTriangle) {
  const Mesh m = test::box();
  const std::string big = error_of({ann("Box", range(0, 12)), ann("Lid", {3, 12})}, m);
  EXPECT_NE(big.find("test.triant: annotation 1 ('Lid'): triangle id 12 is out of range"), std::string::npos) << big;
  EXPECT_NE(big.find("12 faces"), std::string::npos) << big;
  const std::string neg = error_of({ann("Lid", {-5})}, m);
  EXPECT_NE(neg.find("annotation 0 ('Lid'): triangle id -5"), std::string::npos) << neg;
}

TEST(Parts, DuplicateIds) {
  const Mesh m = test::box();
  const std::string e = error_of({ann(0, -1, "Box", range(0, 12)), ann(3, 0, "A", {1}), ann(3, 0, "B", {2})}, m);
  EXPECT_NE(e.find("annotation 2 ('B'): duplicate id 3 (also annotation 1 ('A'))"), std::string::npos) << e;
}

TEST(Parts, UnknownFather) {
  const Mesh m = test::box();
  const std::string e = error_of({ann(0, -1, "Box", range(0, 12)), ann(1, 42, "A", {1})}, m);
  EXPECT_NE(e.find("annotation 1 ('A'): father 42 is not the id of any annotation"), std::string::npos) << e;
}

TEST(Parts, FatherCycle) {
  const Mesh m = test::box();
  const std::string e = error_of({ann(0, -1, "Box", range(0, 12)), ann(1, 3, "A", {1}), ann(2, 1, "B", {1}),
                                  ann(3, 2, "C", {1}), ann(4, 0, "D", {2})},
                                 m);
  EXPECT_NE(e.find("father links form a cycle"), std::string::npos) << e;
  for (const char* who : {"annotation 1 ('A')", "annotation 2 ('B')", "annotation 3 ('C')"})
    EXPECT_NE(e.find(who), std::string::npos) << e;
  EXPECT_EQ(e.find("('D')"), std::string::npos) << e;
  const std::string self = error_of({ann(0, -1, "Box", range(0, 12)), ann(5, 5, "Self", {1})}, m);
  EXPECT_NE(self.find("cycle: annotation 1 ('Self') id 5 -> annotation 1 ('Self')"), std::string::npos) << self;
}

TEST(Parts, TrianglesSortedUniqueVerticesAndPalette) {
  const Mesh m = test::box();
  const std::vector<Annotation> a = {ann("Top", {3, 2, 3}), ann("Bottom", {1, 0})};
  const PartHierarchy h = build_part_hierarchy(a, m, "box", "box.triant");
  EXPECT_EQ(h.parts[1].triangles, (std::vector<int>{2, 3}));
  EXPECT_EQ(h.parts[1].vertices, (std::vector<int>{4, 5, 6, 7}));
  EXPECT_EQ(h.parts[2].vertices, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_TRUE(has_note(h, "annotation 0 ('Top') lists 1 triangle(s) more than once"));
  EXPECT_EQ(h.parts[1].color, palette_color(1));
  EXPECT_EQ(h.parts[2].color, palette_color(2));
  std::set<Rgb> distinct;
  for (int k = 0; k < 16; ++k) distinct.insert(palette_color(k));
  EXPECT_EQ(distinct.size(), 16u);
  EXPECT_EQ(palette_color(7), palette_color(7));
}

TEST(Parts, EmptyAnnotationListGivesOnlyTheRoot) {
  const PartHierarchy h = build_part_hierarchy({}, test::box(), "box", "box.triant");
  ASSERT_EQ(h.parts.size(), 1u);
  EXPECT_EQ(h.parts[0].path, "box");
  EXPECT_EQ(h.max_level(), 0);
  EXPECT_EQ(PartHierarchy{}.max_level(), -1);
}

TEST(Parts, GuessTriangleOrderOnShuffledGrid) {
  const Mesh m = grid(12, /*shuffle=*/true);
  const int nf = static_cast<int>(m.num_faces());
  // Spatial blocks: faces whose first corner lies in a quadrant of the grid.
  std::vector<Annotation> mesh_order(4);
  for (int f = 0; f < nf; ++f) {
    const double x = m.V(m.F(f, 0), 0), y = m.V(m.F(f, 0), 1);
    mesh_order[(x < 6 ? 0 : 1) + (y < 6 ? 0 : 2)].triangles.push_back(f);
  }
  const TriangleOrderGuess fwd = guess_triangle_order(mesh_order, m);
  EXPECT_EQ(fwd.order, TriangleOrder::Forward);
  EXPECT_NEAR(fwd.forward_coherence, 1.0, 1e-12);
  EXPECT_LT(fwd.reversed_coherence, 0.9);

  std::vector<Annotation> file_order = mesh_order;
  apply_triangle_order(file_order, TriangleOrder::Reversed, nf);
  EXPECT_EQ(file_order[0].triangles[0], nf - 1 - mesh_order[0].triangles[0]);
  const TriangleOrderGuess rev = guess_triangle_order(file_order, m);
  EXPECT_EQ(rev.order, TriangleOrder::Reversed);
  EXPECT_DOUBLE_EQ(rev.reversed_coherence, fwd.forward_coherence);
  EXPECT_DOUBLE_EQ(rev.forward_coherence, fwd.reversed_coherence);

  apply_triangle_order(file_order, TriangleOrder::Reversed, nf);  // its own inverse
  for (int k = 0; k < 4; ++k) EXPECT_EQ(file_order[k].triangles, mesh_order[k].triangles);
}

TEST(Parts, GuessTriangleOrderTiesAndOutOfRange) {
  const Mesh m = test::box();
  const TriangleOrderGuess none = guess_triangle_order({ann("Empty", {})}, m);
  EXPECT_EQ(none.order, TriangleOrder::Forward);
  EXPECT_EQ(none.forward_coherence, 0.0);
  EXPECT_EQ(none.reversed_coherence, 0.0);
  // Out-of-range ids are ignored by the guess and left alone by the renumbering.
  std::vector<Annotation> a = {ann("Odd", {-3, 0, 1, 12, 1000})};
  const TriangleOrderGuess g = guess_triangle_order(a, m);
  EXPECT_GE(g.forward_coherence, 0.0);
  EXPECT_LE(g.forward_coherence, 1.0);
  apply_triangle_order(a, TriangleOrder::Reversed, 12);
  EXPECT_EQ(a[0].triangles, (std::vector<int>{-3, 11, 10, 12, 1000}));
  apply_triangle_order(a, TriangleOrder::Forward, 12);
  EXPECT_EQ(a[0].triangles, (std::vector<int>{-3, 11, 10, 12, 1000}));
  const std::string e = error_of(a, m);
  EXPECT_NE(e.find("triangle id -3"), std::string::npos) << e;
}

TEST(Parts, FindParts) {
  const Mesh m = test::box();
  const std::vector<Annotation> a = {ann("Hand", range(0, 12)), ann("Index finger", {0, 1, 2}),
                                     ann("Nail", {0}),          ann("Thumb", {6, 7, 8}),
                                     ann("Nail", {6}),          ann("Odd[2]", {11})};
  const PartHierarchy h = build_part_hierarchy(a, m, "box", "box.triant");
  ASSERT_EQ(h.parts[0].tag, "Hand");
  EXPECT_EQ(find_parts(h, "index FINGER"), (std::vector<int>{1}));
  EXPECT_EQ(find_parts(h, "  Thumb \t"), (std::vector<int>{3}));
  EXPECT_EQ(find_parts(h, "nail"), (std::vector<int>{2, 4}));
  EXPECT_EQ(find_parts(h, "Nail[2]"), (std::vector<int>{4}));
  EXPECT_EQ(find_parts(h, "nail [1]"), (std::vector<int>{2}));
  EXPECT_TRUE(find_parts(h, "Nail[3]").empty());
  EXPECT_TRUE(find_parts(h, "Nail[0]").empty());
  EXPECT_TRUE(find_parts(h, "Nail[x]").empty());
  EXPECT_EQ(find_parts(h, "hand/thumb/nail"), (std::vector<int>{4}));
  EXPECT_EQ(find_parts(h, "Hand / Index finger / Nail"), (std::vector<int>{2}));
  EXPECT_EQ(find_parts(h, "Hand"), (std::vector<int>{0}));
  EXPECT_EQ(find_parts(h, "#3"), (std::vector<int>{3}));
  EXPECT_EQ(find_parts(h, " #0 "), (std::vector<int>{0}));
  EXPECT_TRUE(find_parts(h, "#6").empty());
  EXPECT_TRUE(find_parts(h, "#-1").empty());
  EXPECT_EQ(find_parts(h, "odd[2]"), (std::vector<int>{5}));  // the literal tag wins
  EXPECT_EQ(find_parts(h, "odd[2][1]"), (std::vector<int>{5}));
  EXPECT_TRUE(find_parts(h, "Pinky").empty());
  EXPECT_TRUE(find_parts(h, "").empty());
  EXPECT_TRUE(find_parts(h, "   ").empty());

  // A tag with a slash in it is found as written, and as the voice grammar refers to it.
  const PartHierarchy slash =
      build_part_hierarchy({ann("Body", range(0, 12)), ann("Left / foot", {0, 1})}, m, "box", "box.triant");
  EXPECT_EQ(find_parts(slash, "Left / foot"), (std::vector<int>{1}));
  EXPECT_EQ(find_parts(slash, "left/foot"), (std::vector<int>{1}));
  EXPECT_EQ(find_parts(slash, slash.parts[1].tag), (std::vector<int>{1}));
}

// --- The authors' models ---------------------------------------------------------------------

TEST(PartsSeed, HandHierarchy) {
  SEMCAGE_REQUIRE_SEED();
  const Mesh m = read_seed_obj("hand.obj");
  ASSERT_EQ(m.num_faces(), 20686);
  const AnnotationFile file = io::read_annotations(test::seed_path("hand.triant"));
  ASSERT_EQ(file.annotations.size(), 13u);
  const TriangleOrderGuess g = guess_triangle_order(file.annotations, m);
  EXPECT_EQ(g.order, TriangleOrder::Forward);
  const PartHierarchy h = build_part_hierarchy(file.annotations, m, "hand", "hand.triant");
  EXPECT_TRUE(h.notes.empty()) << h.notes.front();
  ASSERT_EQ(h.parts.size(), 13u);
  EXPECT_EQ(h.parts[0].tag, "Hand");
  EXPECT_EQ(h.parts[0].annotation, 0);
  EXPECT_EQ(h.parts[0].triangles.size(), 20686u);
  EXPECT_EQ(h.parts[0].vertices.size(), 10345u);
  EXPECT_EQ(h.max_level(), 2);
  const std::vector<int> level1 = h.parts_at_level(1);
  ASSERT_EQ(level1.size(), 7u);
  std::vector<std::string> tags;
  for (int p : level1) tags.push_back(h.parts[p].tag);
  EXPECT_EQ(tags, (std::vector<std::string>{"Little finger", "Ring finger", "Medium finger", "Index finger", "Thumb",
                                            "Wrist", "Palm"}));
  EXPECT_EQ(h.parts_at_level(2), (std::vector<int>{8, 9, 10, 11, 12}));
  const std::map<int, std::string> nail_parent = {
      {8, "Index finger"}, {9, "Medium finger"}, {10, "Ring finger"}, {11, "Little finger"}, {12, "Thumb"}};
  for (const auto& [p, finger] : nail_parent) {
    EXPECT_EQ(h.parts[p].tag, "Nail");
    EXPECT_EQ(h.parts[h.parts[p].parent].tag, finger) << "part " << p;
    EXPECT_EQ(h.parts[p].path, "Hand/" + finger + "/Nail");
  }
  EXPECT_EQ(find_parts(h, "hand/index finger/nail"), (std::vector<int>{8}));
  EXPECT_EQ(find_parts(h, "Nail").size(), 5u);
  // Thumb and Palm overlap; both stay children of the hand.
  std::vector<int> shared;
  std::set_intersection(h.parts[5].triangles.begin(), h.parts[5].triangles.end(), h.parts[7].triangles.begin(),
                        h.parts[7].triangles.end(), std::back_inserter(shared));
  EXPECT_EQ(shared.size(), 884u);
}

TEST(PartsSeed, HandLegacyIsReversedAndMatchesHand) {
  SEMCAGE_REQUIRE_SEED();
  const Mesh m = read_seed_obj("hand.obj");
  AnnotationFile legacy = io::read_annotations(test::seed_path("hand_flat_legacy.triant"));
  ASSERT_EQ(legacy.annotations.size(), 7u);
  const TriangleOrderGuess g = guess_triangle_order(legacy.annotations, m);
  EXPECT_EQ(g.order, TriangleOrder::Reversed);
  EXPECT_GT(g.reversed_coherence, 0.999);
  EXPECT_LT(g.forward_coherence, 0.9);
  apply_triangle_order(legacy.annotations, g.order, m.num_faces());
  legacy.order = g.order;
  const PartHierarchy h = build_part_hierarchy(legacy.annotations, m, "hand", "legacy.triant");
  EXPECT_EQ(h.parts[0].tag, "hand");
  EXPECT_EQ(h.parts[0].annotation, -1);
  EXPECT_TRUE(has_note(h, "created root part 'hand'"));
  EXPECT_EQ(h.max_level(), 1);
  ASSERT_EQ(h.parts_at_level(1).size(), 7u);

  const AnnotationFile full = io::read_annotations(test::seed_path("hand.triant"));
  const PartHierarchy hf = build_part_hierarchy(full.annotations, m, "hand", "hand.triant");
  for (int k = 1; k <= 7; ++k) {
    EXPECT_EQ(h.parts[k].tag, hf.parts[k].tag);
    EXPECT_EQ(h.parts[k].triangles, hf.parts[k].triangles) << h.parts[k].tag;
    EXPECT_EQ(h.parts[k].path, "hand/" + hf.parts[k].tag);
  }
}

TEST(PartsSeed, TeapotFlowers) {
  SEMCAGE_REQUIRE_SEED();
  const Mesh m = read_seed_obj("teapot.obj");
  const AnnotationFile file = io::read_annotations(test::seed_path("teapot.triant"));
  EXPECT_EQ(guess_triangle_order(file.annotations, m).order, TriangleOrder::Forward);
  const PartHierarchy h = build_part_hierarchy(file.annotations, m, "teapot", "teapot.triant");
  EXPECT_EQ(h.parts[0].tag, "Teapot");
  const std::vector<int> flowers = find_parts(h, "Flower");
  ASSERT_EQ(flowers.size(), 5u);
  for (int p : flowers) {
    EXPECT_EQ(h.parts[h.parts[p].parent].tag, "Body");
    EXPECT_EQ(h.parts[p].path, "Teapot/Body/Flower");
    EXPECT_EQ(h.parts[p].level, 2);
  }
  EXPECT_EQ(find_parts(h, "flower[2]"), (std::vector<int>{flowers[1]}));
  EXPECT_EQ(find_parts(h, "teapot/body/flower[5]"), (std::vector<int>{flowers[4]}));
}

TEST(PartsSeed, BobHierarchy) {
  SEMCAGE_REQUIRE_SEED();
  const Mesh m = read_seed_obj("bob.obj");
  const AnnotationFile file = io::read_annotations(test::seed_path("bob.triant"));
  const PartHierarchy h = build_part_hierarchy(file.annotations, m, "bob", "bob.triant");
  EXPECT_EQ(h.parts[0].tag, "Duck lifebuoy");
  EXPECT_EQ(h.max_level(), 2);
  auto parent_of = [&](const std::string& tag) {
    const std::vector<int> p = find_parts(h, tag);
    return p.size() == 1 ? h.parts[h.parts[p[0]].parent].tag : "<" + tag + " not unique>";
  };
  EXPECT_EQ(parent_of("Beak"), "Head");
  EXPECT_EQ(parent_of("Neck"), "Body");
  EXPECT_EQ(parent_of("Tail"), "Duck lifebuoy");
}

// Containment alone (ids and fathers dropped) rebuilds the authors' trees on all three models.
TEST(PartsSeed, ContainmentReproducesFatherLinks) {
  SEMCAGE_REQUIRE_SEED();
  for (const char* model : {"hand", "bob", "teapot"}) {
    const Mesh m = read_seed_obj(std::string(model) + ".obj");
    const AnnotationFile file = io::read_annotations(test::seed_path(std::string(model) + ".triant"));
    std::vector<Annotation> bare = file.annotations;
    for (Annotation& a : bare) a.id.reset(), a.father.reset(), a.level.reset();
    const PartHierarchy linked = build_part_hierarchy(file.annotations, m, model, "x");
    const PartHierarchy contained = build_part_hierarchy(bare, m, model, "x");
    ASSERT_EQ(linked.parts.size(), contained.parts.size()) << model;
    for (std::size_t p = 0; p < linked.parts.size(); ++p) {
      EXPECT_EQ(linked.parts[p].parent, contained.parts[p].parent) << model << " part " << p;
      EXPECT_EQ(linked.parts[p].path, contained.parts[p].path) << model << " part " << p;
    }
  }
}

}  // namespace semcage
