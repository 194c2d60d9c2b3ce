#pragma once
// What semcage-vr shows and edits, apart from OpenXR: the project and its editing session, the
// hands driving it (gestures::HandDriver: gaze hover, recogniser, edits), optional voice
// commands, and the renderer drawing it all for one eye at a time. The XR program (xr_program.h)
// feeds it one TrackingFrame per frame and asks it to draw each eye.

#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "semcage/core/edit_session.h"
#include "semcage/gestures/hand_driver.h"
#include "semcage/io/project.h"
#include "semcage/io/session_file.h"
#include "semcage/render_gl/renderer.h"
#include "semcage/render_gl/text_panel.h"

namespace semcage::render {
class SessionRenderer;
}
namespace semcage::gestures {
class HandStreamWriter;
}
namespace semcage::voice {
class VoiceInput;
class GestureAcknowledgement;
class LiveEnrolment;
}  // namespace semcage::voice

namespace semcage::vr {

struct SceneOptions {
  io::ProjectPaths paths;
  io::LoadOptions load;                   ///< coordinates computed without a weights file, their grid, the storage of W
  std::optional<io::SessionFile> reopen;  ///< --session: restored after loading (its inputs and coordinates taken)
  std::string session;                    ///< where `reopen` was read from, for messages
  std::optional<int> level;
  std::string script;             ///< an edit script run after loading
  std::string output;             ///< -o: the deformed mesh, written at exit, and the session beside it (.semcage)
  std::string script_out;         ///< the session's edits as an edit script, written at exit
  std::string record_hands;       ///< records the tracked frames as a hand stream (exact numbers)
  std::string voice_wav;          ///< voice commands from a WAV file (when built with voice)
  bool voice_microphone = false;  ///< voice commands from the default microphone
  bool voice_realtime = true;     ///< feed the WAV at real-time pace
  std::string voice_adaptation;   ///< the user's enrolment (semcage-voice --enrol)
  bool voice_enrol = false;       ///< read the enrolment sentences in the headset first (voice waits)
  std::string voice_enrol_wav;    ///< ... from this recording instead of the microphone
  bool sound = true;              ///< the gesture chime on the sound output (when built with voice)
  std::string sound_out;          ///< the gesture chimes as a WAV on the session's clock, written at exit
  double point_size = 0.02;       ///< control point radius and gaze pick radius, fraction of the diagonal
};

/// Whether this build has voice commands (semcage_voice with VoiceInput).
bool voice_available();

class Scene {
public:
  /// Loads the project and runs --level and --script. Throws InputError for bad input.
  explicit Scene(const SceneOptions& options);
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  /// Starts voice, when asked for: the enrolment first when asked for (the sentences on the
  /// panel; voice commands follow with it once it is written). Returns false (with the reason
  /// printed) when a WAV cannot be heard; a missing microphone is reported and the app goes on
  /// without voice.
  bool start_voice();
  /// Whether the enrolment is being read or estimated.
  bool enrolling() const { return enrolment_ != nullptr; }
  /// Creates the renderer; a GL 3.3 context must be current.
  void start_rendering();
  /// Deletes the renderer's GL objects; the context must still be current.
  void stop_rendering();

  /// One frame of tracking while the session has input focus: the model is placed in front of
  /// the first valid view (as `semcage gestures replay` places it in front of a stream's first),
  /// then the hands drive the session.
  void track(const gestures::TrackingFrame& frame);
  /// Input focus is gone (or the session stops): the gesture in progress ends, keeping its edit.
  void stop_gestures();
  /// Voice commands heard since the last call, applied.
  void poll_voice();

  /// Uploads what changed since the last frame (positions, colours, the hands).
  void prepare_draw();
  /// Draws the scene for one eye: `eye_view` is the eye's view matrix in the tracking space.
  void draw(const render::FrameTarget& target, const Eigen::Matrix4d& eye_view,
            const Eigen::Matrix4d& projection) const;

  /// Writes -o and --script-out. Returns false when a write failed (printed).
  bool finish();

  EditSession& session() { return *session_; }
  const gestures::ModelPlacement& placement() const { return driver_.placement(); }
  bool placed() const { return placed_with_view_; }
  /// Runs one typed or spoken command (`stop` ends the gesture; `save` writes files).
  void run_command(const std::string& text, const std::string& source);

private:
  void report(double t, const gestures::HandDriver::Step& step);

  SceneOptions options_;
  io::Project project_;
  std::unique_ptr<EditSession> session_;
  gestures::HandDriver driver_;
  bool placed_with_view_ = false;
  std::optional<gestures::TrackingFrame> last_frame_;
  double flash_until_ = -1.0;
  std::unique_ptr<render::SessionRenderer> renderer_;
  std::unique_ptr<voice::VoiceInput> voice_;
  std::unique_ptr<voice::LiveEnrolment> enrolment_;
  bool start_listening();
  void poll_enrolment();
  std::unique_ptr<voice::GestureAcknowledgement> chime_;
  std::optional<double> first_time_;  ///< the first tracked frame's time: the chime track's 0
  std::string last_phrase_;
  // The panel above the model: what the voice heard last, and the last command's or gesture's
  // answer (red for an error), so that the user sees them in the headset.
  std::unique_ptr<render::TextPanel> panel_;
  render::TextLine heard_, answer_;
  bool panel_changed_ = true;
  void show_answer(const std::string& text, bool error);
  Eigen::Vector3d model_centre_ = Eigen::Vector3d::Zero();  ///< the mesh's bounding box's centre
  double model_top_ = 0.0;                                  ///< how far the rest cage reaches above it (model units)
  std::unique_ptr<std::ofstream> record_file_;
  std::unique_ptr<gestures::HandStreamWriter> recorder_;
};

}  // namespace semcage::vr
