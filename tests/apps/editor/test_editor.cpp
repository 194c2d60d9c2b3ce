// The editor's logic driven directly (editor.h, no window): sessions reopened one after another.
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "editor.h"
#include "io/project.h"
#include "io/session_file.h"
#include "test_support.h"

namespace semcage {
namespace {

struct Sessions {
  std::string dir, green, mvc;
  io::ProjectPaths paths;
};

// Two sessions of the same sample edited the same way, one with Green coordinates, one with mean
// value coordinates.
Sessions two_sessions(const std::string& name) {
  Sessions s;
  s.dir = (std::filesystem::temp_directory_path() / (name + "-" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(s.dir);
  const std::string sample = SEMCAGE_SAMPLE_DIR;
  s.paths = {sample + "/critter.off", sample + "/critter_cage.off", sample + "/critter.triant", ""};
  s.green = s.dir + "/green.semcage";
  s.mvc = s.dir + "/mvc.semcage";
  for (const auto& [path, type] : {std::pair{s.green, io::CoordinateType::Green}, {s.mvc, io::CoordinateType::MeanValue}}) {
    io::LoadOptions o;
    o.coordinates = type;
    const io::Project p = io::load_project(s.paths, o);
    const auto session = io::make_session(p);
    for (const char* c : {"select part Snout", "translate 0 0 0.2"}) session->apply(parse_command(c));
    io::write_session(path, io::capture_session(*session, p));
  }
  return s;
}

std::string last_error(const editor::Editor& e) {
  for (auto it = e.log.rbegin(); it != e.log.rend(); ++it)
    if (it->error) return it->text;
  return "";
}

}  // namespace

// Each reopened session comes back with the coordinates it was edited with, whatever the one
// before it had; a model opened afterwards gets the command line's (mean value) coordinates again.
TEST(EditorSession, SessionsReopenedOneAfterAnotherEachGetTheirOwnCoordinates) {
  const Sessions s = two_sessions("semcage-editor-reopen");
  editor::Options o;
  o.autosave_dir = s.dir + "/state";
  editor::Editor e(o);

  ASSERT_TRUE(e.open_session(s.green)) << last_error(e);
  ASSERT_NE(e.project(), nullptr);
  EXPECT_EQ(e.project()->coordinates, io::CoordinateType::Green);
  EXPECT_EQ(e.session()->history_position(), 1u);
  const MatrixX3d green_edit = e.session()->deformed_vertices();

  ASSERT_TRUE(e.open_session(s.mvc)) << last_error(e);
  EXPECT_EQ(e.project()->coordinates, io::CoordinateType::MeanValue);
  EXPECT_EQ(e.session()->history_position(), 1u);
  // The same cage edit moves the mesh differently under the two coordinates: the check sees
  // which were loaded.
  EXPECT_GT((e.session()->deformed_vertices() - green_edit).cwiseAbs().maxCoeff(), 1e-3);

  ASSERT_TRUE(e.open_session(s.green)) << last_error(e);
  EXPECT_EQ(e.project()->coordinates, io::CoordinateType::Green);
  EXPECT_EQ(e.session()->deformed_vertices(), green_edit);

  ASSERT_TRUE(e.load(s.paths)) << last_error(e);
  EXPECT_EQ(e.project()->coordinates, io::CoordinateType::MeanValue);
  std::filesystem::remove_all(s.dir);
}

// Coordinates chosen on the command line hold for every session: one edited with others is
// refused, saying which, and the model loaded before stays.
TEST(EditorSession, CoordinatesGivenOnTheCommandLineHoldForEverySession) {
  const Sessions s = two_sessions("semcage-editor-given");
  editor::Options o;
  o.autosave_dir = s.dir + "/state";
  o.load.coordinates = io::CoordinateType::Green;
  o.coordinates_given = true;
  editor::Editor e(o);

  ASSERT_TRUE(e.open_session(s.green)) << last_error(e);
  EXPECT_EQ(e.project()->coordinates, io::CoordinateType::Green);
  EXPECT_FALSE(e.open_session(s.mvc));
  EXPECT_NE(last_error(e).find(s.mvc + ": was edited with mean value coordinates"), std::string::npos) << last_error(e);
  ASSERT_NE(e.project(), nullptr);
  EXPECT_EQ(e.project()->coordinates, io::CoordinateType::Green);
  std::filesystem::remove_all(s.dir);
}

}  // namespace semcage
