// Drives the real editor window under Xvfb with synthetic X input (xdotool): hover the index
// finger, say "select" (the key), drag it, save. The saved mesh must equal what the equivalent
// edit script produces, and the drag must move the finger the way the mouse went.
#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <tuple>
#include <nlohmann/json.hpp>

#include "semcage/core/cage_check.h"
#include "semcage/io/mesh_io.h"
#include "semcage/io/project.h"
#include "semcage/io/session_file.h"
#include "test_support.h"
#include "semcage/view/camera.h"
#if SEMCAGE_HAVE_VOICE
#include "../../chimes.h"
#include "../../voice/speech_corpus.h"
#include "semcage/voice/adaptation.h"
#endif

namespace semcage {
namespace {

int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

bool have(const char* tool) { return sh(std::string("command -v ") + tool + " >/dev/null 2>&1") == 0; }

#if SEMCAGE_HAVE_VOICE
std::string window_sound_args(const std::string& dir) { return " --no-sound --sound-out '" + dir + "/chimes.wav'"; }
#else
std::string window_sound_args(const std::string&) { return ""; }
#endif

}  // namespace

TEST(EditorWindow, HoverSelectDragSaveUnderXvfb) {
  SEMCAGE_REQUIRE_SEED();
  ASSERT_TRUE(have("Xvfb") && have("xdotool")) << "Xvfb and xdotool are needed (scripts/setup.sh installs them)";
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("semcage-window-" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(dir);
  const std::string mesh = test::seed_path("hand.obj"), cage = test::seed_path("hand_cage.obj"),
                    ann = test::seed_path("hand.triant"), out = dir + "/out.obj";

  // Where the index finger is on screen: the editor frames the mesh with yaw 0, pitch 0.
  const int W = 1280, H = 720;
  const io::Project p = io::load_project({mesh, cage, ann, ""});
  view::OrbitCamera cam;
  cam.frame(p.mesh.V);
  const Part* index = nullptr;
  for (const auto& part : p.parts.parts)
    if (part.tag == "Index finger") index = &part;
  ASSERT_NE(index, nullptr);
  // A visible face of the finger, near its middle, away from the panels on the left.
  Eigen::Vector2d target(-1, -1);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const int v : index->vertices) centroid += p.mesh.V.row(v).transpose();
  centroid /= static_cast<double>(index->vertices.size());
  double best = 1e300;
  for (const int f : index->triangles) {
    const Eigen::Vector3d c =
        (p.mesh.V.row(p.mesh.F(f, 0)) + p.mesh.V.row(p.mesh.F(f, 1)) + p.mesh.V.row(p.mesh.F(f, 2))).transpose() / 3;
    if ((c - centroid).norm() > best) continue;
    if (view::occluded(cam.eye(), c, 1e-6, p.mesh.V, p.mesh.F)) continue;
    const Eigen::Vector4d clip = cam.projection(double(W) / H) * cam.view() * c.homogeneous();
    const Eigen::Vector2d px((clip.x() / clip.w() + 1) * 0.5 * W, (1 - clip.y() / clip.w()) * 0.5 * H);
    // The finger's surface, not a control point drawn in front of it (spheres of 2 % of the
    // diagonal), all around the pixel, so rounding and the 1-pixel nudge below change nothing.
    bool finger_all_around = true;
    for (int dx = -4; dx <= 4 && finger_all_around; dx += 2)
      for (int dy = -4; dy <= 4 && finger_all_around; dy += 2) {
        const view::Ray ray = view::pixel_ray(cam.view(), cam.projection(double(W) / H), std::round(px.x()) + dx,
                                              std::round(px.y()) + dy, W, H);
        const view::Pick hit = view::pick(ray, p.cage.V, 0.02 * bounding_box_diagonal(p.mesh.V), p.mesh.V, p.mesh.F);
        finger_all_around = hit.kind == view::Pick::Kind::Face &&
                            std::binary_search(index->triangles.begin(), index->triangles.end(), hit.index);
      }
    if (!finger_all_around) continue;
    if (px.x() < 400 || px.y() > 500) continue;  // the panels
    best = (c - centroid).norm();
    target = px;
  }
  ASSERT_GT(target.x(), 0) << "no visible index-finger pixel";
  const int x = static_cast<int>(std::lround(target.x())), y = static_cast<int>(std::lround(target.y()));

  const std::string script = dir + "/drive.sh";
  std::ofstream(script)
      << "set -e\n"
      << SEMCAGE_EDITOR << " '" << mesh << "' '" << cage << "' -a '" << ann << "' -o '" << out << "' --width " << W
      << " --height " << H << " --autosave-dir '" << dir << "' &\n"
      << "pid=$!\n"
      << "for i in $(seq 100); do xdotool search --name '^semcage$' >/dev/null 2>&1 && break; sleep 0.2; done\n"
      << "sleep 1\n"
      << "xdotool mousemove " << x << " " << y << "; sleep 0.5\n"
      << "xdotool mousemove " << x + 1 << " " << y << "; sleep 0.5\n"
      << "xdotool key s; sleep 0.5\n"
      << "xdotool mousedown 1; sleep 0.3\n"
      << "for i in $(seq 1 10); do xdotool mousemove $((" << x + 1 << "+i*8)) " << y << "; sleep 0.05; done\n"
      << "sleep 0.3; xdotool mouseup 1; sleep 0.5\n"
      << "xdotool key ctrl+s; sleep 1\n"
      << "xdotool key Escape\n"
      << "wait $pid\n";
  ASSERT_EQ(sh("timeout 120 " + test::with_xvfb(std::to_string(W) + "x" + std::to_string(H) + "x24") + "bash " +
               script + " > " + dir + "/log.txt 2>&1"),
            0)
      << std::ifstream(dir + "/log.txt").rdbuf();

  // The session saved beside the mesh says what happened, in the command language.
  const auto session = nlohmann::json::parse(std::ifstream(out + ".semcage"));
  const auto& history = session["history"];
  ASSERT_EQ(history.size(), 2u) << history.dump();  // load, then one drag = one edit
  const std::string drag = history[1]["label"];
  ASSERT_EQ(drag.rfind("translate ", 0), 0u) << drag;
  Eigen::Vector3d d;
  std::sscanf(drag.c_str(), "translate %lf %lf %lf", &d.x(), &d.y(), &d.z());
  // Dragging 80 pixels to the right moves along the camera's right axis (+x at yaw 0).
  EXPECT_GT(d.x(), 0.0);
  EXPECT_LT(std::abs(d.y()) + std::abs(d.z()), 1e-6 * d.x());
  const std::vector<int> selection = session["selection"];
  {
    EditSession check(p.mesh, p.cage, p.weights.W, p.parts);
    EXPECT_EQ(selection, check.control_points_of(check.resolve_part("Index finger", "", 0)))
        << "hovering the finger and pressing s must select the finger's control points";
  }

  // The same edit through the CLI.
  const std::string ref = dir + "/ref.obj";
  std::ofstream(dir + "/same.script") << "select part \"Index finger\"\n" << drag << "\n";
  ASSERT_EQ(sh(std::string(SEMCAGE_CLI) + " edit '" + mesh + "' '" + cage + "' -a '" + ann + "' -s " + dir +
               "/same.script -o " + ref + " > /dev/null 2>&1"),
            0);
  const Mesh got = io::read_mesh(out), want = io::read_mesh(ref);
  EXPECT_LT((got.V - want.V).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT((got.V - p.mesh.V).rowwise().norm().maxCoeff(), 1e-3);
  std::filesystem::remove_all(dir);
}

// --capture writes the window as drawn, panels included, and closes it.
TEST(EditorWindow, TheWindowIsCapturedWithItsPanels) {
  ASSERT_TRUE(have("Xvfb")) << "Xvfb is needed (scripts/setup.sh installs it)";
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("semcage-capture-" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(dir);
  const std::string sample = SEMCAGE_SAMPLE_DIR, png = dir + "/w.png";
  ASSERT_EQ(
      sh("timeout 60 " + test::with_xvfb("1024x600x24") + std::string(SEMCAGE_EDITOR) + " '" + sample +
         "/critter.off' '" + sample + "/critter_cage.off' -a '" + sample + "/critter.triant' --autosave-dir '" + dir +
         "' --width 1024 --height 600 --capture " + png + " --capture-after 0.5 > " + dir + "/log.txt 2>&1"),
      0)
      << std::ifstream(dir + "/log.txt").rdbuf();
  std::ifstream in(png, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 24u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  const auto be32 = [&](std::size_t at) {
    return (std::uint32_t(std::uint8_t(bytes[at])) << 24) | (std::uint32_t(std::uint8_t(bytes[at + 1])) << 16) |
           (std::uint32_t(std::uint8_t(bytes[at + 2])) << 8) | std::uint32_t(std::uint8_t(bytes[at + 3]));
  };
  EXPECT_EQ(be32(16), 1024u);  // IHDR: the window's framebuffer
  EXPECT_EQ(be32(20), 600u);
  // A cleared frame compresses to a few kilobytes; the model, the cage and the panels' text do not.
  EXPECT_GT(bytes.size(), 30000u);
  std::filesystem::remove_all(dir);
}

TEST(EditorWindow, ReplayedHandsEditTheModelUnderXvfb) {
  ASSERT_TRUE(have("Xvfb") && have("xdotool")) << "Xvfb and xdotool are needed (scripts/setup.sh installs them)";
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("semcage-hands-" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(dir);
  const std::string sample = SEMCAGE_SAMPLE_DIR, mesh = sample + "/critter.off", cage = sample + "/critter_cage.off",
                    ann = sample + "/critter.triant", out = dir + "/out.obj", hands = dir + "/demo.hands";
  ASSERT_EQ(sh(std::string(SEMCAGE_CLI) + " gestures demo -o " + hands + " > /dev/null 2>&1"), 0);
  // The stream plays at twice its speed (about 4.6 s); the window saves once it is over.
  const std::string script = dir + "/drive.sh";
  std::ofstream(script)
      << "set -e\n"
      << SEMCAGE_EDITOR << " '" << mesh << "' '" << cage << "' -a '" << ann << "' -o '" << out << "' --hands '" << hands
      << "' --hands-speed 2 --autosave-dir '" << dir << "'" << window_sound_args(dir) << " &\n"
      << "pid=$!\n"
      << "for i in $(seq 100); do xdotool search --name '^semcage$' >/dev/null 2>&1 && break; sleep 0.2; done\n"
      << "sleep 9\n"
      << "xdotool key ctrl+s; sleep 1\n"
      << "xdotool key Escape\n"
      << "wait $pid\n";
  ASSERT_EQ(sh("timeout 120 " + test::with_xvfb("1280x720x24") + "bash " + script + " > " + dir + "/log.txt 2>&1"), 0)
      << std::ifstream(dir + "/log.txt").rdbuf();

  // The gestures' edits, as `semcage gestures replay` makes them from the same stream.
  const auto session = nlohmann::json::parse(std::ifstream(out + ".semcage"));
  const auto& history = session["history"];
  ASSERT_EQ(history.size(), 3u) << history.dump();  // load, the drag, the rotation
  const std::string ref_script = dir + "/ref.script", ref = dir + "/ref.obj";
  ASSERT_EQ(sh(std::string(SEMCAGE_CLI) + " gestures replay " + hands + " '" + mesh + "' '" + cage + "' -a '" + ann +
               "' --script-out " + ref_script + " -o " + ref + " > /dev/null 2>&1"),
            0);
  std::ifstream in(ref_script);
  std::string line;
  std::vector<std::string> edits;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') edits.push_back(line);
  ASSERT_EQ(edits.size(), 2u);
  EXPECT_EQ(history[1]["label"], edits[0]);
  EXPECT_EQ(history[2]["label"], edits[1]);
  const Mesh got = io::read_mesh(out), want = io::read_mesh(ref);
  EXPECT_LT((got.V - want.V).cwiseAbs().maxCoeff(), 1e-12);
  const Mesh rest = io::read_mesh(mesh);
  EXPECT_GT((got.V - rest.V).rowwise().norm().maxCoeff(), 1e-2);
#if SEMCAGE_HAVE_VOICE
  expect_demo_chimes(dir + "/chimes.wav");  // the window acknowledged the three gestures too
#endif
  std::filesystem::remove_all(dir);
}

// A saved session alone reopens its model, with the coordinates it was edited with: the picture
// is the one of its inputs loaded with those coordinates and edited the same way, and not the
// one mean value coordinates give; asking for other coordinates is refused, saying which.
TEST(EditorSession, ASessionAloneReopensWithItsInputsAndCoordinates) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("semcage-reopen-" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(dir);
  const std::string sample = SEMCAGE_SAMPLE_DIR, session = dir + "/s.semcage", script = dir + "/edit.script";
  const io::ProjectPaths paths{sample + "/critter.off", sample + "/critter_cage.off", sample + "/critter.triant", ""};
  std::ofstream(script) << "level 2\nselect part Snout\nscale 1.4 selection\ntranslate 0 0.2 0.3\n";
  {
    io::LoadOptions green;
    green.coordinates = io::CoordinateType::Green;
    const io::Project p = io::load_project(paths, green);
    const auto s = io::make_session(p);
    io::run_script(*s, p, script);
    io::write_session(session, io::capture_session(*s, p));
  }
  const std::string editor = std::string(SEMCAGE_EDITOR) + " ",
                    inputs = "'" + paths.mesh + "' '" + paths.cage + "' -a '" + paths.annotations + "' ";
  const auto png = [&](const std::string& args, const std::string& name) {
    const int rc = sh(editor + args + " --width 320 --height 240 --screenshot " + dir + "/" + name + ".png 2> " + dir +
                      "/" + name + ".txt");
    std::stringstream out;
    out << std::ifstream(dir + "/" + name + ".txt").rdbuf();
    std::stringstream image;
    image << std::ifstream(dir + "/" + name + ".png", std::ios::binary).rdbuf();
    return std::make_tuple(rc, out.str(), image.str());
  };
  const auto [rc, log, reopened] = png("--session " + session, "reopened");
  ASSERT_EQ(rc, 0) << log;
  const auto [rc_green, log_green, green] = png(inputs + "--coordinates green -s " + script, "green");
  const auto [rc_mvc, log_mvc, mvc] = png(inputs + "-s " + script, "mvc");
  ASSERT_EQ(rc_green, 0) << log_green;
  ASSERT_EQ(rc_mvc, 0) << log_mvc;
  ASSERT_FALSE(reopened.empty());
  EXPECT_TRUE(reopened == green) << "the reopened session's picture differs from its edit with Green coordinates";
  EXPECT_FALSE(reopened == mvc) << "Green and mean value coordinates gave the same picture: the test shows nothing";

  const auto [rc_wrong, log_wrong, wrong] = png("--coordinates mvc --session " + session, "wrong");
  EXPECT_NE(rc_wrong, 0);
  EXPECT_NE(log_wrong.find(session + ": was edited with Green coordinates"), std::string::npos) << log_wrong;
  EXPECT_NE(log_wrong.find("--coordinates green"), std::string::npos) << log_wrong;
  std::filesystem::remove_all(dir);
}

#if SEMCAGE_HAVE_CAGE
// A mesh without a cage: --auto-cage makes one (the Cage panel's button runs the same code) and
// the editor goes on with it.
TEST(EditorCage, AMeshWithoutACageGetsOneThatEnclosesIt) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("semcage-autocage-" + std::to_string(getpid()))).string();
  std::filesystem::remove_all(dir);
  const std::string sample = SEMCAGE_SAMPLE_DIR;
  ASSERT_EQ(sh(std::string(SEMCAGE_EDITOR) + " '" + sample + "/critter.off' -a '" + sample +
               "/critter.triant' --auto-cage 40 --autosave-dir '" + dir + "' --screenshot '" + dir + "/c.png' 2> '" +
               dir + ".log'"),
            0)
      << std::ifstream(dir + ".log").rdbuf();
  const std::string cage_path = dir + "/cages/critter-cage40.off";
  ASSERT_TRUE(std::filesystem::exists(cage_path)) << std::ifstream(dir + ".log").rdbuf();
  const Mesh cage = io::read_mesh(cage_path), mesh = io::read_mesh(sample + "/critter.off");
  EXPECT_EQ(cage.num_vertices(), 40);
  EXPECT_TRUE(check_cage(cage).ok());
  EXPECT_TRUE(check_enclosure(mesh.V, cage).outside.empty());
  EXPECT_TRUE(std::filesystem::exists(dir + "/c.png"));
  std::filesystem::remove_all(dir);
  std::filesystem::remove(dir + ".log");
}
#endif

#if SEMCAGE_HAVE_VOICE
// The demo session's three gestures, each acknowledged by the chime (chimes.h), headless.
TEST(EditorHands, EveryGestureIsAcknowledgedByTheChime) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("semcage-chime-" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(dir);
  const std::string sample = SEMCAGE_SAMPLE_DIR, hands = dir + "/demo.hands", wav = dir + "/chimes.wav";
  ASSERT_EQ(sh(std::string(SEMCAGE_CLI) + " gestures demo -o " + hands + " > /dev/null 2>&1"), 0);
  ASSERT_EQ(sh(std::string(SEMCAGE_EDITOR) + " '" + sample + "/critter.off' '" + sample + "/critter_cage.off' -a '" +
               sample + "/critter.triant' --hands " + hands + " --sound-out " + wav + " --screenshot " + dir +
               "/h.png 2> " + dir + "/log.txt"),
            0)
      << std::ifstream(dir + "/log.txt").rdbuf();
  expect_demo_chimes(wav);
  EXPECT_GT(voice::read_wav(wav).seconds(), 9.0);  // the whole stream, about 9.2 s
  std::stringstream log;
  log << std::ifstream(dir + "/log.txt").rdbuf();
  EXPECT_NE(log.str().find("gestures acknowledged: 3"), std::string::npos) << log.str();
  std::filesystem::remove_all(dir);
}

// Speech made here with espeak-ng and sox, as the voice suite does: nothing is recorded in the
// repository. "level two" has no sibilant, which espeak renders too faintly (docs/voice.md).
std::string spoken(const std::string& dir, const std::string& text) {
  const std::string raw = dir + "/raw.wav", wav = dir + "/" + std::to_string(std::hash<std::string>{}(text)) + ".wav";
  if (sh("espeak-ng -w " + raw + " '" + text + "' && sox -R " + raw + " -r 16000 -c 1 " + wav + " pad 0.5 1.5") != 0)
    return "";
  return wav;
}

TEST(EditorVoice, ARecordingsCommandsRunHeadlessAndInTheWindow) {
  ASSERT_TRUE(have("espeak-ng") && have("sox")) << "espeak-ng and sox are needed (scripts/setup.sh installs them)";
  ASSERT_TRUE(have("Xvfb") && have("xdotool")) << "Xvfb and xdotool are needed";
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("semcage-voice-" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(dir);
  const std::string sample = SEMCAGE_SAMPLE_DIR, inputs = "'" + sample + "/critter.off' '" + sample +
                                                          "/critter_cage.off' -a '" + sample + "/critter.triant'";
  const std::string wav = spoken(dir, "level two");
  ASSERT_FALSE(wav.empty());

  // Headless: the commands are run before the picture, and named on stderr.
  ASSERT_EQ(sh(std::string(SEMCAGE_EDITOR) + " " + inputs + " --voice-wav " + wav + " --screenshot " + dir +
               "/v.png 2> " + dir + "/headless.txt"),
            0)
      << std::ifstream(dir + "/headless.txt").rdbuf();
  std::stringstream log;
  log << std::ifstream(dir + "/headless.txt").rdbuf();
  EXPECT_NE(log.str().find("voice: level 2"), std::string::npos) << log.str();

  // The window: the recording plays in real time; the saved session is at level 2.
  const std::string out = dir + "/out.obj", script = dir + "/drive.sh";
  std::ofstream(script)
      << "set -e\n"
      << SEMCAGE_EDITOR << " " << inputs << " -o '" << out << "' --voice-wav " << wav << " --autosave-dir '" << dir
      << "' &\n"
      << "pid=$!\n"
      << "for i in $(seq 100); do xdotool search --name '^semcage$' >/dev/null 2>&1 && break; sleep 0.2; done\n"
      << "sleep 5\n"
      << "xdotool key ctrl+s; sleep 1\n"
      << "xdotool key Escape\n"
      << "wait $pid\n";
  ASSERT_EQ(sh("timeout 120 " + test::with_xvfb("1280x720x24") + "bash " + script + " > " + dir + "/log.txt 2>&1"), 0)
      << std::ifstream(dir + "/log.txt").rdbuf();
  const auto session = nlohmann::json::parse(std::ifstream(out + ".semcage"));
  EXPECT_EQ(session["level"], 2) << session.dump();
  std::filesystem::remove_all(dir);
}

// The Voice panel's enrolment, in the window: the sentences are read (here from a recording of
// espeak-ng reading them), the model is adapted into the state directory, and voice commands go
// on with it; a later run finds it there and says so.
TEST(EditorVoice, TheWindowsEnrolmentAdaptsTheCommandsThatFollow) {
  ASSERT_TRUE(have("espeak-ng") && have("sox")) << "espeak-ng and sox are needed (scripts/setup.sh installs them)";
  ASSERT_TRUE(have("Xvfb") && have("xdotool")) << "Xvfb and xdotool are needed";
  if (!have("bw") && !std::filesystem::exists("/usr/lib/sphinxtrain/bw") && !std::getenv("SEMCAGE_SPHINXTRAIN_DIR"))
    GTEST_SKIP() << "enrolment needs sphinxtrain (apt-get install sphinxtrain sphinxbase-utils pocketsphinx)";
  voice::test::TempDir tmp;
  const std::string dir = tmp.path(), state = dir + "/state";
  const auto clips = voice::test::synthesize({{"en-us", 160}}, voice::enrolment_prompts(), dir);
  std::vector<const voice::Pcm*> seq;
  for (const auto& c : clips[0]) seq.push_back(&c);
  const std::string reading = dir + "/reading.wav";
  voice::write_wav(reading, voice::test::make_stream(seq, 1.2, std::numeric_limits<double>::infinity(), 1u).pcm);
  const std::string wav = spoken(dir, "level two");
  ASSERT_FALSE(wav.empty());
  const std::string sample = SEMCAGE_SAMPLE_DIR, inputs = "'" + sample + "/critter.off' '" + sample +
                                                          "/critter_cage.off' -a '" + sample + "/critter.triant'";
  const std::string out = dir + "/out.obj", script = dir + "/drive.sh", enrolment = state + "/voice-enrolment";
  std::ofstream(script)
      << "set -e\n"
      << SEMCAGE_EDITOR << " " << inputs << " -o '" << out << "' --autosave-dir '" << state << "' --voice-wav " << wav
      << " --voice-enrol --voice-enrol-wav " << reading << " &\n"
      << "pid=$!\n"
      << "for i in $(seq 100); do xdotool search --name '^semcage$' >/dev/null 2>&1 && break; sleep 0.2; done\n"
      << "for i in $(seq 240); do [ -f '" << enrolment << "/means' ] && break; sleep 0.5; done\n"
      << "sleep 6\n"  // the command's recording, in real time, with the enrolment
      << "xdotool key ctrl+s; sleep 1\n"
      << "xdotool key Escape\n"
      << "wait $pid\n";
  ASSERT_EQ(sh("timeout 240 " + test::with_xvfb("1280x720x24") + "bash " + script + " > " + dir + "/log.txt 2>&1"), 0)
      << std::ifstream(dir + "/log.txt").rdbuf();
  ASSERT_TRUE(std::filesystem::exists(enrolment + "/means")) << std::ifstream(dir + "/log.txt").rdbuf();
  EXPECT_NO_THROW(voice::check_adaptation(enrolment));
  const auto session = nlohmann::json::parse(std::ifstream(out + ".semcage"));
  EXPECT_EQ(session["level"], 2) << session.dump();

  // The next run (headless) finds the enrolment in the state directory and decodes with it.
  ASSERT_EQ(sh(std::string(SEMCAGE_EDITOR) + " " + inputs + " --autosave-dir '" + state + "' --voice-wav " + wav +
               " --screenshot " + dir + "/v.png 2> " + dir + "/headless.txt"),
            0)
      << std::ifstream(dir + "/headless.txt").rdbuf();
  std::stringstream log;
  log << std::ifstream(dir + "/headless.txt").rdbuf();
  EXPECT_NE(log.str().find("voice: with the enrolment in " + enrolment), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("voice: level 2"), std::string::npos) << log.str();
  // Headless, there is no panel to read from: one message naming the way that works.
  ASSERT_NE(sh(std::string(SEMCAGE_EDITOR) + " " + inputs + " --autosave-dir '" + state +
               "' --voice-enrol --screenshot " + dir + "/e.png 2> " + dir + "/enrol.txt"),
            0);
  std::stringstream enrol_log;
  enrol_log << std::ifstream(dir + "/enrol.txt").rdbuf();
  EXPECT_NE(enrol_log.str().find("semcage-voice --enrol"), std::string::npos) << enrol_log.str();
}
#endif

}  // namespace semcage
