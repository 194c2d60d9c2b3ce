#include "editor.h"

#include <Eigen/Geometry>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "semcage/core/error.h"
#include "semcage/io/mesh_io.h"
#if SEMCAGE_HAVE_CAGE
#include "semcage/cage/auto_cage.h"
#endif
#if SEMCAGE_HAVE_VOICE
#include "semcage/voice/acknowledgement.h"
#include "semcage/voice/adaptation.h"
#include "semcage/voice/live_enrolment.h"
#include "semcage/voice/voice_input.h"
#endif

namespace semcage::editor {
namespace {

std::string absolute(const std::string& p) {
  return p.empty() ? p : std::filesystem::absolute(p).lexically_normal().string();
}

}  // namespace

std::string state_dir(const Options& options) {
  return options.autosave_dir.empty() ? io::default_state_dir() : options.autosave_dir;
}

std::string enrolment_dir(const Options& options) { return state_dir(options) + "/voice-enrolment"; }

std::string voice_adaptation(const Options& options) {
#if SEMCAGE_HAVE_VOICE
  if (!options.voice_adaptation.empty()) return options.voice_adaptation;
  const std::string own = enrolment_dir(options);
  return voice::is_enrolment(own) ? own : "";  // one that does not fit: the next enrolment replaces it
#else
  (void)options;
  return "";
#endif
}

std::string generate_cage(const std::string& mesh_path, int vertices, const std::string& dir,
                          std::vector<std::string>* report) {
#if SEMCAGE_HAVE_CAGE
  const Mesh mesh = io::read_mesh(mesh_path);
  AutoCageOptions o;
  o.target_vertices = vertices;
  AutoCageResult r;
  try {
    r = make_cage(mesh, o);
  } catch (const InputError& e) {  // make_cage knows no file name: the error is about this mesh
    throw InputError(mesh_path, e.detail());
  }
  std::filesystem::create_directories(dir);
  const std::string path =
      dir + "/" + std::filesystem::path(mesh_path).stem().string() + "-cage" + std::to_string(r.vertices) + ".off";
  io::write_mesh(path, r.cage);
  if (report) {
    report->push_back("cage: " + std::to_string(r.vertices) + " vertices (asked " + std::to_string(vertices) +
                      "), written to " + path);
    report->push_back("cage: encloses the mesh, min winding number " + std::to_string(r.min_winding) + ", " +
                      std::to_string(r.vertices_outside) + " vertices outside");
    report->push_back("cage: distance to the mesh max " + std::to_string(r.max_distance_relative()) + ", mean " +
                      std::to_string(r.mean_distance_relative()) + " of the diagonal; " + std::to_string(r.seconds) +
                      " s");
    for (const auto& n : r.notes) report->push_back("cage: " + n);
  }
  return path;
#else
  (void)mesh_path, (void)vertices, (void)dir, (void)report;
  throw std::runtime_error("this build makes no cages (CGAL was not found when it was configured)");
#endif
}

bool Editor::make_new_cage(int vertices) {
  const std::string mesh = loaded() ? project_->paths.mesh : options.paths.mesh;
  if (mesh.empty()) {
    say("error: open a mesh first", true);
    return false;
  }
  try {
    std::vector<std::string> report;
    const std::string cage = generate_cage(mesh, vertices, state_dir(options) + "/cages", &report);
    for (const auto& line : report) say(line);
    io::ProjectPaths p = loaded() ? project_->paths : options.paths;
    p.cage = cage;
    p.weights.clear();  // weights belong to the old cage
    return load(p, loaded() ? loaded_with_ : options.load);
  } catch (const std::exception& e) {
    say(std::string("error: ") + e.what(), true);
    return false;
  }
}

#if SEMCAGE_HAVE_VOICE
struct Editor::Voice {
  voice::VoiceInput input;
  explicit Voice(voice::VoiceInputOptions o) : input(std::move(o)) {}
};
struct Editor::Sound {
  voice::GestureAcknowledgement gestures;
  explicit Sound(bool live) : gestures(live) {}
};
struct Editor::Enrolment {
  voice::LiveEnrolment live;
  explicit Enrolment(voice::LiveEnrolmentOptions o) : live(std::move(o)) {}
};
#else
struct Editor::Voice {};
struct Editor::Sound {};
struct Editor::Enrolment {};
#endif

Editor::Editor(const Options& o) : options(o) { point_size = o.point_size; }

bool Editor::start_voice() {
#if SEMCAGE_HAVE_VOICE
  voice::VoiceInputOptions o;
  if (!options.voice_wav.empty()) {
    o.source = voice::VoiceInputOptions::Source::WavFile;
    o.wav_path = options.voice_wav;
  }
  o.push_to_talk = options.push_to_talk;
  o.adaptation = voice_adaptation();
  o.save_path = options.output.empty() ? "edited.obj" : options.output;
  if (session_) o.parts = &session_->parts();
  voice_ = std::make_shared<Voice>(o);
  if (!voice_->input.ok()) {
    voice_error_ = voice_->input.error();
    say("voice off: " + voice_error_, true);
    voice_.reset();
    return false;
  }
  say("voice: listening to " + voice_->input.source_name() + (o.push_to_talk ? " (hold V to talk)" : ""));
  if (!o.adaptation.empty()) say("voice: with the enrolment in " + o.adaptation);
  return true;
#else
  voice_error_ = "this build has no voice (PocketSphinx and PortAudio were not found when it was configured)";
  say("voice off: " + voice_error_, true);
  return false;
#endif
}

const std::string& Editor::voice_adaptation() const {
  if (!adaptation_) adaptation_ = editor::voice_adaptation(options);
  return *adaptation_;
}

bool Editor::start_enrolment() {
#if SEMCAGE_HAVE_VOICE
  if (enrolment_) return true;
  voice_wanted_ = voice_ != nullptr || voice_wanted_;
  voice_.reset();  // one listener at a time: nothing said while reading is a command
  voice::LiveEnrolmentOptions o;
  o.microphone = options.voice_enrol_wav.empty();
  o.wav_path = options.voice_enrol_wav;
  o.out_dir = enrolment_dir(options);
  std::error_code ec;
  std::filesystem::create_directories(state_dir(options), ec);
  enrolment_ = std::make_shared<Enrolment>(o);
  const auto st = enrolment_->live.status();
  if (st.stage == voice::LiveEnrolment::Stage::Failed) {
    say("enrolment: " + st.message, true);
    enrolment_.reset();
    if (voice_wanted_) start_voice();
    return false;
  }
  say("enrolment: reading from " + st.source + "; voice commands pause until it is done");
  return true;
#else
  say("enrolment: this build has no voice (PocketSphinx and PortAudio were not found when it was configured)", true);
  return false;
#endif
}

void Editor::cancel_enrolment() {
  if (!enrolment_) return;
  enrolment_.reset();
  say("enrolment cancelled; " + (voice_adaptation().empty() ? std::string("no enrolment in use")
                                                            : "the enrolment in " + voice_adaptation() + " stays"));
  if (voice_wanted_) start_voice();
}

void Editor::finish_enrolment() {
#if SEMCAGE_HAVE_VOICE
  if (!enrolment_) return;
  const auto st = enrolment_->live.status();
  if (st.stage == voice::LiveEnrolment::Stage::Reading || st.stage == voice::LiveEnrolment::Stage::Estimating) return;
  enrolment_.reset();
  adaptation_.reset();  // a new one, or a failed one that left the old in place: look again
  if (st.stage == voice::LiveEnrolment::Stage::Failed) {
    say("enrolment failed: " + st.message, true);
  } else {
    say("enrolment: " + st.message + "; written to " + st.out_dir);
    if (!options.voice_adaptation.empty() && options.voice_adaptation != st.out_dir) {
      say("enrolment: voice now uses it instead of --voice-adaptation " + options.voice_adaptation);
      options.voice_adaptation = st.out_dir;
    }
  }
  if (voice_wanted_) start_voice();
#endif
}

Editor::EnrolmentStatus Editor::enrolment_status() const {
  EnrolmentStatus e;
#if SEMCAGE_HAVE_VOICE
  if (!enrolment_) return e;
  const auto st = enrolment_->live.status();
  e.active = true;
  e.estimating = st.stage == voice::LiveEnrolment::Stage::Estimating;
  e.read = st.read;
  e.total = st.total;
  e.prompt = st.prompt;
  e.message = st.message;
  e.level_db = st.level_db;
  e.hearing = st.hearing;
#endif
  return e;
}

bool Editor::poll_voice() {
#if SEMCAGE_HAVE_VOICE
  finish_enrolment();
  if (!voice_) return false;
  bool ran = false;
  while (auto text = voice_->input.poll()) {
    say("voice: " + *text);
    run(*text);
    ran = true;
  }
  if (!voice_->input.ok()) {
    voice_error_ = voice_->input.error();
    say("voice stopped: " + voice_error_, true);
    voice_.reset();
  }
  return ran;
#else
  return false;
#endif
}

Editor::VoiceStatus Editor::voice_status() const {
  VoiceStatus v;
#if SEMCAGE_HAVE_VOICE
  if (voice_) {
    v.available = true;
    v.message = voice_->input.source_name();
    v.level_db = voice_->input.input_level_db();
    v.listening = voice_->input.in_speech();
    v.push_to_talk = voice_->input.push_to_talk_mode();
    v.last_phrase = voice_->input.last_phrase();
    return v;
  }
#endif
  v.message = voice_error_.empty() ? "off (start with --voice, --push-to-talk or --voice-wav)" : voice_error_;
  return v;
}

void Editor::set_push_to_talk(bool held) {
#if SEMCAGE_HAVE_VOICE
  if (voice_) voice_->input.set_push_to_talk(held);
#else
  (void)held;
#endif
}

void Editor::set_push_to_talk_mode(bool on) {
#if SEMCAGE_HAVE_VOICE
  if (voice_) voice_->input.set_push_to_talk_mode(on);
#else
  (void)on;
#endif
}

void Editor::say(const std::string& text, bool error) {
  log.push_back({text, error});
  while (log.size() > 200) log.pop_front();
}

bool Editor::load(const io::ProjectPaths& given) { return load(given, options.load); }

bool Editor::load(const io::ProjectPaths& given, const io::LoadOptions& with) {
  io::ProjectPaths paths{absolute(given.mesh), absolute(given.cage), absolute(given.annotations),
                         absolute(given.weights)};
  try {
    auto project = std::make_unique<io::Project>(io::load_project(paths, with));
    auto session = io::make_session(*project);
    project_ = std::move(project);
    session_ = std::move(session);
    loaded_with_ = with;
    load_errors.clear();
    for (const auto& n : project_->notes) say("note: " + n);
    say("loaded " + paths.mesh + " (" + std::to_string(project_->mesh.num_vertices()) + " vertices, " +
        std::to_string(project_->parts.parts.size()) + " parts)");
    camera.frame(session_->deformed_vertices());
    saved_state_ = autosaved_state_ = session_->state_id();
    // One autosave file per set of inputs, so reopening the same model after a crash finds it.
    // The weights are part of them: a history restored onto other weights is another shape.
    const std::string dir = state_dir(options);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    const std::size_t key = std::hash<std::string>{}(paths.mesh + "|" + paths.cage + "|" + paths.annotations +
                                                     (paths.weights.empty() ? std::string() : "|" + paths.weights));
    autosave_path_ =
        dir + "/" + std::filesystem::path(paths.mesh).stem().string() + "-" + std::to_string(key) + ".semcage";
    recovery_available_ = std::filesystem::exists(autosave_path_);
    autosave_is_ours_ = false;
    if (recovery_available_) say("an autosave of these inputs exists: " + autosave_path_);
    attach_hands();
#if SEMCAGE_HAVE_VOICE
    if (voice_)  // the grammar follows the model's part names
      for (const auto& line :
           voice_->input.set_model(&session_->parts(), options.output.empty() ? "edited.obj" : options.output))
        say("voice: " + line);
#endif
    return true;
  } catch (const std::exception& e) {
    load_errors.push_back(e.what());
    say(std::string("error: ") + e.what(), true);
    return false;
  }
}

bool Editor::load_hands(const std::string& path) {
  try {
    hands_ = std::make_unique<gestures::HandReplay>(gestures::HandReplay::load(path));
    hands_->speed = options.hands_speed;
    say("hands: " + path + " (" + std::to_string(hands_->frame_count()) + " frames, " +
        std::to_string(hands_->duration()) + " s)");
    attach_hands();
    return true;
  } catch (const std::exception& e) {
    say(std::string("error: ") + e.what(), true);
    return false;
  }
}

void Editor::attach_hands() {
  if (hands_ && session_) hands_->attach(*session_, point_size * bounding_box_diagonal(session_->rest_mesh().V));
}

bool Editor::report(const gestures::HandDriver::Step& step) {
  for (const auto& r : step.results) say((r.error ? "error: " : "gesture: ") + r.message, r.error);
  for (double t : step.acknowledge_times) acknowledge_gesture(t);
  return step.changed;
}

void Editor::acknowledge_gesture(double t) {
  ++acknowledgements_;
#if SEMCAGE_HAVE_VOICE
  if (options.no_sound && options.sound_out.empty()) return;
  if (!sound_) {
    sound_ = std::make_shared<Sound>(!options.no_sound);
    if (!options.no_sound && !sound_->gestures.audible())
      say("gestures: no acknowledgement sound (" + sound_->gestures.why_silent() + ")");
  }
  sound_->gestures.acknowledge(t);
#else
  (void)t;
#endif
}

bool Editor::write_sound_out() {
  if (options.sound_out.empty()) return true;
#if SEMCAGE_HAVE_VOICE
  try {
    const Sound none(false);
    voice::write_wav(options.sound_out,
                     (sound_ ? sound_->gestures : none.gestures).track(hands_ ? hands_->time() : 0.0));
    return true;
  } catch (const std::exception& e) {
    say(std::string("error: ") + e.what(), true);
    return false;
  }
#else
  say("error: --sound-out: this build has no sound (PortAudio and PocketSphinx were not found at configure time)",
      true);
  return false;
#endif
}

bool Editor::advance_hands(double dt) {
  if (!hands_ || !session_ || dragging()) return false;
  return report(hands_->advance(dt));
}

bool Editor::run(const std::string& text) {
  if (!loaded()) {
    say("error: no model is loaded", true);
    return false;
  }
  try {
    const Command c = parse_command(text, "command");
    // A command while the mouse drags (a key, a voice command) ends the drag first, keeping its
    // edit: the session would commit the preview itself, and the drag's next move would start
    // again from the moved cage with the whole offset, counting the first part twice.
    if (dragging()) end_drag();
    if (c.kind == CommandKind::Stop && hands_) {  // ends the hands' gesture in progress, keeping it
      report(hands_->driver().stop(*session_));
      return true;
    }
    const CommandResult r = io::run_command(*session_, *project_, c, "command");
    say(r.message);
    if (c.kind == CommandKind::Save &&
        (c.save == SaveWhat::Mesh || c.save == SaveWhat::Morph || c.save == SaveWhat::MeshAndCage))
      saved_state_ = session_->state_id();
    return true;
  } catch (const std::exception& e) {
    say(std::string("error: ") + e.what(), true);
    return false;
  }
}

bool Editor::run_script(const std::string& path) {
  if (!loaded()) return false;
  try {
    io::run_script(*session_, *project_, path);
    say("ran " + path);
    return true;
  } catch (const std::exception& e) {
    say(std::string("error: ") + e.what(), true);
    return false;
  }
}

void Editor::hover(double x, double y, double w, double h) {
  if (!loaded() || dragging()) return;
  const view::Ray ray = view::pixel_ray(camera.view(), camera.projection(w / h), x, y, w, h);
  const double radius = point_size * bounding_box_diagonal(session_->rest_mesh().V);
  session_->set_hover(view::hover_target(ray, *session_, radius));
}

void Editor::begin_drag(DragKind kind, double x, double y, double w, double h) {
  if (!loaded() || session_->selection().empty()) return;
  Drag d{kind, x, y, w, h, session_->history_position(), false, 0.0, Eigen::Vector3d::Zero()};
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const int j : session_->selection()) centre += session_->cage_positions().row(j).transpose();
  centre /= static_cast<double>(session_->selection().size());
  d.depth = std::max(-(camera.view() * centre.homogeneous()).z(), 1e-9);
  d.a_s = view::trackball_vector(camera.view(), x, y, w, h);
  drag_ = d;
}

