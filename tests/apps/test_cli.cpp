// End-to-end tests of the `semcage` command line: run the real binary, read what it wrote.
#include <Eigen/Geometry>
#include <array>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <fstream>
#include <limits>
#include <numbers>
#include <nlohmann/json.hpp>

#include "semcage/core/mean_value_coordinates.h"
#include "semcage/io/annotations_io.h"
#include "semcage/core/green_coordinates.h"
#include "semcage/io/mesh_io.h"
#include "test_support.h"

namespace semcage {
namespace {

struct CliRun {
  int status = -1;
  std::string out;  // stdout and stderr together
};

CliRun run(const std::string& args) {
  const std::string cmd = std::string(SEMCAGE_CLI) + " " + args + " 2>&1";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int rc = pclose(p);
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  return r;
}

class TempDir {
public:
  TempDir() {
    path_ = std::filesystem::temp_directory_path() /
            ("semcage-cli-" + std::to_string(::getpid()) + "-" + std::to_string(counter_++));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name, const std::string& content = "") const {
    const std::string p = (path_ / name).string();
    if (!content.empty()) std::ofstream(p) << content;
    return p;
  }

private:
  std::filesystem::path path_;
  static inline int counter_ = 0;
};

std::string seed(const char* f) { return test::seed_path(f); }

}  // namespace

TEST(Cli, HelpListsTheSubcommands) {
  const CliRun r = run("--help");
  EXPECT_EQ(r.status, 0);
  for (const char* sub : {"info", "weights", "parts", "edit", "demo"})
    EXPECT_NE(r.out.find(sub), std::string::npos) << sub;
}

TEST(Cli, EditTheHandIndexFingerEndToEnd) {
  SEMCAGE_REQUIRE_SEED();
  TempDir dir;
  const std::string script = dir.file("edit.script",
                                      "# move and bend the index finger\n"
                                      "select part \"Index finger\"\n"
                                      "translate 0 0.1 0\n"
                                      "rotate 1 0 0  0 1 0\n"
                                      "save " +
                                          dir.file("saved.obj") + "\n");
  const std::string out = dir.file("out.obj"), out_triant = dir.file("out.triant");
  const CliRun r = run("edit " + seed("hand.obj") + " " + seed("hand_cage.obj") + " -a " + seed("hand.triant") +
                       " -s " + script + " -o " + out + " --annotations-out " + out_triant);
  ASSERT_EQ(r.status, 0) << r.out;

  // The test's own expectation: weights, the automatic threshold, the index finger's control
  // points by the paper's definition, and the two edits, all computed here.
  const Mesh mesh = io::read_mesh(seed("hand.obj")), cage = io::read_mesh(seed("hand_cage.obj"));
  const Weights W = mean_value_coordinates(mesh.V, cage);
  double min_max = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < W.cols(); ++j) min_max = std::min(min_max, W.col(j).maxCoeff());
  const AnnotationFile ann = io::read_annotations(seed("hand.triant"));
  const Annotation* index = nullptr;
  for (const auto& a : ann.annotations)
    if (a.tag == "Index finger") index = &a;
  ASSERT_NE(index, nullptr);
  std::vector<int> cps;
  for (Eigen::Index j = 0; j < W.cols(); ++j) {
    bool in = false;
    for (const int t : index->triangles)
      for (int k = 0; k < 3; ++k) in = in || W(mesh.F(t, k), j) >= min_max;
    if (in) cps.push_back(static_cast<int>(j));
  }
  ASSERT_GT(cps.size(), 3u);
  ASSERT_LT(cps.size(), 30u);
  MatrixX3d C = cage.V;
  for (const int j : cps) C(j, 1) += 0.1;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const int j : cps) centre += C.row(j).transpose();
  centre /= static_cast<double>(cps.size());
  const Eigen::Matrix3d R = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (const int j : cps) C.row(j) = (centre + R * (C.row(j).transpose() - centre)).transpose();
  const MatrixX3d expected = W * C;

  const Mesh result = io::read_mesh(out);
  ASSERT_EQ(result.num_vertices(), mesh.num_vertices());
  EXPECT_EQ(result.F, mesh.F);
  const double diag = bounding_box_diagonal(mesh.V);
  EXPECT_LT((result.V - expected).rowwise().norm().maxCoeff(), 1e-9 * diag);
  // The finger moved, the wrist stayed.
  EXPECT_GT((result.V - mesh.V).rowwise().norm().maxCoeff(), 0.05 * diag);
  const Mesh saved = io::read_mesh(dir.file("saved.obj"));
  EXPECT_EQ(saved.V, result.V);

  // Annotations written back with their triangle ids unchanged.
  const AnnotationFile back = io::read_annotations(out_triant);
  ASSERT_EQ(back.annotations.size(), ann.annotations.size());
  for (std::size_t a = 0; a < ann.annotations.size(); ++a) {
    EXPECT_EQ(back.annotations[a].tag, ann.annotations[a].tag);
    EXPECT_EQ(back.annotations[a].triangles, ann.annotations[a].triangles);
  }
}

