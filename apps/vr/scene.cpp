#include "scene.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "semcage/core/error.h"
#include "semcage/gestures/hand_stream.h"
#include "semcage/io/mesh_io.h"
#include "semcage/io/project.h"
#include "semcage/render_gl/session_renderer.h"
#include "semcage/render_gl/text_panel.h"
#include "xr_convert.h"

#ifdef SEMCAGE_VR_VOICE
#include "semcage/voice/acknowledgement.h"
#include "semcage/voice/adaptation.h"
#include "semcage/voice/live_enrolment.h"
#include "semcage/voice/voice_input.h"
#else
namespace semcage::voice {
class VoiceInput {};  // this build has no voice: never made
class GestureAcknowledgement {};
class LiveEnrolment {};
}  // namespace semcage::voice
#endif

namespace semcage::vr {
namespace {
constexpr int kPanelColumns = 48;
}  // namespace

bool voice_available() {
#ifdef SEMCAGE_VR_VOICE
  return true;
#else
  return false;
#endif
}

Scene::Scene(const SceneOptions& options) : options_(options), project_(io::load_project(options.paths, options.load)) {
  for (const auto& n : project_.notes) std::cerr << "note: " << n << "\n";
  const Eigen::Vector3d lo = project_.mesh.V.colwise().minCoeff(), hi = project_.mesh.V.colwise().maxCoeff();
  model_centre_ = 0.5 * (lo + hi);
  model_top_ = project_.cage.V.col(1).maxCoeff() - model_centre_.y();
  session_ = io::make_session(project_);
  if (options_.reopen) io::restore_session(*session_, project_, *options_.reopen, options_.session);
  if (options_.level) session_->apply(parse_command("level " + std::to_string(*options_.level)), "--level");
  if (!options_.script.empty()) io::run_script(*session_, project_, options_.script);
  driver_.pick_radius = options_.point_size * bounding_box_diagonal(project_.mesh.V);
  driver_.place(*session_, gestures::View{});  // until the first view arrives
#ifdef SEMCAGE_VR_VOICE
  if (options_.sound || !options_.sound_out.empty()) {
    chime_ = std::make_unique<voice::GestureAcknowledgement>(options_.sound);
    if (options_.sound && !chime_->audible())
      std::cerr << "gestures: no acknowledgement sound (" << chime_->why_silent() << ")\n";
  }
#else
  if (!options_.sound_out.empty())
    throw InputError("--sound-out",
                     "this semcage-vr was built without sound (semcage_voice: PocketSphinx and PortAudio)");
#endif
  if (!options_.record_hands.empty()) {
    record_file_ = std::make_unique<std::ofstream>(options_.record_hands);
    if (!*record_file_) throw InputError(options_.record_hands, "cannot be written (--record-hands)");
    gestures::HandStreamFormat exact;
    exact.exact = true;
    recorder_ = std::make_unique<gestures::HandStreamWriter>(*record_file_, exact);
    recorder_->comment("hands tracked by semcage-vr");
  }
}

Scene::~Scene() = default;

static std::string enrolment_dir() { return io::default_state_dir() + "/voice-enrolment"; }  // the editor's too

bool Scene::start_voice() {
  if (!options_.voice_enrol && options_.voice_enrol_wav.empty()) return start_listening();
#ifdef SEMCAGE_VR_VOICE
  voice::LiveEnrolmentOptions eo;
  eo.microphone = options_.voice_enrol_wav.empty();
  eo.wav_path = options_.voice_enrol_wav;
  eo.out_dir = enrolment_dir();
  std::error_code ec;
  std::filesystem::create_directories(io::default_state_dir(), ec);
  enrolment_ = std::make_unique<voice::LiveEnrolment>(eo);
  const auto st = enrolment_->status();
  if (st.stage == voice::LiveEnrolment::Stage::Failed) {
    std::cerr << "error: enrolment: " << st.message << "\n";
    enrolment_.reset();
    if (!eo.microphone) return false;  // a recording that cannot be read: bad input
    return start_listening();
  }
  std::cerr << "enrolment: reading from " << st.source << " into " << eo.out_dir
            << "; voice commands wait until it is written\n";
  return true;
#else
  std::cerr
      << "error: --voice-enrol: this semcage-vr was built without voice (semcage_voice: PocketSphinx and PortAudio)\n";
  return options_.voice_enrol_wav.empty();
#endif
}

void Scene::poll_enrolment() {
#ifdef SEMCAGE_VR_VOICE
  const auto st = enrolment_->status();
  std::vector<render::TextLine> lines;
  const Rgb prompt{255, 255, 255}, note{160, 160, 160};
  if (st.stage == voice::LiveEnrolment::Stage::Reading) {
    lines.push_back({"read aloud, sentence " + std::to_string(st.read + 1) + " of " + std::to_string(st.total) +
                         (st.hearing ? "  (hearing you)" : ""),
                     Rgb{120, 220, 255}});
    for (const std::string& l : render::wrap_text(st.prompt, kPanelColumns)) lines.push_back({l, prompt});
    if (!st.message.empty()) lines.push_back({st.message, note});
  } else if (st.stage == voice::LiveEnrolment::Stage::Estimating) {
    lines.push_back({"adapting the model to your voice ...", Rgb{120, 220, 255}});
  }
  if (st.stage == voice::LiveEnrolment::Stage::Done || st.stage == voice::LiveEnrolment::Stage::Failed) {
    const bool done = st.stage == voice::LiveEnrolment::Stage::Done;
    std::cerr << (done ? "enrolment: " + st.message + "; written to " + st.out_dir
                       : "error: enrolment failed: " + st.message)
              << "\n";
    enrolment_.reset();
    show_answer(done ? "enrolled: voice commands now use it" : "enrolment failed: " + st.message, !done);
    heard_ = {};
    if (done && !options_.voice_adaptation.empty() && options_.voice_adaptation != st.out_dir) {
      std::cerr << "enrolment: voice now uses it instead of --voice-adaptation " << options_.voice_adaptation << "\n";
      options_.voice_adaptation = st.out_dir;
    }
    start_listening();
    return;
  }
  if (panel_) {
    panel_->set_lines(lines);
    panel_changed_ = false;
  }
#endif
}

bool Scene::start_listening() {
  const bool wav = !options_.voice_wav.empty();
  if (!wav && !options_.voice_microphone) return true;
#ifdef SEMCAGE_VR_VOICE
  voice::VoiceInputOptions vo;
  vo.source = wav ? voice::VoiceInputOptions::Source::WavFile : voice::VoiceInputOptions::Source::Microphone;
  vo.wav_path = options_.voice_wav;
  vo.realtime = options_.voice_realtime;
  vo.adaptation = options_.voice_adaptation;
  // Without --voice-adaptation: the enrolment made in the editor's Voice panel, if there is one.
  if (const std::string own = io::default_state_dir() + "/voice-enrolment";
      vo.adaptation.empty() && voice::is_enrolment(own))
    vo.adaptation = own;
  if (!vo.adaptation.empty()) std::cerr << "voice: with the enrolment in " << vo.adaptation << "\n";
  vo.save_path = options_.output.empty() ? "edited.obj" : options_.output;
  vo.parts = &project_.parts;  // the first grammar has the part names: no rebuild while a command is heard
  vo.earcon = !wav;            // a recording being played has nobody to hear the chirp
  voice_ = std::make_unique<voice::VoiceInput>(vo);
  if (!voice_->ok()) {
    std::cerr << (wav ? "error: voice: " : "warning: voice: ") << voice_->error()
              << (wav ? "" : " (going on without voice)") << "\n";
    voice_.reset();
    return !wav;
  }
  for (const std::string& line : voice_->set_model(&project_.parts, vo.save_path))
    std::cerr << "voice: " << line << "\n";
  std::cerr << "voice: listening to " << voice_->source_name() << "\n";
  return true;
#else
  std::cerr << (wav ? "error: --voice-wav" : "warning: --voice")
            << ": this semcage-vr was built without voice (semcage_voice: PocketSphinx and PortAudio)\n";
  return !wav;
#endif
}

void Scene::start_rendering() {
  renderer_ = std::make_unique<render::SessionRenderer>(*session_);
  if (const auto look = io::asset_look(project_.mesh_source); look && look->has_look())
    renderer_->set_asset_look(*look);
  panel_ = std::make_unique<render::TextPanel>(kPanelColumns, 6);
  panel_changed_ = true;
}

void Scene::stop_rendering() {
  renderer_.reset();
  panel_.reset();
}

void Scene::show_answer(const std::string& text, bool error) {
  answer_ = {text, error ? Rgb{255, 90, 80} : Rgb{235, 235, 235}};
  panel_changed_ = true;
}

void Scene::report(double t, const gestures::HandDriver::Step& step) {
  for (const auto& r : step.results) {
    std::cerr << t << " s  " << (r.error ? "error: " : "gesture: ") << r.message << "\n";
    if (r.error) show_answer(r.message, true);  // the rest the chime and the hands' flash say
  }
}

void Scene::track(const gestures::TrackingFrame& frame) {
  if (recorder_) {
    try {
      recorder_->write(frame);
    } catch (const std::invalid_argument&) {
      // a frame not after the previous one (a runtime repeating a display time): not recorded,
      // and ignored by the recogniser too
    }
  }
  if (!placed_with_view_ && frame.view.valid) {
    driver_.place(*session_, frame.view);
    placed_with_view_ = true;
    const auto& p = driver_.placement();
    std::cerr << "placed the model " << p.translation.transpose() << " (tracking space, m), scale " << p.scale
              << " m per model unit\n";
  }
  const gestures::HandDriver::Step step = driver_.step(frame, *session_);
  if (!first_time_) first_time_ = frame.t;
  if (step.acknowledge) {
    flash_until_ = frame.t + 0.25;
#ifdef SEMCAGE_VR_VOICE
    if (chime_) chime_->acknowledge(frame.t - *first_time_);
#endif
  }
  report(frame.t, step);
  last_frame_ = frame;
}

void Scene::stop_gestures() {
  report(last_frame_ ? last_frame_->t : 0.0, driver_.stop(*session_));
  if (last_frame_) {  // the hands are no longer known
    last_frame_->left.active = false;
    last_frame_->right.active = false;
  }
}

void Scene::run_command(const std::string& text, const std::string& source) {
  try {
    const Command c = parse_command(text, source);
    if (c.kind == CommandKind::Stop) {
      stop_gestures();
      return;
    }
    const CommandResult r = io::run_command(*session_, project_, c, source);
    std::cerr << source << ": " << text << (r.message.empty() ? "" : ": " + r.message) << "\n";
    show_answer(r.message.empty() ? text + ": done" : r.message, false);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    show_answer(e.what(), true);
  }
}

void Scene::poll_voice() {
#ifdef SEMCAGE_VR_VOICE
  if (enrolment_) {
    poll_enrolment();
    return;
  }
  if (!voice_) return;
  while (auto text = voice_->poll()) run_command(*text, "voice");
  // What was heard but not taken ("(not a command)"), so the user knows the voice is listening.
  std::string phrase = voice_->last_phrase();
  if (phrase != last_phrase_) {
    const bool taken = phrase.empty() || phrase.front() != '(';
    if (!taken) std::cerr << "voice: heard " << phrase << "\n";
    heard_ = {phrase.empty() ? "" : "heard: " + phrase, taken ? Rgb{120, 220, 255} : Rgb{160, 160, 160}};
    panel_changed_ = true;
    last_phrase_ = std::move(phrase);
  }
#endif
}

void Scene::prepare_draw() {
  if (!renderer_) return;
  renderer_->sync(*session_);
  renderer_->options.show_cage = session_->view().cage_visible;  // "hide cage", "show control points"
  renderer_->options.show_control_points = session_->view().control_points_visible;
  renderer_->options.asset_look = session_->view().texture_visible;  // "hide texture": the part colours
  // The renderer draws control points and capsules as ray-cast impostors in view space, so
  // their radii are in view-space units: here metres, since the view is the eye's (rigid) times
  // the model's placement (which scales model units to metres).
  const double s = driver_.placement().scale;
  renderer_->options.point_radius =
      static_cast<float>(options_.point_size * bounding_box_diagonal(project_.mesh.V) * s);
  std::vector<view::Capsule> capsules;
  if (last_frame_)
    capsules = capsule_hands(*last_frame_, driver_.recognizer(), driver_.placement(), last_frame_->t < flash_until_);
  for (view::Capsule& c : capsules) c.radius = static_cast<float>(c.radius * s);
  renderer_->set_capsules(capsules);
  if (panel_ && panel_changed_) {
    std::vector<render::TextLine> lines;
    if (!heard_.text.empty()) lines.push_back(heard_);
    for (const std::string& l : render::wrap_text(answer_.text, kPanelColumns)) {
      if (lines.size() == 4) break;  // a long error: its first lines (all of it is printed)
      lines.push_back({l, answer_.color});
    }
    panel_->set_lines(lines);
    panel_changed_ = false;
  }
}

void Scene::draw(const render::FrameTarget& target, const Eigen::Matrix4d& eye_view,
                 const Eigen::Matrix4d& projection) const {
  if (!renderer_) return;
  const gestures::ModelPlacement& p = driver_.placement();
  const Eigen::Matrix4d view = eye_view * placement_matrix(p);
  renderer_->draw(target, render::to_float(view), render::to_float(projection));
  if (panel_ && !panel_->empty()) {
    // Over the cage at rest, facing the user as the model's front does, its top tipped back 20
    // degrees towards eyes that look down at it; 0.32 m across, about 1.5 degrees a line.
    const Eigen::Vector3d y = Eigen::Vector3d::UnitY(), right = p.rotation * Eigen::Vector3d::UnitX(),
                          front = p.rotation * Eigen::Vector3d::UnitZ();
    const double tilt = 20.0 * M_PI / 180.0;
    const double width = 0.32, height = width * panel_->used_pixel_height() / panel_->pixel_width();
    const Eigen::Vector3d up = std::cos(tilt) * y - std::sin(tilt) * front;
    // Its bottom edge 3 cm over the cage's top: the more lines, the higher it reaches.
    const Eigen::Vector3d top = p.to_world(model_centre_) + (p.scale * model_top_ + 0.03) * y + height * up;
    const Eigen::Matrix4f model = panel_->placement(top.cast<float>(), right.cast<float>(),
                                                    up.normalized().cast<float>(), static_cast<float>(width));
    panel_->draw(target, model, render::to_float(eye_view), render::to_float(projection));
  }
}

bool Scene::finish() {
  bool ok = true;
  if (!options_.output.empty()) {
    try {
      io::save_mesh(options_.output, *session_, project_);
      std::cerr << "wrote " << options_.output << " (" << session_->history_position() << " edit(s))\n";
      // The working state beside it, for the editor or another run (--session) to go on from.
      io::ProjectPaths absolute = project_.paths;
      for (std::string* p : {&absolute.mesh, &absolute.cage, &absolute.annotations, &absolute.weights})
        if (!p->empty()) *p = std::filesystem::absolute(*p).lexically_normal().string();
      io::SessionFile f = io::capture_session(*session_, project_);
      f.paths = absolute;
      io::write_session(options_.output + ".semcage", f);
      std::cerr << "wrote " << options_.output << ".semcage\n";
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      ok = false;
    }
  }
#ifdef SEMCAGE_VR_VOICE
  if (chime_ && !options_.sound_out.empty()) {
    try {
      const double length = last_frame_ && first_time_ ? last_frame_->t - *first_time_ : 0.0;
      voice::write_wav(options_.sound_out, chime_->track(length));
      std::cerr << "wrote " << options_.sound_out << " (" << chime_->times().size() << " gesture acknowledgement(s))\n";
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      ok = false;
    }
  }
#endif
  if (!options_.script_out.empty()) {
    std::ofstream out(options_.script_out);
    out << "# edits made in semcage-vr\n";
    for (std::size_t k = 1; k <= session_->history_position(); ++k) out << session_->history()[k].label << "\n";
    if (!out) {
      std::cerr << "error: " << options_.script_out << ": could not be written\n";
      ok = false;
    }
  }
  return ok;
}

}  // namespace semcage::vr