void Editor::update_drag(double x, double y) {
  if (!drag_) return;
  // Each frame previews the drag's edit from its start (O(#V), no history entry); releasing
  // commits it, so the whole drag is one command in the history, the one a script would contain.
  char buf[256];
  if (drag_->kind == DragKind::Rotate) {
    const Eigen::Vector3d a_e = view::trackball_vector(camera.view(), x, y, drag_->w, drag_->h);
    if ((a_e - drag_->a_s).norm() < 1e-9) return;
    std::snprintf(buf, sizeof buf, "rotate %.17g %.17g %.17g  %.17g %.17g %.17g", drag_->a_s.x(), drag_->a_s.y(),
                  drag_->a_s.z(), a_e.x(), a_e.y(), a_e.z());
  } else {
    const Eigen::Vector3d d = view::drag_translation(camera.view(), camera.fov_y, drag_->h, drag_->depth, x - drag_->x0,
                                                     y - drag_->y0, drag_->kind == DragKind::TranslateDepth);
    if (d.norm() == 0.0) return;
    std::snprintf(buf, sizeof buf, "translate %.17g %.17g %.17g", d.x(), d.y(), d.z());
  }
  try {
    session_->preview(parse_command(buf));
    drag_->applied = true;
  } catch (const std::exception& e) {
    say(std::string("error: ") + e.what(), true);
    drag_.reset();
  }
}

