#include "semcage/io/session_file.h"

#include <filesystem>
#include <fstream>

#include "semcage/core/error.h"
#include "semcage/io/mesh_io.h"
#include "test_support.h"

namespace semcage::io {

TEST(SessionFile, ReopeningGivesBackTheWorkingState) {
  const std::string dir = SEMCAGE_SAMPLE_DIR;
  const ProjectPaths paths{dir + "/critter.off", dir + "/critter_cage.off", dir + "/critter.triant", ""};
  const Project p = load_project(paths);
  EditSession a(p.mesh, p.cage, p.weights.W, p.parts);
  for (const char* c : {"level 2", "threshold 0.1", "threshold 0.3 part Snout", "select part Snout",
                        "translate 0 0 0.2", "scale 1.1 selection", "undo", "select point 3", "hide cage"})
    a.apply(parse_command(c));
  const std::string path = (std::filesystem::temp_directory_path() / "semcage-test.semcage").string();
  write_session(path, capture_session(a, p));
  const SessionFile f = read_session(path);
  std::filesystem::remove(path);
  EXPECT_EQ(f.paths.annotations, paths.annotations);
  EXPECT_EQ(f.coordinates, "mvc");  // computed, no weights file

  EditSession b(p.mesh, p.cage, p.weights.W, p.parts);
  restore_session(b, p, f, path);
  EXPECT_EQ(b.level(), 2);
  EXPECT_EQ(b.thresholds().global, a.thresholds().global);
  EXPECT_EQ(b.thresholds().per_part, a.thresholds().per_part);
  EXPECT_EQ(b.selection(), a.selection());
  EXPECT_EQ(b.cage_positions(), a.cage_positions());
  EXPECT_EQ(b.history_position(), a.history_position());
  ASSERT_EQ(b.history().size(), a.history().size());
  EXPECT_EQ(b.history().back().label, "scale 1.1 selection");
  EXPECT_FALSE(b.view().cage_visible);
  b.apply(parse_command("redo"));  // the undone edit is still there to redo
  a.apply(parse_command("redo"));
  EXPECT_EQ(b.deformed_vertices(), a.deformed_vertices());
}

// The same cage states give another mesh with other coordinates: a session records what it was
// edited with, is refused (saying how to reopen it) on anything else, and says how to load it.
TEST(SessionFile, ASessionIsRestoredOnlyOntoTheCoordinatesItWasEditedWith) {
  const std::string dir = SEMCAGE_SAMPLE_DIR;
  const ProjectPaths paths{dir + "/critter.off", dir + "/critter_cage.off", dir + "/critter.triant", ""};
  LoadOptions green_options;
  green_options.coordinates = CoordinateType::Green;
  const Project green = load_project(paths, green_options), mvc = load_project(paths);
  ASSERT_EQ(green.coordinates, CoordinateType::Green);
  const auto edited = make_session(green);
  for (const char* c : {"select part Snout", "translate 0 0 0.2"}) edited->apply(parse_command(c));
  const std::string path = (std::filesystem::temp_directory_path() / "semcage-test-green.semcage").string();
  write_session(path, capture_session(*edited, green));
  const SessionFile f = read_session(path);
  std::filesystem::remove(path);
  EXPECT_EQ(f.coordinates, "green");
  EXPECT_EQ(session_load_options(f, {}).coordinates, CoordinateType::Green);

  const auto wrong = make_session(mvc);
  try {
    restore_session(*wrong, mvc, f, path);
    FAIL() << "restored a Green session onto mean value coordinates";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(
        what.find(path + ": was edited with Green coordinates, but the model is loaded with mean value coordinates"),
        std::string::npos)
        << what;
    EXPECT_NE(what.find("--coordinates green"), std::string::npos) << what;
  }
  EXPECT_EQ(wrong->history_position(), 0u);  // left as it was
  EXPECT_EQ(wrong->cage_positions(), mvc.cage.V);

  const auto right = make_session(green);
  restore_session(*right, green, f, path);
  EXPECT_EQ(right->deformed_vertices(), edited->deformed_vertices());
  // Green coordinates move this mesh differently from mean value ones: the check is not idle.
  const auto other = make_session(mvc);
  for (const char* c : {"select part Snout", "translate 0 0 0.2"}) other->apply(parse_command(c));
  EXPECT_GT((other->deformed_vertices() - edited->deformed_vertices()).cwiseAbs().maxCoeff(), 1e-3);

  // A session from before coordinates were recorded is restored onto whatever is loaded.
  SessionFile old = f;
  old.coordinates.clear();
  const auto any = make_session(mvc);
  restore_session(*any, mvc, old, path);
  EXPECT_EQ(any->cage_positions(), right->cage_positions());
}

TEST(SessionFile, HarmonicSessionsRecordTheirGrid) {
  SessionFile f;
  f.paths = {"m.off", "c.off", "", ""};
  f.history.push_back({"load", MatrixX3d::Zero(4, 3)});
  f.coordinates = "harmonic";
  f.harmonic_resolution = 48;
  const std::string path = (std::filesystem::temp_directory_path() / "semcage-test-harmonic.semcage").string();
  write_session(path, f);
  const SessionFile g = read_session(path);
  EXPECT_EQ(g.coordinates, "harmonic");
  EXPECT_EQ(g.harmonic_resolution, 48);
  const LoadOptions o = session_load_options(g, {});
  EXPECT_EQ(o.coordinates, CoordinateType::Harmonic);
  EXPECT_EQ(o.harmonic_resolution, 48);
  std::filesystem::remove(path);
}

// What a command line gives wins; what it leaves out comes from the session: the inputs as a
// whole (not a mix of the two), the coordinates with their grid, and the storage stays the
// command line's either way.
TEST(SessionFile, AReopenedSessionFillsInWhatTheCommandLineLeftOut) {
  SessionFile f;
  f.paths = {"s.off", "s_cage.off", "s.triant", ""};
  f.coordinates = "harmonic";
  f.harmonic_resolution = 40;
  LoadOptions given;
  given.storage = WeightStorage::Float;

  ProjectPaths paths;
  LoadOptions options = given;
  adopt_session(f, paths, options, false);
  EXPECT_EQ(paths.mesh, "s.off");
  EXPECT_EQ(paths.annotations, "s.triant");
  EXPECT_EQ(options.coordinates, CoordinateType::Harmonic);
  EXPECT_EQ(options.harmonic_resolution, 40);
  EXPECT_EQ(options.storage, WeightStorage::Float);

  paths = {"m.obj", "c.obj", "", ""};
  options = given;
  options.coordinates = CoordinateType::Green;
  adopt_session(f, paths, options, true);
  EXPECT_EQ(paths.mesh, "m.obj");
  EXPECT_EQ(paths.annotations, "");  // the given inputs are not mixed with the session's
  EXPECT_EQ(options.coordinates, CoordinateType::Green);
  EXPECT_EQ(options.harmonic_resolution, given.harmonic_resolution);

  // A session that records no coordinates (a weights file, or an old session) leaves them.
  SessionFile unrecorded = f;
  unrecorded.coordinates.clear();
  options = given;
  adopt_session(unrecorded, paths, options, false);
  EXPECT_EQ(options.coordinates, given.coordinates);
}

TEST(SessionFile, BadFilesAreNamed) {
  const std::string path = (std::filesystem::temp_directory_path() / "semcage-bad.semcage").string();
  std::ofstream(path) << "{\"semcage_session\": 1, \"mesh\": 3}";
  try {
    read_session(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": bad session field"), std::string::npos) << e.what();
  }
  const std::string good =
      "{\"semcage_session\": 1, \"mesh\": \"m\", \"cage\": \"c\", \"level\": 0, \"threshold\": 0.5, "
      "\"position\": 0, \"view\": {}, \"history\": []";
  std::ofstream(path) << good << ", \"coordinates\": \"bogus\"}";
  try {
    read_session(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": unknown coordinates \"bogus\""), std::string::npos) << e.what();
  }
  std::ofstream(path) << good << ", \"coordinates\": \"harmonic\", \"harmonic_resolution\": 100000000}";
  try {
    read_session(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": harmonic_resolution 100000000 out of range"), std::string::npos)
        << e.what();
  }
  std::ofstream(path) << good << "}";
  EXPECT_EQ(read_session(path).coordinates, "");  // an older session: not recorded
  std::ofstream(path) << "{nope";
  EXPECT_THROW(read_session(path), InputError);
  std::filesystem::remove(path);
  EXPECT_THROW(read_session(path), InputError);
}

}  // namespace semcage::io
