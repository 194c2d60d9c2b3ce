// semcage-editor: the desktop editor (GLFW + OpenGL 3.3 + Dear ImGui), and headless screenshots.
#include <CLI/CLI.hpp>

#include <iostream>

#include "common/load_options.h"
#include "options.h"

namespace {

using namespace semcage;
using namespace semcage::editor;

// What to load and what to run on it: the inputs, the coordinates, a session, a script, hands.
void add_model_options(CLI::App& app, Options& o) {
  app::add_load_options(app, o.paths, o.load, &o.coordinates_given);
  app.add_option("-s,--script", o.script, "edit script to run after loading")->check(CLI::ExistingFile);
  app.add_option("-o,--output", o.output, "where Ctrl+S saves the deformed mesh (a session is saved beside it)");
  app::add_session_option(app, o.session);
  app.add_option("--autosave-dir", o.autosave_dir,
                 "where autosaves, made cages and the voice enrolment go (default ~/.local/state/semcage)");
  app.add_option("--hands", o.hands, "replay a recorded hand stream: its gestures edit the model")
      ->check(CLI::ExistingFile);
  app.add_option("--hands-time", o.hands_time, "headless: replay the hands up to this many seconds")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--hands-speed", o.hands_speed, "hand replay speed")->check(CLI::PositiveNumber);
  app.add_option("--auto-cage", o.auto_cage, "without a cage: make one with this many vertices")
      ->check(CLI::Range(4, 5000));
}

// What the picture (headless) or the window shows, and how.
void add_view_options(CLI::App& app, Options& o) {
  app.add_option("--screenshot", o.screenshot, "render headless (EGL, no window) to this PNG and exit");
  app.add_option("--capture", o.capture,
                 "window: write the window, panels included, to this PNG after --capture-after s, and close");
  app.add_option("--capture-after", o.capture_after, "seconds after the window opened (default 2)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--width", o.width, "image or window width")->check(CLI::Range(16, 8192));
  app.add_option("--height", o.height, "image or window height")->check(CLI::Range(16, 8192));
  app.add_option("--yaw", o.yaw_deg, "camera yaw in degrees");
  app.add_option("--pitch", o.pitch_deg, "camera pitch in degrees");
  app.add_option("--zoom", o.zoom, "zoom factor (> 1 nearer)")->check(CLI::PositiveNumber);
  app.add_option("-l,--level", o.level, "hierarchy level to show");
  app.add_option("--heat-map", o.heat_map, "show this control point's weights");
  app.add_option("--point-size", o.point_size, "control point radius, fraction of the diagonal")
      ->check(CLI::PositiveNumber);
  app.add_flag("--hide-cage", o.hide_cage, "do not draw the cage");
  app.add_flag("--hide-control-points", o.hide_points, "do not draw the control points");
  app.add_option("--hover-part", o.hover_part, "headless: render as if the pointer were over this part");
  app.add_option("--msaa", o.msaa, "window multisampling (samples; default 4 on a GPU, 0 with a software renderer)")
      ->check(CLI::Range(0, 16));
}

// Sound and voice: the gestures' acknowledgements, voice commands, the voice enrolment.
void add_sound_options(CLI::App& app, Options& o) {
  app.add_flag("--no-sound", o.no_sound, "no acknowledgement sound when a gesture engages");
  app.add_option("--sound-out", o.sound_out,
                 "write the gestures' acknowledgement sounds to this WAV (at exit; headless: after --hands-time)");
  app.add_flag("--voice", o.voice, "voice commands from the microphone (always listening)");
  app.add_flag("--push-to-talk", o.push_to_talk, "voice commands only while V is held (implies --voice)");
  app.add_option("--voice-wav", o.voice_wav, "voice commands from a WAV file, at its own pace")
      ->check(CLI::ExistingFile);
  app.add_option("--voice-adaptation", o.voice_adaptation, "your voice's enrolment, written by semcage-voice --enrol")
      ->check(CLI::ExistingPath);
  app.add_flag("--voice-enrol", o.voice_enrol,
               "open reading the enrolment sentences (the Voice panel's 'enrol my voice')");
  app.add_option("--voice-enrol-wav", o.voice_enrol_wav,
                 "the enrolment reads this recording of its sentences, not the microphone")
      ->check(CLI::ExistingFile);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"semcage-editor: see and edit annotated shapes through their cage"};
  add_model_options(app, o);
  add_view_options(app, o);
  add_sound_options(app, o);
  CLI11_PARSE(app, argc, argv);
  if (!o.screenshot.empty()) {
    if (o.session.empty() && (o.paths.mesh.empty() || (o.paths.cage.empty() && o.auto_cage == 0))) {
      std::cerr << "error: --screenshot needs a mesh and a cage (or --auto-cage N, or --session FILE)\n";
      return 2;
    }
    return run_headless(o);
  }
  return run_window(o);
}