TEST(Cli, InfoReportsTheBobVerticesOutsideTheCage) {
  SEMCAGE_REQUIRE_SEED();
  const CliRun r = run("info --json " + seed("bob.obj") + " " + seed("bob_cage.obj") + " -a " + seed("bob.triant"));
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["cage"]["ok"].get<bool>());
  const auto outside = j["enclosure"]["outside"].get<std::vector<int>>();
  EXPECT_GT(outside.size(), 0u);
  EXPECT_EQ(j["enclosure"]["vertices_outside"].get<std::size_t>(), outside.size());
  EXPECT_LT(j["weights"]["max_reproduction_error_over_diagonal"].get<double>(), 1e-9);
  // Independent check by ray casting (crossing parity), not by winding numbers.
  const Mesh mesh = io::read_mesh(seed("bob.obj")), cage = io::read_mesh(seed("bob_cage.obj"));
  auto inside = [&](const Eigen::Vector3d& o) {
    const Eigen::Vector3d d = Eigen::Vector3d(0.5377, 0.8313, -0.1411).normalized();
    int crossings = 0;
    for (Eigen::Index f = 0; f < cage.num_faces(); ++f) {
      const Eigen::Vector3d a = cage.V.row(cage.F(f, 0)), b = cage.V.row(cage.F(f, 1)), c = cage.V.row(cage.F(f, 2));
      const Eigen::Vector3d e1 = b - a, e2 = c - a, p = d.cross(e2);
      const double det = e1.dot(p);
      if (std::abs(det) < 1e-14) continue;
      const Eigen::Vector3d t = o - a;
      const double u = t.dot(p) / det, v = d.dot(t.cross(e1)) / det, dist = e2.dot(t.cross(e1)) / det;
      crossings += u >= 0 && v >= 0 && u + v <= 1 && dist > 0;
    }
    return crossings % 2 == 1;
  };
  std::vector<char> is_outside(static_cast<std::size_t>(mesh.num_vertices()), 0);
  for (const int i : outside) is_outside[static_cast<std::size_t>(i)] = 1;
  int disagreements = 0;
  for (Eigen::Index i = 0; i < mesh.num_vertices(); ++i)
    disagreements += inside(mesh.V.row(i).transpose()) == static_cast<bool>(is_outside[static_cast<std::size_t>(i)]);
  EXPECT_EQ(disagreements, 0);
  const CliRun text = run("info " + seed("bob.obj") + " " + seed("bob_cage.obj"));
  EXPECT_NE(text.out.find(std::to_string(outside.size()) + " vertices outside"), std::string::npos) << text.out;
}

TEST(Cli, PartsJsonOfTheHand) {
  SEMCAGE_REQUIRE_SEED();
  const CliRun r = run("parts --json " + seed("hand.obj") + " " + seed("hand_cage.obj") + " -a " + seed("hand.triant"));
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  const auto& parts = j["parts"];
  ASSERT_EQ(parts.size(), 13u);
  int level1 = 0, nails = 0;
  for (const auto& p : parts) {
    level1 += p["level"] == 1;
    nails += p["tag"] == "Nail" && p["level"] == 2;
  }
  EXPECT_EQ(level1, 7);
  EXPECT_EQ(nails, 5);
  EXPECT_EQ(parts[0]["control_points"].size(), 70u);  // automatic threshold: all in the root
}

