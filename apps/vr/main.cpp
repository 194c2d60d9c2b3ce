// semcage-vr: the OpenXR front end. The model appears in front of the user; the head's gaze
// hovers parts and control points, a pinch selects, and the paper's gestures (finger-drag,
// two-hand rotation, scaling, swipe, stretch) edit it, from XR_EXT_hand_tracking's joints.
// Voice commands (optional) and edit scripts act on the same session. See docs/vr.md.
//
// Exit status: 0 after the runtime ended the session; 1 when the session or the instance was
// lost or an XR call failed; 2 for bad input files; 3 when a runtime, a headset or hand
// tracking is missing; 4 when no OpenGL context could be made.

#include <CLI/CLI.hpp>
#include <cstdlib>

#include <iostream>
#include <memory>

#include "common/load_options.h"
#include "semcage/core/error.h"
#include "semcage/render_gl/gl_check.h"
#include "scene.h"
#include "xr_check.h"
#include "xr_program.h"

#if defined(__SANITIZE_ADDRESS__)
// LeakSanitizer: Debian's OpenXR loader 1.0.20 keeps objects it made while loading the runtime
// (allocated under xrEnumerateInstanceExtensionProperties / xrCreateInstance, never freed), and
// UBSan's runtime keeps two blocks of its own once the (instrumented) runtime library the loader
// opened is closed again. Neither is ours to fix; everything else stays checked.
extern "C" const char* __lsan_default_suppressions() { return "leak:libopenxr_loader.so\nleak:libubsan.so\n"; }
#endif