void Editor::end_drag() {
  if (drag_ && drag_->applied && session_->previewing()) {
    session_->commit_preview();
    say(session_->history()[session_->history_position()].label);
  }
  drag_.reset();
}

bool Editor::save_session(const std::string& path) {
  if (!loaded()) return false;
  try {
    io::write_session(path, io::capture_session(*session_, *project_));
    return true;
  } catch (const std::exception& e) {
    say(std::string("error: ") + e.what(), true);
    return false;
  }
}

bool Editor::save_output() {
  if (!loaded()) return false;
  if (options.output.empty()) {
    say("error: no output file: start with -o FILE, or type 'save FILE'", true);
    return false;
  }
  const std::uint64_t before = saved_state_;
  if (!run("save \"" + options.output + "\"")) return false;
  // Saved only when the session beside the mesh is written too: it holds the history.
  if (save_session(options.output + ".semcage")) return true;
  saved_state_ = before;
  return false;
}

bool Editor::open_session(const std::string& path, const io::ProjectPaths& inputs) {
  io::SessionFile file;
  try {
    file = io::read_session(path);
  } catch (const std::exception& e) {
    say(std::string("error: ") + e.what(), true);
    return false;
  }
  io::ProjectPaths paths = inputs;
  io::LoadOptions with = options.load;  // the command line's, never a session opened before
  io::adopt_session(file, paths, with, options.coordinates_given);
  if (!load(paths, with)) return false;
  try {
    io::restore_session(*session_, *project_, file, path);
  } catch (const std::exception& e) {
    say(std::string("error: ") + e.what(), true);  // the inputs stay loaded, at rest
    return false;
  }
  saved_state_ = autosaved_state_ = session_->state_id();  // the session file holds this state
  say("reopened " + path);
  return true;
}