TEST(Cli, WeightsRoundTripAndStaleRefusal) {
  TempDir dir;
  const std::string m = std::string(SEMCAGE_SAMPLE_DIR) + "/critter.off",
                    c = std::string(SEMCAGE_SAMPLE_DIR) + "/critter_cage.off";
  const std::string w = dir.file("w.scw");
  ASSERT_EQ(run("weights " + m + " " + c + " -o " + w).status, 0);
  const CliRun ok = run("info --json " + m + " " + c + " -w " + w);
  ASSERT_EQ(ok.status, 0) << ok.out;
  EXPECT_FALSE(nlohmann::json::parse(ok.out)["weights"]["computed"].get<bool>());
  // Another cage: the file is refused, with the reason.
  Mesh cage = io::read_mesh(c);
  cage.V *= 1.01;
  const std::string c2 = dir.file("cage2.off");
  io::write_mesh(c2, cage);
  const CliRun stale = run("info " + m + " " + c2 + " -w " + w);
  EXPECT_EQ(stale.status, 2);
  EXPECT_NE(stale.out.find("stale: computed for another rest cage"), std::string::npos) << stale.out;
}

TEST(Cli, SparseWeightsAreStoredSparselyAndEditTheSame) {
  TempDir dir;
  const std::string m = std::string(SEMCAGE_SAMPLE_DIR) + "/critter.off",
                    c = std::string(SEMCAGE_SAMPLE_DIR) + "/critter_cage.off";
  const std::string dense = dir.file("d.scw"), sparse = dir.file("s.scw");
  ASSERT_EQ(run("weights " + m + " " + c + " -o " + dense).status, 0);
  const CliRun made = run("weights " + m + " " + c + " -o " + sparse + " --sparse 0.01");
  ASSERT_EQ(made.status, 0) << made.out;
  EXPECT_NE(made.out.find("reproduction: max |W_s C - W C|"), std::string::npos) << made.out;
  EXPECT_LT(std::filesystem::file_size(sparse), std::filesystem::file_size(dense));
  const CliRun info = run("info --json " + m + " " + c + " -w " + sparse);
  ASSERT_EQ(info.status, 0) << info.out;
  const auto w = nlohmann::json::parse(info.out)["weights"];
  EXPECT_EQ(w["stored"], "sparse");
  EXPECT_LT(w["kept"].get<std::size_t>(), w["rows"].get<std::size_t>() * w["cols"].get<std::size_t>());
  EXPECT_LT(w["max_row_sum_error"].get<double>(), 1e-12);  // rows renormalised
  // The same edit with both: the meshes differ by at most what sparsifying moved the rest mesh.
  const std::string script = dir.file("e.script", "level 0\nselect all\ntranslate 0.1 0 0\n");
  const std::string a = dir.file("a.obj"), b = dir.file("b.obj");
  ASSERT_EQ(run("edit " + m + " " + c + " -w " + dense + " -s " + script + " -o " + a).status, 0);
  ASSERT_EQ(run("edit " + m + " " + c + " -w " + sparse + " -s " + script + " -o " + b).status, 0);
  const Mesh ma = io::read_mesh(a), mb = io::read_mesh(b), rest = io::read_mesh(m);
  const double moved = (ma.V - rest.V).rowwise().norm().maxCoeff();
  EXPECT_NEAR(moved, 0.1, 1e-6);  // every control point moved: the mesh translates rigidly
  EXPECT_LT((ma.V - mb.V).rowwise().norm().maxCoeff(),
            w["max_reproduction_error_over_diagonal"].get<double>() * bounding_box_diagonal(rest.V) + 1e-9);
}

