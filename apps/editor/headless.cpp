#include <iostream>
#include <optional>

#include "semcage/core/error.h"
#include "semcage/gestures/hand_replay.h"
#if SEMCAGE_HAVE_VOICE
#include <chrono>
#include <thread>

#include "semcage/voice/acknowledgement.h"
#include "semcage/voice/voice_input.h"
#endif
#include "options.h"
#include "semcage/render_gl/headless.h"
#include "semcage/render_gl/session_renderer.h"
#include "semcage/view/camera.h"

namespace semcage::editor {

namespace {

// --voice-wav: the recording's commands, all of them, run on the session before the picture.
void run_voice_wav(const Options& o, EditSession& session, const io::Project& project) {
#if SEMCAGE_HAVE_VOICE
  voice::VoiceInputOptions vo;
  vo.source = voice::VoiceInputOptions::Source::WavFile;
  vo.wav_path = o.voice_wav;
  vo.realtime = false;
  vo.earcon = false;
  vo.adaptation = voice_adaptation(o);
  if (!vo.adaptation.empty()) std::cerr << "voice: with the enrolment in " << vo.adaptation << "\n";
  vo.parts = &session.parts();
  vo.save_path = o.output.empty() ? "edited.obj" : o.output;
  voice::VoiceInput voice(vo);
  if (!voice.ok()) throw InputError(o.voice_wav, voice.error());
  for (;;) {
    const bool done = voice.finished();
    while (auto text = voice.poll()) {
      std::cerr << "voice: " << *text << "\n";
      io::run_command(session, project, parse_command(*text, o.voice_wav), o.voice_wav);
    }
    if (done || !voice.ok()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
#else
  (void)session;
  (void)project;
  throw InputError(o.voice_wav,
                   "this build has no voice (PocketSphinx and PortAudio were not found at configure time)");
#endif
}

// --hands: the stream replayed up to --hands-time, its gestures editing the session, and with
// --sound-out their acknowledgement sounds written; `hands` stays empty without --hands.
void replay_hands(const Options& o, EditSession& session, const io::Project& project,
                  std::optional<gestures::HandReplay>& hands) {
  if (!o.hands.empty()) {
    hands.emplace(gestures::HandReplay::load(o.hands));
    hands->attach(session, o.point_size * bounding_box_diagonal(project.mesh.V));
    const double until = o.hands_time.value_or(hands->duration());
    const auto step = hands->seek(until);
    for (const auto& r : step.results) std::cerr << (r.error ? "error: " : "gesture: ") << r.message << "\n";
    std::cerr << "gestures acknowledged: " << step.acknowledge_times.size() << "\n";
    if (!o.sound_out.empty()) {
#if SEMCAGE_HAVE_VOICE
      voice::GestureAcknowledgement sound(false);  // written, not played
      for (double t : step.acknowledge_times) sound.acknowledge(t);
      voice::write_wav(o.sound_out, sound.track(until));
      std::cerr << "wrote " << o.sound_out << "\n";
#else
      throw InputError("--sound-out",
                       "this build has no sound (PortAudio and PocketSphinx were not found at configure time)");
#endif
    }
  } else if (!o.sound_out.empty()) {
    throw InputError("--sound-out", "needs --hands: the sounds acknowledge the replayed gestures");
  }
}

// The picture: the session (and the replayed hands) from the command line's camera, to the
// --screenshot PNG.
void render_screenshot(const Options& o, EditSession& session, const io::Project& project,
                       const std::optional<gestures::HandReplay>& hands) {
  render::HeadlessContext context;
  render::SessionRenderer renderer(session);
  std::vector<view::Capsule> capsules;
  if (hands) capsules = hands->capsules();
  renderer.set_capsules(capsules);
  renderer.options.point_radius = static_cast<float>(o.point_size * bounding_box_diagonal(project.mesh.V));
  renderer.options.show_cage = session.view().cage_visible && !o.hide_cage;
  renderer.options.show_control_points = session.view().control_points_visible && !o.hide_points;
  if (const auto look = io::asset_look(project.mesh_source); look && look->has_look()) renderer.set_asset_look(*look);
  renderer.options.asset_look = session.view().texture_visible;
  if (o.heat_map >= 0) {
    if (o.heat_map >= project.cage.num_vertices())
      throw InputError("--heat-map", "control point " + std::to_string(o.heat_map) + " out of range (0.." +
                                         std::to_string(project.cage.num_vertices() - 1) + ")");
    renderer.set_heat_map(session, o.heat_map);
  }
  view::OrbitCamera camera;
  camera.yaw = o.yaw_deg * 3.14159265358979 / 180.0;
  camera.pitch = o.pitch_deg * 3.14159265358979 / 180.0;
  // Frame the model, and the hands with it when they are drawn.
  MatrixX3d framed = session.deformed_vertices();
  if (!capsules.empty()) {
    framed.conservativeResize(framed.rows() + static_cast<Eigen::Index>(capsules.size()), 3);
    for (std::size_t k = 0; k < capsules.size(); ++k)
      framed.row(session.deformed_vertices().rows() + static_cast<Eigen::Index>(k)) =
          capsules[k].a.cast<double>().transpose();
  }
  camera.frame(framed);
  camera.zoom(1.0 / o.zoom);
  render::OffscreenTarget target(o.width, o.height);
  renderer.draw(target.target(), render::to_float(camera.view()),
                render::to_float(camera.projection(double(o.width) / o.height)));
  write_png(o.screenshot, target.read());
  std::cerr << "wrote " << o.screenshot << " (" << o.width << "x" << o.height << ", " << context.renderer_name()
            << ")\n";
}

}  // namespace

int run_headless(const Options& given) {
  Options o = given;
  try {
    if (o.voice_enrol)
      throw InputError("--voice-enrol",
                       "the enrolment is read in the window (or with semcage-voice --enrol DIR --wav FILE)");
    std::optional<io::SessionFile> reopened;
    if (!o.session.empty()) {
      reopened = io::read_session(o.session);
      io::adopt_session(*reopened, o.paths, o.load, o.coordinates_given);
    }
    if (o.paths.cage.empty() && o.auto_cage > 0) {
      std::vector<std::string> report;
      o.paths.cage = generate_cage(o.paths.mesh, o.auto_cage, state_dir(o) + "/cages", &report);
      for (const auto& line : report) std::cerr << line << "\n";
    }
    const io::Project project = io::load_project(o.paths, o.load);
    for (const auto& n : project.notes) std::cerr << "note: " << n << "\n";
    const std::unique_ptr<EditSession> session_owner = io::make_session(project);
    EditSession& session = *session_owner;
    if (reopened) io::restore_session(session, project, *reopened, o.session);
    if (o.level) session.apply(parse_command("level " + std::to_string(*o.level)));
    if (!o.script.empty()) io::run_script(session, project, o.script);
    if (!o.hover_part.empty())
      session.set_hover({Hover::Kind::Part, session.resolve_part(o.hover_part, "--hover-part", 0)});
    if (!o.voice_wav.empty()) run_voice_wav(o, session, project);
    std::optional<gestures::HandReplay> hands;
    replay_hands(o, session, project, hands);
    render_screenshot(o, session, project, hands);
    return 0;
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  }
}

}  // namespace semcage::editor
