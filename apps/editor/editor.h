#pragma once
// The desktop editor's state and logic, apart from the window system: one EditSession driven by
// commands (typed, from keys, from mouse gestures), the camera, hover, history of messages,
// sessions and autosave. The window (window.cpp) feeds it input and draws it.

#include <chrono>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "semcage/core/edit_session.h"
#include "semcage/gestures/hand_replay.h"
#include "semcage/io/project.h"
#include "semcage/io/session_file.h"
#include "options.h"
#include "semcage/view/camera.h"

namespace semcage::editor {

struct Message {
  std::string text;
  bool error = false;
};

class Editor {
public:
  explicit Editor(const Options& options);

  /// Loads the inputs with the command line's coordinates and storage (or reports why not: the
  /// editor keeps running with no model).
  bool load(const io::ProjectPaths& paths);
  /// Reopens a saved session: loads its inputs (or `inputs`, when they name a mesh) with the
  /// coordinates it was edited with (unless --coordinates chose others), then its state.
  bool open_session(const std::string& path, const io::ProjectPaths& inputs = {});
  /// Makes a cage of `vertices` vertices around the mesh (CGAL builds; written into the state
  /// directory's cages/) and reloads with it, with the coordinates the model has now: the session
  /// starts afresh.
  bool make_new_cage(int vertices);
  bool loaded() const { return session_ != nullptr; }
  EditSession* session() { return session_.get(); }
  const io::Project* project() const { return project_.get(); }

  /// Runs one command as the user typed or said it; the result or error goes to the log.
  bool run(const std::string& text);
  /// Runs a script file line by line, stopping at the first error.
  bool run_script(const std::string& path);

  /// Pointer over pixel (x, y) of a w x h viewport: updates the hover target.
  void hover(double x, double y, double w, double h);
  /// Drags: begin at a pixel, update with the current pixel; one undoable edit per drag.
  enum class DragKind { Translate, TranslateDepth, Rotate };
  void begin_drag(DragKind kind, double x, double y, double w, double h);
  void update_drag(double x, double y);
  void end_drag();
  bool dragging() const { return drag_.has_value(); }

  /// Edits since the mesh was last saved (or the session reopened): by the state's id, so an
  /// edit made after an undo counts though it lands at the saved history position.
  bool unsaved() const { return loaded() && session_->state_id() != saved_state_; }
  bool save_session(const std::string& path);
  bool save_output();  ///< the deformed mesh to --output, and the session beside it
  void autosave_if_due();
  std::string autosave_path() const { return autosave_path_; }
  /// An autosave of the same inputs from an earlier run that did not close cleanly.
  bool recovery_available() const { return recovery_available_; }
  /// Reopens the autosave, with the coordinates it records (as open_session). When it cannot
  /// be, it is moved aside (named in the log) so this run's autosaves do not overwrite it.
  bool recover();
  void discard_recovery();
  /// Removes this run's autosave; an earlier run's that was neither restored nor discarded stays.
  void close_cleanly();

  /// Replays a recorded hand stream into the session (the model must be loaded; it is bound
  /// again on every load). Its gestures edit the model as in VR, the gaze hovering.
  bool load_hands(const std::string& path);
  gestures::HandReplay* hands() { return hands_.get(); }
  /// Plays dt seconds of the hand stream; true when the session changed.
  bool advance_hands(double dt);
  /// Gestures acknowledged so far (each with the hands' white flash and, in a build with voice
  /// and a sound output, the gesture chime unless --no-sound).
  std::size_t acknowledgements() const { return acknowledgements_; }
  /// --sound-out: the acknowledgements so far as a WAV on the stream's clock.
  bool write_sound_out();

  /// Voice commands (--voice, --push-to-talk, --voice-wav): starts listening, or says why not
  /// (the editor goes on without voice). False when this build has no voice.
  bool start_voice();
  /// Runs the commands heard since the last call; true when any ran.
  bool poll_voice();
  struct VoiceStatus {
    bool available = false;  ///< built with voice and listening
    std::string message;     ///< the source, or why voice is off
    double level_db = -120.0;
    bool listening = false;  ///< an utterance is open
    bool push_to_talk = false;
    std::string last_phrase;
  };
  VoiceStatus voice_status() const;
  void set_push_to_talk(bool held);  ///< the V key
  void set_push_to_talk_mode(bool on);
  /// The enrolment the recogniser loads: --voice-adaptation, else the Voice panel's own
  /// (enrolment_dir) when there is a valid one; empty for none. Checked once, and again after
  /// an enrolment (the panel asks every frame).
  const std::string& voice_adaptation() const;

  /// Enrolment (the Voice panel): voice commands pause while the user reads the sentences (from
  /// the microphone, or --voice-enrol-wav); when the model is adapted it is written to
  /// enrolment_dir() and voice commands go on with it. False when it cannot start (the reason is
  /// logged) or this build has no voice.
  bool start_enrolment();
  void cancel_enrolment();  ///< the enrolment written before stays
  struct EnrolmentStatus {
    bool active = false;
    bool estimating = false;
    std::size_t read = 0, total = 0;
    std::string prompt, message;
    double level_db = -200.0;
    bool hearing = false;
  };
  EnrolmentStatus enrolment_status() const;

  view::OrbitCamera camera;
  double point_size = 0.02;  ///< fraction of the diagonal
  std::deque<Message> log;
  std::vector<std::string> load_errors;
  Options options;

private:
  void say(const std::string& text, bool error = false);
  bool load(const io::ProjectPaths& paths, const io::LoadOptions& with);
  io::LoadOptions loaded_with_;  // what the model was loaded with (a reopened session's coordinates)
  std::unique_ptr<io::Project> project_;
  std::unique_ptr<EditSession> session_;
  std::unique_ptr<gestures::HandReplay> hands_;
  struct Voice;
  std::shared_ptr<Voice> voice_;  // shared_ptr: an incomplete type is fine here
  struct Sound;
  std::shared_ptr<Sound> sound_;  // made at the first acknowledgement
  std::size_t acknowledgements_ = 0;
  void acknowledge_gesture(double t);
  std::string voice_error_;
  struct Enrolment;
  std::shared_ptr<Enrolment> enrolment_;
  bool voice_wanted_ = false;                      // voice was on when the enrolment began
  mutable std::optional<std::string> adaptation_;  // voice_adaptation(), once checked
  void finish_enrolment();
  void attach_hands();
  bool report(const gestures::HandDriver::Step& step);
  struct Drag {
    DragKind kind;
    double x0, y0, w, h;
    std::size_t start_position;
    bool applied = false;
    double depth = 0.0;
    Eigen::Vector3d a_s;
  };
  std::optional<Drag> drag_;
  std::uint64_t saved_state_ = 0;      // session_->state_id() when the mesh was saved
  std::uint64_t autosaved_state_ = 0;  // ... when the autosave was written
  bool autosave_is_ours_ = false;      // written (or restored, or discarded) by this run
  std::string autosave_path_;
  bool recovery_available_ = false;
  std::chrono::steady_clock::time_point last_autosave_ = std::chrono::steady_clock::now();
};

}  // namespace semcage::editor