bool Editor::recover() {
  if (!loaded() || !recovery_available_) return false;
  const std::string path = autosave_path_;
  const io::ProjectPaths inputs = project_->paths;
  if (open_session(path, inputs)) {  // reloads with the autosave's coordinates
    recovery_available_ = false;
    autosave_is_ours_ = true;
    saved_state_ = 0;  // restored, not saved: the mesh on disk is an older one
    say("restored " + path);
    return true;
  }
  // Kept for the user to reopen by hand (--session, with what the error asks for).
  const std::string aside = path.substr(0, path.size() - std::string(".semcage").size()) + "-unrestored.semcage";
  std::error_code ec;
  std::filesystem::rename(path, aside, ec);
  recovery_available_ = false;
  autosave_path_ = path;
  if (ec) {
    say("error: the autosave " + path + " could not be restored and stays where it is; this run does not autosave",
        true);
    autosave_path_.clear();
  } else {
    say("error: the autosave could not be restored; it is kept as " + aside + " (reopen it with --session)", true);
  }
  return false;
}

void Editor::discard_recovery() {
  recovery_available_ = false;
  autosave_is_ours_ = true;
  std::error_code ec;
  std::filesystem::remove(autosave_path_, ec);
}

void Editor::close_cleanly() {
  std::error_code ec;
  if (!autosave_path_.empty() && autosave_is_ours_) std::filesystem::remove(autosave_path_, ec);
}

void Editor::autosave_if_due() {
  if (!loaded() || recovery_available_ || autosave_path_.empty() || session_->state_id() == autosaved_state_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_autosave_ < std::chrono::seconds(2)) return;
  if (save_session(autosave_path_)) {
    autosaved_state_ = session_->state_id();
    autosave_is_ours_ = true;
    last_autosave_ = now;
  }
}

}  // namespace semcage::editor
