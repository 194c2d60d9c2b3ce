#pragma once
// Command-line options of semcage-editor, shared by the window and headless modes.

#include <optional>
#include <string>
#include <vector>

#include "semcage/io/project.h"
#include "semcage/io/session_file.h"

namespace semcage::editor {

struct Options {
  io::ProjectPaths paths;
  std::string script;  ///< edit script to run after loading
  /// How the command line loads models: coordinates computed when no weights file is given (mvc
  /// unless --coordinates), the harmonic grid, the storage of W. A reopened session's own
  /// coordinates replace them for that session unless `coordinates_given`.
  io::LoadOptions load;
  bool coordinates_given = false;  ///< --coordinates was given
  std::string screenshot;          ///< headless: render to this PNG and exit
  std::string capture;             ///< window: write the window, panels included, to this PNG and close
  double capture_after = 2.0;      ///< seconds after the window opened
  std::string session;             ///< a saved session to reopen
  int width = 1280, height = 720;
  double yaw_deg = 25.0, pitch_deg = 15.0, zoom = 1.0;
  std::optional<int> level;
  int heat_map = -1;         ///< control point whose weights to show, -1 for parts
  double point_size = 0.02;  ///< control point radius, fraction of the mesh diagonal
  bool hide_cage = false, hide_points = false;
  std::string hover_part;            ///< headless: pretend the pointer is over this part
  std::string output;                ///< where Ctrl+S writes the deformed mesh (and a session beside it)
  std::string autosave_dir;          ///< default $XDG_STATE_HOME/semcage or ~/.local/state/semcage
  std::string hands;                 ///< a recorded hand stream to replay (docs/gestures.md)
  std::optional<double> hands_time;  ///< headless: replay the hands up to this time (s); default all
  double hands_speed = 1.0;          ///< replay speed
  bool no_sound = false;             ///< no acknowledgement sound for gestures
  std::string sound_out;             ///< headless: the gestures' acknowledgement sounds as a WAV, on the stream's clock
  bool voice = false;                ///< listen to the microphone (always listening, or push-to-talk)
  bool push_to_talk = false;         ///< voice: heard only while V is held
  std::string voice_wav;             ///< voice from this WAV file instead of the microphone
  std::string voice_adaptation;  ///< the user's enrolment (semcage-voice --enrol); empty: the state directory's, if any
  bool voice_enrol = false;      ///< open the window reading the enrolment sentences
  std::string voice_enrol_wav;   ///< the enrolment reads this recording of the sentences instead of the microphone
  int auto_cage = 0;             ///< no cage given: make one with this many vertices (CGAL builds)
  int msaa = -1;                 ///< window multisampling: samples, or -1 for 4 on a GPU and 0 in software
};

/// Where the editor keeps what it makes (autosaves, generated cages, the voice enrolment).
std::string state_dir(const Options& options);
/// Where the Voice panel's enrolment is written, and found at start-up: state_dir/voice-enrolment.
std::string enrolment_dir(const Options& options);
/// The enrolment voice commands load: --voice-adaptation, else enrolment_dir when it holds one
/// that fits the model; empty for none.
std::string voice_adaptation(const Options& options);

/// Makes a cage of `vertices` vertices for the mesh at `mesh_path` (semcage_cage), writes it as
/// OFF into `dir` and returns its path; `report` gets one line per fact (enclosure, distance,
/// time). Throws InputError for bad input and std::runtime_error when this build has no cages.
std::string generate_cage(const std::string& mesh_path, int vertices, const std::string& dir,
                          std::vector<std::string>* report);

/// Opens the window and runs the editor until it is closed. Returns the exit code.
int run_window(const Options& options);

/// Renders one frame offscreen with EGL (no window, no display) and writes a PNG. Returns the
/// exit code; prints what went wrong.
int run_headless(const Options& options);

}  // namespace semcage::editor
