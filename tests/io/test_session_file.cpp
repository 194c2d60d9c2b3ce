#include "io/session_file.h"

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "io/mesh_io.h"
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
  write_session(path, capture_session(a, paths));
  const SessionFile f = read_session(path);
  std::filesystem::remove(path);
  EXPECT_EQ(f.paths.annotations, paths.annotations);

  EditSession b(p.mesh, p.cage, p.weights.W, p.parts);
  restore_session(b, f, path);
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

TEST(SessionFile, BadFilesAreNamed) {
  const std::string path = (std::filesystem::temp_directory_path() / "semcage-bad.semcage").string();
  std::ofstream(path) << "{\"semcage_session\": 1, \"mesh\": 3}";
  try {
    read_session(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": bad session field"), std::string::npos) << e.what();
  }
  std::ofstream(path) << "{nope";
  EXPECT_THROW(read_session(path), InputError);
  std::filesystem::remove(path);
  EXPECT_THROW(read_session(path), InputError);
}

}  // namespace semcage::io