TEST(Cli, FloatAndSparseStorageChosenOnTheCommandLine) {
  TempDir dir;
  const std::string m = std::string(SEMCAGE_SAMPLE_DIR) + "/critter.off",
                    c = std::string(SEMCAGE_SAMPLE_DIR) + "/critter_cage.off";
  const std::string dense = dir.file("d.scw"), single = dir.file("f.scw");
  ASSERT_EQ(run("weights " + m + " " + c + " -o " + dense).status, 0);
  const CliRun made = run("weights " + m + " " + c + " -o " + single + " --storage float");
  ASSERT_EQ(made.status, 0) << made.out;
  EXPECT_NE(made.out.find(", float)"), std::string::npos) << made.out;
  // The same header, then 4 bytes a weight instead of 8.
  const Mesh mesh = io::read_mesh(m), cage = io::read_mesh(c);
  const std::size_t weights = std::size_t(mesh.num_vertices() * cage.num_vertices());
  EXPECT_EQ(std::filesystem::file_size(dense) - std::filesystem::file_size(single), weights * 4);
  const CliRun info = run("info --json " + m + " " + c + " -w " + single);
  ASSERT_EQ(info.status, 0) << info.out;
  const auto w = nlohmann::json::parse(info.out)["weights"];
  EXPECT_EQ(w["stored"], "float");
  EXPECT_EQ(w["bytes"].get<std::size_t>(), weights * 4);
  EXPECT_LT(w["max_row_sum_error"].get<double>(), 1e-6);
  // Sparse in memory, from the dense file: edits like the dense weights, to what sparsifying moved.
  const CliRun sparse = run("info --json " + m + " " + c + " -w " + dense + " --storage sparse --epsilon 0.01");
  ASSERT_EQ(sparse.status, 0) << sparse.out;
  EXPECT_EQ(nlohmann::json::parse(sparse.out)["weights"]["stored"], "sparse");
  const std::string script = dir.file("e.script", "level 0\nselect all\ntranslate 0.1 0 0\n");
  const std::string a = dir.file("a.obj"), b = dir.file("b.obj");
  ASSERT_EQ(run("edit " + m + " " + c + " -w " + single + " -s " + script + " -o " + a).status, 0);
  ASSERT_EQ(run("edit " + m + " " + c + " --storage sparse --epsilon 0.01 -s " + script + " -o " + b).status, 0);
  const Mesh ma = io::read_mesh(a), mb = io::read_mesh(b);
  EXPECT_NEAR((ma.V - mesh.V).rowwise().norm().maxCoeff(), 0.1, 1e-5);
  // Every control point moved by t: the sparse mesh is its rest (W_s C, off by the reproduction
  // error) moved by t.
  const double repro =
      nlohmann::json::parse(sparse.out)["weights"]["max_reproduction_error_over_diagonal"].get<double>();
  EXPECT_GT(repro, 1e-6);
  MatrixX3d moved = mb.V;
  moved.col(0).array() -= 0.1;
  EXPECT_LT((moved - mesh.V).rowwise().norm().maxCoeff(), repro * bounding_box_diagonal(mesh.V) * 1.0001 + 1e-9);
  const CliRun bad = run("info " + m + " " + c + " --storage half");  // a bad value is named
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("half not in {double,float,sparse}"), std::string::npos) << bad.out;
}