namespace {

using namespace semcage;

// What to load and edit, and what to write at exit.
void add_scene_options(CLI::App& app, vr::SceneOptions& so, std::string& session, bool& coordinates_given) {
  app::add_load_options(app, so.paths, so.load, &coordinates_given);
  app::add_session_option(app, session);
  app.add_option("-o,--output", so.output, "write the deformed mesh here at exit (and on a spoken `save`)");
  app.add_option("-s,--script", so.script, "an edit script to run after loading")->check(CLI::ExistingFile);
  app.add_option("--script-out", so.script_out, "write the session's edits as an edit script at exit");
  app.add_option("-l,--level", so.level, "the part level to start at");
  app.add_option("--point-size", so.point_size, "control point radius and gaze pick radius, fraction of the diagonal")
      ->check(CLI::Range(0.001, 0.5));
  app.add_option("--record-hands", so.record_hands,
                 "record the tracked head and hands as a hand stream (docs/gestures.md)");
}

// Sound and voice: the gestures' acknowledgements, voice commands, the voice enrolment.
void add_sound_options(CLI::App& app, vr::SceneOptions& so) {
  app.add_option("--voice-wav", so.voice_wav,
                 vr::voice_available() ? "voice commands spoken in a WAV file (fed at real-time pace)"
                                       : "voice commands from a WAV file (not in this build: no semcage_voice)");
  app.add_flag(
      "--no-sound", [&so](std::int64_t) { so.sound = false; }, "no acknowledgement sound when a gesture engages");
  app.add_option("--sound-out", so.sound_out, "write the gestures' acknowledgement sounds to this WAV at exit");
  app.add_flag("--voice", so.voice_microphone, "voice commands from the default microphone");
  app.add_option("--voice-adaptation", so.voice_adaptation, "your voice's enrolment, written by semcage-voice --enrol")
      ->check(CLI::ExistingPath);
  app.add_flag(
      "--voice-enrol", so.voice_enrol,
      "read the enrolment sentences shown over the model first (about two minutes); voice commands then use it");
  app.add_option("--voice-enrol-wav", so.voice_enrol_wav, "--voice-enrol from a recording of the sentences")
      ->check(CLI::ExistingFile);
  app.add_flag(
      "--voice-fast", [&so](std::int64_t) { so.voice_realtime = false; },
      "feed --voice-wav as fast as it is recognised, not at real-time pace");
}

// The OpenXR session: the graphics binding, the space, the mirror window, the frames.
void add_xr_options(CLI::App& app, vr::XrOptions& xo, std::string& binding) {
  app.add_option("--graphics", binding,
                 "OpenGL binding: egl (XR_MNDX_egl_enable), xlib (GLX window), auto (egl when offered)")
      ->check(CLI::IsMember({"auto", "egl", "xlib"}));
  app.add_flag("--mirror", xo.mirror, "show the left eye in a desktop window");
  app.add_flag("--stage", xo.stage, "track in the STAGE space (default LOCAL)");
  app.add_option("--msaa", xo.msaa, "samples per pixel (default 4 on a GPU, none in software)")
      ->check(CLI::Range(0, 16));
  app.add_option("--max-frames", xo.max_frames, "ask the runtime to end the session after this many frames");
  app.add_flag("--stats", xo.stats, "print the per-frame CPU time at the end");
}

// The inputs made whole: a reopened session's taken in, a mesh and a cage present, no output
// over an input. Returns 0, or the exit status (2) after printing what is wrong.
int complete_inputs(vr::SceneOptions& so, const std::string& session, bool coordinates_given) {
  if (!session.empty()) {
    try {
      so.reopen = io::read_session(session);
      so.session = session;
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 2;
    }
    io::adopt_session(*so.reopen, so.paths, so.load, coordinates_given);
  }
  if (so.paths.mesh.empty() || so.paths.cage.empty()) {
    std::cerr << "error: semcage-vr needs a mesh and a cage (or --session FILE); see --help\n";
    return 2;
  }
  try {
    if (!so.output.empty()) io::check_not_an_input(so.output, so.paths);  // -o over the mesh: the rest shape lost
    if (!so.script_out.empty()) io::check_not_an_input(so.script_out, so.paths);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

// Runs the XR session on the scene, and ends it; returns the exit status its end gives (see the top).
int run_session(const vr::XrOptions& xo, vr::Scene& scene) {
  int rc = 0;
  vr::XrProgram program(xo, scene);
  try {
    rc = program.run();
  } catch (const vr::MissingError& e) {
    std::cerr << "error: " << e.what() << "\n";
    rc = 3;
  } catch (const vr::XrError& e) {
    std::cerr << "error: " << e.what() << "\n";
    rc = 1;
  } catch (const vr::GraphicsError& e) {
    std::cerr << "error: " << e.what() << "\n";
    rc = 4;
  } catch (const render::GlError& e) {
    std::cerr << "error: " << e.what() << "\n";
    rc = 4;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    rc = 1;
  }
  if (xo.stats) program.print_stats();
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  // The OpenXR loader writes its own errors to stderr (five lines when no runtime is installed)
  // before semcage says what is missing and what to do; XR_LOADER_DEBUG=error brings them back.
  ::setenv("XR_LOADER_DEBUG", "none", 0);
  CLI::App app{"semcage-vr: reshape annotated 3D models through their cage in VR, with hand tracking (OpenXR)"};
  vr::SceneOptions so;
  vr::XrOptions xo;
  std::string session;
  bool coordinates_given = false;
  std::string binding = "auto";
  add_scene_options(app, so, session, coordinates_given);
  add_sound_options(app, so);
  add_xr_options(app, xo, binding);
  CLI11_PARSE(app, argc, argv);
  if (const int rc = complete_inputs(so, session, coordinates_given)) return rc;
  xo.binding = binding == "egl"    ? vr::XrOptions::Binding::Egl
               : binding == "xlib" ? vr::XrOptions::Binding::Xlib
                                   : vr::XrOptions::Binding::Auto;

  std::unique_ptr<vr::Scene> scene;
  try {
    scene = std::make_unique<vr::Scene>(so);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  if (!scene->start_voice()) return 2;

  int rc = run_session(xo, *scene);  // the session, the swapchains and the GL context are gone here
  // The user's work is kept whatever happened to the session (nothing to write when VR never
  // started and no script edited the model).
  const bool started = rc == 0 || rc == 1 || scene->session().history_position() > 0;
  if (started && !scene->finish() && rc == 0) rc = 2;
  return rc;
}
