// The editor's logic driven directly (editor.h, no window): sessions reopened one after another.
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "editor.h"
#include "semcage/io/project.h"
#include "semcage/io/session_file.h"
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
  for (const auto& [path, type] :
       {std::pair{s.green, io::CoordinateType::Green}, {s.mvc, io::CoordinateType::MeanValue}}) {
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

// "Unsaved" follows the state, not the history position: an edit made after an undo lands at the
// saved position and is still unsaved; undo then redo comes back to what was saved.
TEST(EditorSaving, AnEditAfterAnUndoIsUnsavedThoughAtTheSavedPosition) {
  const Sessions s = two_sessions("semcage-editor-unsaved");
  editor::Options o;
  o.autosave_dir = s.dir + "/state";
  o.output = s.dir + "/out.obj";
  editor::Editor e(o);
  ASSERT_TRUE(e.load(s.paths)) << last_error(e);
  EXPECT_FALSE(e.unsaved());
  ASSERT_TRUE(e.run("select part Snout"));
  ASSERT_TRUE(e.run("translate 0 0 0.2"));
  EXPECT_TRUE(e.unsaved());
  ASSERT_TRUE(e.save_output()) << last_error(e);
  EXPECT_FALSE(e.unsaved());
  ASSERT_TRUE(e.run("undo"));
  EXPECT_TRUE(e.unsaved());
  ASSERT_TRUE(e.run("redo"));
  EXPECT_FALSE(e.unsaved()) << "back at the saved state";
  ASSERT_TRUE(e.run("undo"));
  ASSERT_TRUE(e.run("translate 0 0.1 0"));
  EXPECT_EQ(e.session()->history_position(), 1u);  // where the saved edit was
  EXPECT_TRUE(e.unsaved()) << "another edit at the saved position";
  std::filesystem::remove_all(s.dir);
}

// When the session beside the mesh cannot be written, the work is not saved: the history would
// be lost with the autosave at exit.
TEST(EditorSaving, AFailedSessionSaveLeavesTheWorkUnsaved) {
  const Sessions s = two_sessions("semcage-editor-failed-save");
  editor::Options o;
  o.autosave_dir = s.dir + "/state";
  o.output = s.dir + "/out.obj";
  std::filesystem::create_directories(o.output + ".semcage.tmp");  // the session's temporary file cannot be made
  std::filesystem::create_directories(o.output + ".semcage");      // nor can it replace a directory
  editor::Editor e(o);
  ASSERT_TRUE(e.load(s.paths)) << last_error(e);
  ASSERT_TRUE(e.run("select part Snout"));
  ASSERT_TRUE(e.run("translate 0 0 0.2"));
  EXPECT_FALSE(e.save_output());
  EXPECT_TRUE(std::filesystem::exists(o.output)) << "the mesh itself was written";
  EXPECT_TRUE(e.unsaved());
  EXPECT_FALSE(last_error(e).empty());
  std::filesystem::remove_all(s.dir);
}

// A command while the mouse drags (a key, a voice command) ends the drag, keeping the edit so
// far; the rest of the drag does nothing. Before, the drag's next move started from the moved
// cage with the whole offset: the first part counted twice, in two history entries.
TEST(EditorDrag, ACommandDuringADragEndsItKeepingItsEdit) {
  const Sessions s = two_sessions("semcage-editor-drag");
  editor::Options o;
  o.autosave_dir = s.dir + "/state";
  const auto dragged = [&](bool command_halfway) {
    editor::Editor e(o);
    EXPECT_TRUE(e.load(s.paths)) << last_error(e);
    EXPECT_TRUE(e.run("select part Snout"));
    e.begin_drag(editor::Editor::DragKind::Translate, 640, 360, 1280, 720);
    e.update_drag(600, 360);
    if (command_halfway) {
      EXPECT_TRUE(e.run("hide cage"));
      e.update_drag(560, 360);
    }
    e.end_drag();
    return std::make_pair(e.session()->history(), e.session()->deformed_vertices());
  };
  const auto [half, half_V] = dragged(false);
  const auto [interrupted, interrupted_V] = dragged(true);
  ASSERT_EQ(half.size(), 2u);
  ASSERT_EQ(interrupted.size(), 2u) << "one edit: " << interrupted.back().label;
  EXPECT_EQ(interrupted.back().label, half.back().label);
  EXPECT_EQ(interrupted_V, half_V);
  std::filesystem::remove_all(s.dir);
}

// An autosave left by a run that did not close: restored with the coordinates it records; one
// that cannot be restored (other coordinates asked for) is kept aside, not overwritten or
// deleted; one never answered stays for the next run.
TEST(EditorRecovery, AnAutosaveIsRestoredWithItsCoordinatesOrKept) {
  const Sessions s = two_sessions("semcage-editor-recovery");
  editor::Options green;
  green.autosave_dir = s.dir + "/state";
  green.load.coordinates = io::CoordinateType::Green;
  green.coordinates_given = true;
  std::string autosave;
  MatrixX3d edited;
  const auto crash = [&] {  // a run that edits, autosaves and never closes
    editor::Editor e(green);
    ASSERT_TRUE(e.load(s.paths)) << last_error(e);
    ASSERT_TRUE(e.run("select part Snout"));
    ASSERT_TRUE(e.run("translate 0 0 0.2"));
    autosave = e.autosave_path();
    ASSERT_TRUE(e.save_session(autosave));
    edited = e.session()->deformed_vertices();
  };
  editor::Options plain;
  plain.autosave_dir = green.autosave_dir;

  crash();
  {
    editor::Editor e(plain);
    ASSERT_TRUE(e.load(s.paths)) << last_error(e);
    ASSERT_TRUE(e.recovery_available());
    e.close_cleanly();  // the question never answered
  }
  EXPECT_TRUE(std::filesystem::exists(autosave)) << "an unanswered recovery deleted the autosave";
  {
    editor::Editor e(plain);
    ASSERT_TRUE(e.load(s.paths)) << last_error(e);
    ASSERT_TRUE(e.recovery_available());
    ASSERT_TRUE(e.recover()) << last_error(e);
    EXPECT_EQ(e.project()->coordinates, io::CoordinateType::Green);
    EXPECT_EQ(e.session()->history_position(), 1u);
    EXPECT_EQ(e.session()->deformed_vertices(), edited);
    EXPECT_TRUE(e.unsaved()) << "restored, not saved";
    e.close_cleanly();
  }
  EXPECT_FALSE(std::filesystem::exists(autosave))
      << "the restored autosave is this run's own, removed at a clean close";

  crash();
  {
    editor::Options mvc = plain;
    mvc.coordinates_given = true;  // mean value coordinates, asked for
    editor::Editor e(mvc);
    ASSERT_TRUE(e.load(s.paths)) << last_error(e);
    ASSERT_TRUE(e.recovery_available());
    EXPECT_FALSE(e.recover());
    const std::string aside = autosave.substr(0, autosave.size() - 8) + "-unrestored.semcage";
    EXPECT_NE(last_error(e).find(aside), std::string::npos) << last_error(e);
    EXPECT_TRUE(std::filesystem::exists(aside));
    EXPECT_FALSE(e.recovery_available());
    ASSERT_NE(e.project(), nullptr) << "the model stays loaded";
    e.close_cleanly();
    EXPECT_TRUE(std::filesystem::exists(aside));
    EXPECT_EQ(io::read_session(aside).position, 1u);
  }
  std::filesystem::remove_all(s.dir);
}

}  // namespace semcage