TEST(Cli, GreenCoordinatesEditAndSaveWithTheirFaceWeights) {
  TempDir dir;
  const std::string d = SEMCAGE_SAMPLE_DIR, m = d + "/critter.off", c = d + "/critter_cage.off",
                    a = d + "/critter.triant";
  const std::string script = dir.file("e.script", "level 2\nselect part Snout\ntranslate 0 0.2 0.3\n");
  const std::string out = dir.file("out.obj"), cage_out = dir.file("cage.off"), w = dir.file("g.scw");
  const CliRun r = run("edit " + m + " " + c + " -a " + a + " --coordinates green -s " + script + " -o " + out +
                       " --cage-out " + cage_out);
  ASSERT_EQ(r.status, 0) << r.out;
  // The mesh is the Green deformation of the edited cage, computed here from the library.
  const Mesh rest = io::read_mesh(m), cage = io::read_mesh(c), edited_cage = io::read_mesh(cage_out);
  const MatrixX3d want = green_deform(green_coordinates(rest.V, cage), cage, edited_cage.V);
  EXPECT_LT((io::read_mesh(out).V - want).rowwise().norm().maxCoeff(), 1e-6);  // OBJ text precision
  // Saved, they load back as Green coordinates and make the same edit.
  ASSERT_EQ(run("weights " + m + " " + c + " --coordinates green -o " + w).status, 0);
  const CliRun info = run("info --json " + m + " " + c + " -w " + w);
  ASSERT_EQ(info.status, 0) << info.out;
  EXPECT_EQ(nlohmann::json::parse(info.out)["weights"]["name"], "Green Coordinates");
  const std::string out2 = dir.file("out2.obj");
  ASSERT_EQ(run("edit " + m + " " + c + " -a " + a + " -w " + w + " -s " + script + " -o " + out2).status, 0);
  EXPECT_LT((io::read_mesh(out2).V - io::read_mesh(out).V).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NE(run("weights " + m + " " + c + " --coordinates green -o " + dir.file("g.coord")).out.find("use .scw"),
            std::string::npos);
}

TEST(Cli, HarmonicCoordinatesAreNonNegativeAndSumToOne) {
  TempDir dir;
  const std::string d = SEMCAGE_SAMPLE_DIR, m = d + "/critter.off", c = d + "/critter_cage.off";
  const std::string w = dir.file("h.scw");
  const CliRun made = run("weights " + m + " " + c + " --coordinates harmonic --grid 24 -o " + w);
  ASSERT_EQ(made.status, 0) << made.out;
  const CliRun info = run("info --json " + m + " " + c + " -w " + w);
  ASSERT_EQ(info.status, 0) << info.out;
  const auto j = nlohmann::json::parse(info.out)["weights"];
  EXPECT_EQ(j["name"], "Harmonic Coordinates");
  EXPECT_GE(j["min"].get<double>(), -1e-9);
  EXPECT_LT(j["max_row_sum_error"].get<double>(), 1e-6);
  EXPECT_LT(j["max_reproduction_error_over_diagonal"].get<double>(), 0.1);  // a 24-cell grid
}

TEST(Cli, GreenAndHarmonicCoordinatesRefuseAnOpenCage) {
  TempDir dir;
  const std::string d = SEMCAGE_SAMPLE_DIR, m = d + "/critter.off";
  Mesh cage = io::read_mesh(d + "/critter_cage.off");
  cage.F.conservativeResize(cage.num_faces() - 1, 3);  // a hole of one triangle
  const std::string open = dir.file("open.off");
  io::write_mesh(open, cage);
  for (const std::string type : {"green", "harmonic"}) {
    const CliRun r = run("info " + m + " " + open + " --coordinates " + type);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(
        r.out.find("coordinates need a closed, manifold, consistently oriented cage: not closed: 3 boundary edge"),
        std::string::npos)
        << r.out;
  }
  const CliRun mvc = run("info " + m + " " + open);  // mean value coordinates go on, with the defect noted
  EXPECT_EQ(mvc.status, 0) << mvc.out;
  EXPECT_NE(mvc.out.find("HAS DEFECTS"), std::string::npos) << mvc.out;
}

TEST(Cli, BadScriptLineKeepsTheEditsBeforeIt) {
  TempDir dir;
  const std::string m = std::string(SEMCAGE_SAMPLE_DIR) + "/critter.off",
                    c = std::string(SEMCAGE_SAMPLE_DIR) + "/critter_cage.off",
                    a = std::string(SEMCAGE_SAMPLE_DIR) + "/critter.triant";
  const std::string script =
      dir.file("s.script", "select part Snout\ntranslate 0 0 0.2\nselect part Tail\ntranslate 1 0 0\n");
  const std::string out = dir.file("out.obj");
  const CliRun r = run("edit " + m + " " + c + " -a " + a + " -s " + script + " -o " + out);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("s.script:3: no part 'Tail'; parts are:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Critter/Head/Snout"), std::string::npos);
  EXPECT_NE(r.out.find("the 1 edit(s) before it were applied"), std::string::npos);
  const Mesh before = io::read_mesh(m), after = io::read_mesh(out);
  EXPECT_GT((after.V - before.V).cwiseAbs().maxCoeff(), 0.01);  // the snout edit is there

  const std::string ambiguous = dir.file("a.script", "select part Ear\n");
  const CliRun amb = run("edit " + m + " " + c + " -a " + a + " -s " + ambiguous + " -o " + out);
  EXPECT_NE(amb.out.find("a.script:1: part 'Ear' is ambiguous: 2 parts match"), std::string::npos) << amb.out;
}

// A save that cannot be written is a bad line like any other: named, the edits before it kept
// and written to -o (before, the write's error escaped the script, lost them and exited 3).
TEST(Cli, AFailingSaveLineKeepsTheEditsBeforeIt) {
  TempDir dir;
  const std::string m = std::string(SEMCAGE_SAMPLE_DIR) + "/critter.off",
                    c = std::string(SEMCAGE_SAMPLE_DIR) + "/critter_cage.off",
                    a = std::string(SEMCAGE_SAMPLE_DIR) + "/critter.triant";
  const std::string script =
      dir.file("s.script", "select part Snout\ntranslate 0 0 0.2\nsave " + dir.file("no/such/dir/x.obj") + "\n");
  const std::string out = dir.file("out.obj");
  const CliRun r = run("edit " + m + " " + c + " -a " + a + " -s " + script + " -o " + out);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("s.script:3: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no/such/dir/x.obj"), std::string::npos) << r.out;
  ASSERT_TRUE(std::filesystem::exists(out)) << r.out;
  EXPECT_GT((io::read_mesh(out).V - io::read_mesh(m).V).cwiseAbs().maxCoeff(), 0.01);
}

// No output replaces an input (under another name too): the rest shape, the binding and every
// session saved of them would be gone.
TEST(Cli, NoOutputReplacesAnInput) {
  TempDir dir;
  const std::string sample = SEMCAGE_SAMPLE_DIR;
  const std::string m = dir.file("m.off"), c = dir.file("c.off"), a = dir.file("a.triant");
  std::filesystem::copy_file(sample + "/critter.off", m);
  std::filesystem::copy_file(sample + "/critter_cage.off", c);
  std::filesystem::copy_file(sample + "/critter.triant", a);
  std::filesystem::create_symlink(m, dir.file("link.off"));
  const std::string script = dir.file("s.script", "select part Snout\ntranslate 0 0 0.2\n");
  const auto bytes = [](const std::string& path) {
    std::stringstream b;
    b << std::ifstream(path, std::ios::binary).rdbuf();
    return b.str();
  };
  const std::string mesh_before = bytes(m), cage_before = bytes(c);
  for (const std::string& args : {"-o " + m, "-o " + dir.file("link.off"),
                                  "-o " + dir.file("out.obj") + " --cage-out " + c, "-o " + dir.file(".") + "/m.off"}) {
    const CliRun r = run("edit " + m + " " + c + " -a " + a + " -s " + script + " " + args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.out;
    EXPECT_NE(r.out.find("(an input): writing there would replace it"), std::string::npos) << args << ": " << r.out;
  }
  // A script's own save line is refused the same way, with its line.
  const std::string saving = dir.file("save.script", "select part Snout\ntranslate 0 0 0.2\nsave " + m + "\n");
  const CliRun r = run("edit " + m + " " + c + " -a " + a + " -s " + saving + " -o " + dir.file("out.obj"));
  EXPECT_NE(r.out.find("save.script:3: " + m + " is the project's mesh (an input)"), std::string::npos) << r.out;
  const CliRun w = run("weights " + m + " " + c + " -w " + dir.file("w.scw") + " -o " + dir.file("w.scw"));
  EXPECT_NE(w.status, 0);  // (no such weights file yet: refused by the option check)
  ASSERT_EQ(run("weights " + m + " " + c + " -o " + dir.file("w.scw")).status, 0);
  const std::string weights_before = bytes(dir.file("w.scw"));
  const CliRun same = run("weights " + m + " " + c + " -w " + dir.file("w.scw") + " -o " + dir.file("w.scw"));
  EXPECT_EQ(same.status, 2) << same.out;
  EXPECT_EQ(bytes(dir.file("w.scw")), weights_before);
  EXPECT_EQ(bytes(m), mesh_before);
  EXPECT_EQ(bytes(c), cage_before);
}

// Options that cannot act are refused rather than silently ignored.
TEST(Cli, OptionsThatWouldBeIgnoredAreRefused) {
  TempDir dir;
  const std::string m = std::string(SEMCAGE_SAMPLE_DIR) + "/critter.off",
                    c = std::string(SEMCAGE_SAMPLE_DIR) + "/critter_cage.off";
  ASSERT_EQ(run("weights " + m + " " + c + " -o " + dir.file("mvc.scw")).status, 0);
  // Weights from a file with --coordinates asked for: before, a byte-for-byte copy of the file.
  const CliRun green =
      run("weights " + m + " " + c + " -w " + dir.file("mvc.scw") + " --coordinates green -o " + dir.file("g.scw"));
  EXPECT_EQ(green.status, 2) << green.out;
  EXPECT_NE(green.out.find("--coordinates and --grid compute them instead"), std::string::npos) << green.out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("g.scw")));
  // The same with --grid alone (it asks for harmonic coordinates' resolution).
  const CliRun grid =
      run("weights " + m + " " + c + " -w " + dir.file("mvc.scw") + " --grid 24 -o " + dir.file("h.scw"));
  EXPECT_EQ(grid.status, 2) << grid.out;
  EXPECT_NE(grid.out.find("--coordinates and --grid compute them instead"), std::string::npos) << grid.out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("h.scw")));
  // A replay without a model, asked for a mesh and a script: before, nothing written and 0.
  ASSERT_EQ(run("gestures demo -o " + dir.file("demo.hands")).status, 0);
  const CliRun replay =
      run("gestures replay " + dir.file("demo.hands") + " -o " + dir.file("r.obj") + " -s " + dir.file("r.script"));
  EXPECT_EQ(replay.status, 2) << replay.out;
  EXPECT_NE(replay.out.find("need a mesh and a cage"), std::string::npos) << replay.out;
}

// Weights whose rows do not sum to 1 are no coordinates of this mesh in this cage: loaded (the
// user decides) but said, naming the vertex; the computed ones say nothing.
TEST(Cli, WeightsWhoseRowsDoNotSumToOneAreNoted) {
  TempDir dir;
  const std::string m = std::string(SEMCAGE_SAMPLE_DIR) + "/critter.off",
                    c = std::string(SEMCAGE_SAMPLE_DIR) + "/critter_cage.off";
  const std::string good = dir.file("good.coord");
  ASSERT_EQ(run("weights " + m + " " + c + " -o " + good).status, 0);
  const CliRun fine = run("info " + m + " " + c + " -w " + good);
  EXPECT_EQ(fine.out.find("rows do not sum to 1"), std::string::npos) << fine.out;
  std::ifstream in(good);
  std::string name, line;
  std::getline(in, name);
  int rows = 0, cols = 0;
  in >> rows >> cols;
  std::string zeros = name + "\n" + std::to_string(rows) + " " + std::to_string(cols) + "\n";
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) zeros += j ? " 0" : "0";
    zeros += "\n";
  }
  const CliRun bad = run("info " + m + " " + c + " -w " + dir.file("zeros.coord", zeros));
  EXPECT_NE(bad.out.find("zeros.coord: rows do not sum to 1 (vertex 0: 0.000000)"), std::string::npos) << bad.out;
}

TEST(Cli, BadInputFilesAreNamed) {
  TempDir dir;
  const std::string c = std::string(SEMCAGE_SAMPLE_DIR) + "/critter_cage.off";
  const std::string bad = dir.file("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  const CliRun r = run("info " + bad + " " + c);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("bad.obj:4:"), std::string::npos) << r.out;
  const CliRun missing = run("info " + dir.file("nope.obj") + " " + c);
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.out.find("nope.obj"), std::string::npos) << missing.out;
}

TEST(Cli, DemoRunsOnTheBundledSample) {
  TempDir dir;
  const std::string out = dir.file("demo");
  const CliRun r = run("demo -o " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const Mesh rest = io::read_mesh(std::string(SEMCAGE_SAMPLE_DIR) + "/critter.off");
  const Mesh edited = io::read_mesh(out + "/critter_edited.obj");
  EXPECT_EQ(edited.F, rest.F);
  EXPECT_GT((edited.V - rest.V).cwiseAbs().maxCoeff(), 0.1);
  EXPECT_TRUE(std::filesystem::exists(out + "/critter_edited.triant"));
  // The textured twin, edited the same: valid glTF, the same shape (to float precision), its
  // texture and texture coordinates kept, the parts in its extras.
  const std::string glb = out + "/critter_edited.glb";
  EXPECT_EQ(std::system(("node " SEMCAGE_GLTF_VALIDATOR " " + glb + " > /dev/null").c_str()), 0);
  io::MeshSource source;
  const Mesh textured = io::read_mesh(glb, nullptr, &source);
  EXPECT_EQ(textured.F, rest.F);
  EXPECT_LT((textured.V - edited.V).cwiseAbs().maxCoeff(), 1e-5);
  ASSERT_TRUE(source.parts);
  EXPECT_EQ(source.parts->annotations.size(), 8u);
  std::ifstream in(glb, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(bytes.find("\x89PNG"), std::string::npos) << "the texture is in the file";
  EXPECT_NE(bytes.find("TEXCOORD_0"), std::string::npos);
}

}  // namespace semcage

namespace semcage {

// A textured asset made by others (assimp-testmodels' spider: 302 texture coordinates, 747
// normals, materials in spider.mtl, groups, smoothing groups), edited through the command line:
// the saved OBJ has every line but the positions and normals as it was, and its positions are
// those of the edited mesh.
TEST(Cli, AnEditedTexturedObjKeepsItsTextureCoordinatesMaterialsAndGroups) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  const std::string spider = test::kAssimpModels + "/OBJ/spider.obj";
  TempDir dir;
  // A box cage around the spider, 10 % larger than its bounding box.
  const Mesh mesh = io::read_mesh(spider);
  const Eigen::Vector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
  const Eigen::Vector3d c = 0.5 * (lo + hi), h = 0.55 * (hi - lo);
  Mesh cage;
  cage.V.resize(8, 3);
  for (int k = 0; k < 8; ++k)
    cage.V.row(k) << c.x() + (k & 1 ? h.x() : -h.x()), c.y() + (k & 2 ? h.y() : -h.y()),
        c.z() + (k & 4 ? h.z() : -h.z());
  cage.F.resize(12, 3);
  cage.F << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
  io::write_mesh(dir.file("cage.off"), cage);
  const std::string out = dir.file("out.obj");
  const CliRun r = run("edit " + spider + " " + dir.file("cage.off") + " -s " +
                       dir.file("e.script", "select point 7\ntranslate 0 5 0\n") + " -o " + out);
  ASSERT_EQ(r.status, 0) << r.out;

  auto lines_but_positions = [](const std::string& path, std::size_t* positions) {
    std::ifstream in(path);
    std::vector<std::string> kept;
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("v ", 0) == 0 || line.rfind("vn ", 0) == 0)
        ++*positions;
      else
        kept.push_back(line);
    }
    return kept;
  };
  std::size_t before = 0, after = 0;
  const std::vector<std::string> original = lines_but_positions(spider, &before),
                                 saved = lines_but_positions(out, &after);
  EXPECT_EQ(saved, original);
  EXPECT_EQ(after, before);
  EXPECT_GT(std::count(saved.begin(), saved.end(), std::string("mtllib spider.mtl")), 0);

  // The positions are the edit's: the same as the plain mesh the CLI writes as OFF.
  ASSERT_EQ(
      run("edit " + spider + " " + dir.file("cage.off") + " -s " + dir.file("e.script") + " -o " + dir.file("out.off"))
          .status,
      0);
  const Mesh saved_mesh = io::read_mesh(out), plain = io::read_mesh(dir.file("out.off"));
  EXPECT_EQ(saved_mesh.V, plain.V);
  EXPECT_EQ(saved_mesh.F, mesh.F);
  EXPECT_GT((saved_mesh.V - mesh.V).norm(), 1.0) << "the edit moved the spider";
}

// A glTF asset edited from the command line with parts from a .triant: the deformed asset, the
// edit as a morph target and the asset with its cage all pass the Khronos validator, and the
// parts come back from the written file's extras without the .triant.
TEST(Cli, AGltfAssetIsEditedAndSavedWithItsParts) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  const std::string box = test::kAssimpModels + "/glTF2/BoxTextured-glTF/BoxTextured.gltf";
  TempDir dir;
  const Mesh mesh = io::read_mesh(box);
  Mesh cage = test::box(-1.0, 1.0);
  cage.V *= 1.5 * mesh.V.cwiseAbs().maxCoeff();
  io::write_mesh(dir.file("cage.off"), cage);
  const std::string triant = dir.file(
      "box.triant", R"({"annotations":[{"id":0,"father":-1,"tag":"Box","triangles":[0,1,2,3,4,5,6,7,8,9,10,11]},)"
                    R"({"id":1,"father":0,"tag":"Top","triangles":[4,5]}]})");
  const std::string out = dir.file("out.gltf"), morph = dir.file("morph.glb"), with_cage = dir.file("with_cage.glb");
  const std::string script = dir.file("e.script", "select point 7\ntranslate 0 0.3 0\nsave morph " + morph +
                                                      "\nsave mesh and cage " + with_cage + "\n");
  const CliRun r = run("edit " + box + " " + dir.file("cage.off") + " -a " + triant + " -s " + script + " -o " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string validate = "node " SEMCAGE_GLTF_VALIDATOR " " + out + " " + morph + " " + with_cage + " 2>&1";
  EXPECT_EQ(std::system(validate.c_str()), 0) << "the glTF validator found errors";
  const CliRun parts = run("parts --json " + out + " " + dir.file("cage.off"));
  ASSERT_EQ(parts.status, 0) << parts.out;
  const auto j = nlohmann::json::parse(parts.out.substr(parts.out.find('{')));
  ASSERT_EQ(j["parts"].size(), 2u);
  EXPECT_EQ(j["parts"][1]["tag"], "Top");
  const Mesh edited = io::read_mesh(out), rest_again = io::read_mesh(morph), caged = io::read_mesh(with_cage);
  EXPECT_GT((edited.V - mesh.V).norm(), 0.1) << "the edit moved the box";
  EXPECT_LT((rest_again.V - mesh.V).cwiseAbs().maxCoeff(), 1e-6) << "a morph export keeps the rest positions";
  EXPECT_EQ(caged.V, edited.V) << "the cage node is not part of the mesh";
  const CliRun unsupported =
      run("edit " + box + " " + dir.file("cage.off") + " -s " +
          dir.file("m.script", "save morph " + dir.file("m.obj") + "\n") + " -o " + dir.file("m.gltf"));
  EXPECT_NE(unsupported.status, 0);
  EXPECT_NE(unsupported.out.find("needs a glTF file"), std::string::npos) << unsupported.out;
}

}  // namespace semcage
