// semcage-vr end to end, against the scripted OpenXR test runtime (tools/xr_test_runtime):
// the real loader, the real app binary, a script of head and hands, and the runtime's log of
// what the app did. The edits are checked against the command line's replay of the same hand
// stream (`semcage gestures replay`) and against the equivalent edit script.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "semcage/core/edit_session.h"
#include "../gestures/gesture_scenarios.h"
#include "../test_support.h"
#include "semcage/gestures/demo_sequences.h"
#include "semcage/gestures/gesture_edits.h"
#include "semcage/gestures/hand_stream.h"
#include "semcage/io/mesh_io.h"
#include "semcage/io/project.h"
#include "semcage/io/session_file.h"
#include "semcage/view/camera.h"
#if SEMCAGE_VR_VOICE
#include "../chimes.h"
#include "../voice/speech_corpus.h"
#include "semcage/voice/adaptation.h"
#endif

namespace semcage {
namespace {

namespace fs = std::filesystem;

struct ProcessRun {
  int status = -1;  ///< exit status; 128 + signal when the program was killed
  std::string out;  ///< stdout and stderr together
};

std::string sh_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

ProcessRun shell(const std::string& command) {
  ProcessRun r;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int rc = pclose(p);
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + (WIFSIGNALED(rc) ? WTERMSIG(rc) : 0);
  return r;
}

std::string sample(const char* file) { return std::string(SEMCAGE_SAMPLE_DIR) + "/" + file; }
std::string seed(const char* file) { return std::string(SEMCAGE_SEED_DIR) + "/" + file; }
std::string critter_args() {
  return sh_quote(sample("critter.off")) + " " + sh_quote(sample("critter_cage.off")) + " -a " +
         sh_quote(sample("critter.triant"));
}

class TempDir {
public:
  TempDir() {
    path_ = fs::temp_directory_path() / ("semcage-vr-" + std::to_string(::getpid()) + "-" + std::to_string(counter_++));
    fs::create_directories(path_);
  }
  ~TempDir() {
    if (!::testing::Test::HasFailure()) fs::remove_all(path_);
  }
  std::string file(const std::string& name, const std::string& content = "") const {
    const std::string p = (path_ / name).string();
    if (!content.empty()) std::ofstream(p) << content;
    return p;
  }

private:
  fs::path path_;
  static inline int counter_ = 0;
};

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif

/// Under AddressSanitizer: the leak reports in `out` but Mesa's. Mesa's software driver
/// (swrast_dri.so, unloaded by eglTerminate) leaves two 56-byte blocks once it has rendered into
/// the eyes' images (gdb puts every 56-byte calloc of the run in swrast_dri.so); LeakSanitizer's
/// fast unwinder cannot walk that code (no frame pointers), so the report shows calloc and one
/// bogus frame, which no suppression can match. Anything else is ours and is reported.
std::string unexpected_leaks(const std::string& out) {
  std::istringstream in(out);
  std::string unexpected, header, line;
  std::vector<std::string> frames;
  auto close = [&] {
    if (header.empty()) return;
    const bool mesa =
        header.rfind("Indirect leak of 56 byte(s) in 1 object(s)", 0) == 0 && frames.size() == 2 &&
        frames[0].find("calloc") != std::string::npos &&
        (frames[1].find("libubsan") != std::string::npos || frames[1].find("<unknown module>") != std::string::npos);
    if (!mesa) {
      unexpected += header + "\n";
      for (const auto& f : frames) unexpected += f + "\n";
    }
    header.clear();
    frames.clear();
  };
  while (std::getline(in, line)) {
    if (line.find(" leak of ") != std::string::npos && line.find("allocated from") != std::string::npos) {
      close();
      header = line;
    } else if (!header.empty() && line.rfind("    #", 0) == 0) {
      frames.push_back(line);
    } else {
      close();
    }
  }
  close();
  return unexpected;
}

/// Runs semcage-vr against the test runtime with `script`, logging to `log`. Under
/// AddressSanitizer, leaks do not change its status; the caller's test fails on any but Mesa's.
ProcessRun run_vr(const std::string& args, const std::string& script, const std::string& log,
                  const std::string& runtime_json = SEMCAGE_XR_TEST_RUNTIME_JSON, const std::string& prefix = "") {
  const ProcessRun r =
      shell("env XR_RUNTIME_JSON=" + sh_quote(runtime_json) + " SEMCAGE_XR_SCRIPT=" + sh_quote(script) +
            " SEMCAGE_XR_LOG=" + sh_quote(log) + (kAddressSanitizer ? " LSAN_OPTIONS=exitcode=0 " : " ") + prefix +
            sh_quote(SEMCAGE_VR) + " " + args);
  if (kAddressSanitizer) {
    const std::string leaks = unexpected_leaks(r.out);
    EXPECT_TRUE(leaks.empty()) << "LeakSanitizer:\n" << leaks << "\n" << r.out;
  }
  return r;
}

/// The runtime's log, parsed.
struct XrLog {
  struct View {
    int swapchain = -1, image = -1;
    std::array<int, 4> rect{};
    long drawn = -1;
    std::string hash;
  };
  struct Frame {
    long index = -1;
    long long time = 0;
    int render = 0, hands = 0, layers = 0;
    std::vector<View> views;
    long app_cpu_us = -1;
  };
  std::vector<std::string> lines, states, errors;
  std::vector<Frame> frames;

  bool has(const std::string& prefix) const {
    for (const auto& l : lines)
      if (l.rfind(prefix, 0) == 0) return true;
    return false;
  }
  std::size_t position(const std::string& prefix) const {
    for (std::size_t k = 0; k < lines.size(); ++k)
      if (lines[k].rfind(prefix, 0) == 0) return k;
    return lines.size();
  }
};

XrLog read_log(const std::string& path) {
  XrLog log;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    log.lines.push_back(line);
    std::istringstream w(line);
    std::string key;
    w >> key;
    if (key == "state") {
      std::string s;
      w >> s;
      log.states.push_back(s);
    } else if (key == "error") {
      log.errors.push_back(line);
    } else if (key == "frame" && line.find("discarded") == std::string::npos) {
      XrLog::Frame f;
      w >> f.index;
      for (std::string k; w >> k;) {
        if (k == "time")
          w >> f.time;
        else if (k == "render")
          w >> f.render;
        else if (k == "hands")
          w >> f.hands;
        else if (k == "layers")
          w >> f.layers;
        else if (k == "view") {
          XrLog::View v;
          int index = 0;
          w >> index;
          f.views.push_back(v);
        } else if (k == "swapchain")
          w >> f.views.back().swapchain;
        else if (k == "image")
          w >> f.views.back().image;
        else if (k == "rect")
          w >> f.views.back().rect[0] >> f.views.back().rect[1] >> f.views.back().rect[2] >> f.views.back().rect[3];
        else if (k == "drawn")
          w >> f.views.back().drawn;
        else if (k == "hash")
          w >> f.views.back().hash;
        else if (k == "app-cpu-us")
          w >> f.app_cpu_us;
      }
      log.frames.push_back(f);
    }
  }
  return log;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : " ") + x;
  return s;
}

/// The frames as the headset would give them: values rounded to float (OpenXR's type) and
/// times to whole nanoseconds after 1 s (XrTime), so that the app reading them back from the
/// runtime sees exactly what the command line reads from the stream.
std::vector<gestures::TrackingFrame> as_xr(std::vector<gestures::TrackingFrame> frames) {
  // Through a volatile float: GCC 12 at -O2 (its SLP vectoriser) drops the rounding of
  // double(float(x)) for neighbouring values, e.g. a joint's x and y (seen with Debian's 12.2).
  auto f = [](double v) {
    volatile float rounded = static_cast<float>(v);
    return static_cast<double>(rounded);
  };
  auto v3 = [&](Eigen::Vector3d& p) {
    for (int k = 0; k < 3; ++k) p[k] = f(p[k]);
  };
  auto q4 = [&](Eigen::Quaterniond& q) { q = Eigen::Quaterniond(f(q.w()), f(q.x()), f(q.y()), f(q.z())); };
  for (auto& fr : frames) {
    fr.t = static_cast<double>(std::llround((fr.t + 1.0) * 1e9)) / 1e9;
    v3(fr.view.position);
    q4(fr.view.orientation);
    fr.view.angle_left = f(fr.view.angle_left);
    fr.view.angle_right = f(fr.view.angle_right);
    fr.view.angle_up = f(fr.view.angle_up);
    fr.view.angle_down = f(fr.view.angle_down);
    for (auto* h : {&fr.left, &fr.right})
      for (auto& j : h->joints) {
        v3(j.position);
        q4(j.orientation);
        j.radius = f(j.radius);
      }
  }
  return frames;
}

std::string write_stream(const TempDir& dir, const std::vector<gestures::TrackingFrame>& frames) {
  const std::string path = dir.file("session.hands");
  gestures::HandStreamFormat exact;
  exact.exact = true;
  gestures::write_hand_stream(path, frames, exact);
  return path;
}

std::vector<std::string> commands_of(const std::string& script_path) {
  std::vector<std::string> out;
  std::ifstream in(script_path);
  for (std::string l; std::getline(in, l);)
    if (!l.empty() && l[0] != '#') out.push_back(l);
  return out;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

double max_difference(const Mesh& a, const Mesh& b) {
  if (a.V.rows() != b.V.rows()) return INFINITY;
  return (a.V - b.V).cwiseAbs().maxCoeff();
}

// -------------------------------------------------------------------------------------------
// What is missing

TEST(VrApp, WithoutARuntimeItSaysSoAndExitsNonZero) {
  TempDir dir;
  const std::string out = dir.file("out.obj");
  const ProcessRun r = run_vr(critter_args() + " -o " + sh_quote(out), dir.file("none.xrscript"), dir.file("log"),
                              dir.file("no-such-runtime.json"));
  EXPECT_GT(r.status, 0) << r.out;
  EXPECT_LT(r.status, 128) << "crashed: " << r.out;
  EXPECT_NE(r.out.find("no OpenXR runtime"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("semcage-editor"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out)) << "nothing ran, nothing to save";
  // Only semcage speaks: neither the OpenXR loader's own error lines nor libjack's probing.
  EXPECT_EQ(r.out.find("OpenXR-Loader"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("jack"), std::string::npos) << r.out;
}

// -o over the mesh would replace the rest shape: a session reopened from it would then apply its
// edits a second time. Refused before anything starts; the mesh is unchanged.
TEST(VrApp, AnOutputOverTheMeshIsRefused) {
  TempDir dir;
  const std::string mesh = dir.file("m.off");
  fs::copy_file(sample("critter.off"), mesh);
  std::stringstream before;
  before << std::ifstream(mesh).rdbuf();
  const ProcessRun r = run_vr(sh_quote(mesh) + " " + sh_quote(sample("critter_cage.off")) + " -o " + sh_quote(mesh),
                              dir.file("s.xrscript", "semcage-xr-script 1\nframes 5\n"), dir.file("log"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find(mesh + ": is the project's mesh (an input)"), std::string::npos) << r.out;
  std::stringstream after;
  after << std::ifstream(mesh).rdbuf();
  EXPECT_EQ(after.str(), before.str());
}

TEST(VrApp, WithoutAHeadsetItSaysSo) {
  TempDir dir;
  const ProcessRun r = run_vr(critter_args(), dir.file("s.xrscript", "semcage-xr-script 1\nno-hmd\n"), dir.file("log"));
  EXPECT_EQ(r.status, 3) << r.out;
  EXPECT_NE(r.out.find("no headset"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("XR_ERROR_FORM_FACTOR_UNAVAILABLE"), std::string::npos) << r.out;
}

TEST(VrApp, WithoutHandTrackingItSaysSo) {
  TempDir dir;
  ProcessRun r = run_vr(critter_args(), dir.file("a.xrscript", "semcage-xr-script 1\nwithout XR_EXT_hand_tracking\n"),
                        dir.file("log"));
  EXPECT_EQ(r.status, 3) << r.out;
  EXPECT_NE(r.out.find("no hand tracking"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("XR_EXT_hand_tracking"), std::string::npos) << r.out;
  r = run_vr(critter_args(), dir.file("b.xrscript", "semcage-xr-script 1\nhand-tracking off\n"), dir.file("log"));
  EXPECT_EQ(r.status, 3) << r.out;
  EXPECT_NE(r.out.find("does not track hands"), std::string::npos) << r.out;
}

TEST(VrApp, ABadRuntimeScriptIsReportedWithItsLine) {
  TempDir dir;
  const ProcessRun r =
      run_vr(critter_args(), dir.file("bad.xrscript", "semcage-xr-script 1\neye-size 10\n"), dir.file("log"));
  EXPECT_GT(r.status, 0) << r.out;
  EXPECT_LT(r.status, 128) << r.out;
  EXPECT_NE(r.out.find("bad.xrscript:2: 'eye-size' takes 2 value(s)"), std::string::npos) << r.out;
}

// -------------------------------------------------------------------------------------------
// The session and its frames

TEST(VrApp, FollowsTheSessionStatesAndSubmitsBothEyesEveryFrame) {
  TempDir dir;
  const std::string script = dir.file("s.xrscript",
                                      "semcage-xr-script 1\nframes 12\neye-size 64 48\n"
                                      "at 0 synchronized\nat 2 visible\nat 4 focused\nat 8 visible\nat 10 stopping\n");
  const std::string log_path = dir.file("log");
  const ProcessRun r = run_vr(critter_args(), script, log_path);
  ASSERT_EQ(r.status, 0) << r.out;
  const XrLog log = read_log(log_path);
  EXPECT_TRUE(log.errors.empty()) << joined(log.errors);
  EXPECT_EQ(joined(log.states), "IDLE READY SYNCHRONIZED VISIBLE FOCUSED VISIBLE SYNCHRONIZED STOPPING IDLE EXITING");
  EXPECT_NE(r.out.find("session state: FOCUSED"), std::string::npos) << r.out;
  EXPECT_LT(log.position("begin-session"), log.position("frame 0 "));
  EXPECT_LT(log.position("end-session"), log.position("destroy-session"));
  EXPECT_LT(log.position("destroy-session"), log.position("destroy-instance"));
  EXPECT_TRUE(log.has("instance app semcage-vr"));
  EXPECT_TRUE(log.has("session binding egl"));
  EXPECT_TRUE(log.has("hand-tracker left"));
  EXPECT_TRUE(log.has("hand-tracker right"));

  ASSERT_EQ(log.frames.size(), 10u) << "frames 0..9: stopping is asked for after the tenth";
  std::map<int, int> image_of;  // the images of each swapchain go round
  for (std::size_t k = 0; k < log.frames.size(); ++k) {
    const XrLog::Frame& f = log.frames[k];
    SCOPED_TRACE("frame " + std::to_string(k));
    EXPECT_EQ(f.index, static_cast<long>(k));
    if (k > 0) {
      EXPECT_GT(f.time, log.frames[k - 1].time);
    }
    const bool visible = k >= 2;  // VISIBLE from frame 2 on (FOCUSED 4..7)
    EXPECT_EQ(f.render, visible ? 1 : 0);
    EXPECT_EQ(f.hands, k >= 4 && k < 8 ? 2 : 0) << "hands are located while focused";
    if (!visible) {
      EXPECT_EQ(f.layers, 0);
      continue;
    }
    ASSERT_EQ(f.layers, 1);
    ASSERT_EQ(f.views.size(), 2u);
    EXPECT_NE(f.views[0].swapchain, f.views[1].swapchain);
    for (const XrLog::View& v : f.views) {
      EXPECT_EQ(v.rect, (std::array<int, 4>{0, 0, 64, 48}));
      EXPECT_GT(v.drawn, 64 * 48 / 50) << "the model is in front of the eye";
      if (image_of.count(v.swapchain)) {
        EXPECT_EQ(v.image, (image_of[v.swapchain] + 1) % 3);
      }
      image_of[v.swapchain] = v.image;
    }
    EXPECT_NE(f.views[0].hash, f.views[1].hash) << "the eyes see from different places";
    EXPECT_GE(f.app_cpu_us, 0);
  }
}

TEST(VrApp, EndsTheSessionWhenAskedAndWhenTheRuntimeLosesIt) {
  TempDir dir;
  const std::string log_path = dir.file("log");
  ProcessRun r = run_vr(critter_args() + " --max-frames 5",
                        dir.file("a.xrscript", "semcage-xr-script 1\nframes 100\neye-size 32 24\n"), log_path);
  ASSERT_EQ(r.status, 0) << r.out;
  XrLog log = read_log(log_path);
  EXPECT_TRUE(log.has("request-exit"));
  EXPECT_EQ(log.frames.size(), 5u);
  EXPECT_TRUE(log.errors.empty()) << joined(log.errors);

  const std::string out = dir.file("kept.obj");
  r = run_vr(
      critter_args() + " -o " + sh_quote(out),
      dir.file("b.xrscript", "semcage-xr-script 1\nframes 100\neye-size 32 24\nat 0 focused\nat 3 loss-pending\n"),
      log_path);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("lost the session"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out)) << "the work is kept";
  EXPECT_TRUE(read_log(log_path).has("destroy-instance"));

  r = run_vr(
      critter_args(),
      dir.file("c.xrscript", "semcage-xr-script 1\nframes 100\neye-size 32 24\nat 0 focused\nat 3 instance-loss\n"),
      log_path);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("instance loss pending"), std::string::npos) << r.out;
  EXPECT_LT(r.status, 128) << r.out;
}

// -o writes the working state beside the mesh; --session reopens it (alone: its inputs and the
// coordinates it was edited with) where it left off; other coordinates are refused, named.
TEST(VrApp, TheSessionWrittenAtExitReopensWhereItLeftOff) {
  TempDir dir;
  const std::string xr = dir.file("s.xrscript", "semcage-xr-script 1\nframes 3\neye-size 32 24\n"),
                    log_path = dir.file("log");
  const std::string first = dir.file("a.obj"), second = dir.file("b.obj");
  const std::string edits = dir.file("e.script", "level 2\nselect part Snout\ntranslate 0 0.1 0.2\n");
  ProcessRun r =
      run_vr(critter_args() + " --coordinates green -s " + sh_quote(edits) + " -o " + sh_quote(first), xr, log_path);
  ASSERT_EQ(r.status, 0) << r.out;
  const io::SessionFile saved = io::read_session(first + ".semcage");
  EXPECT_EQ(saved.coordinates, "green");
  EXPECT_EQ(saved.level, 2);
  ASSERT_EQ(saved.history.size(), 2u);  // load, translate
  EXPECT_EQ(saved.history[1].label, "translate 0 0.1 0.2");
  EXPECT_TRUE(fs::path(saved.paths.mesh).is_absolute()) << saved.paths.mesh;

  r = run_vr("--session " + sh_quote(first + ".semcage") + " -o " + sh_quote(second), xr, log_path);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_LT(max_difference(io::read_mesh(second), io::read_mesh(first)), 1e-9);
  EXPECT_GT(max_difference(io::read_mesh(second), io::read_mesh(sample("critter.off"))), 1e-2) << "the edit is there";
  const io::SessionFile again = io::read_session(second + ".semcage");
  EXPECT_EQ(again.history.size(), 2u);
  EXPECT_EQ(again.selection, saved.selection);

  r = run_vr("--coordinates mvc --session " + sh_quote(first + ".semcage"), xr, log_path);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("was edited with Green coordinates"), std::string::npos) << r.out;
  r = run_vr("", xr, log_path);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("needs a mesh and a cage (or --session FILE)"), std::string::npos) << r.out;
}

TEST(VrApp, MultisampledEyesAreResolvedIntoTheSwapchainImages) {
  TempDir dir;
  const std::string log_path = dir.file("log");
  const ProcessRun r = run_vr(critter_args() + " --msaa 4",
                              dir.file("s.xrscript", "semcage-xr-script 1\nframes 4\neye-size 64 48\n"), log_path);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("4x multisampled"), std::string::npos) << r.out;
  const XrLog log = read_log(log_path);
  EXPECT_TRUE(log.errors.empty()) << joined(log.errors);
  ASSERT_EQ(log.frames.size(), 4u);
  ASSERT_EQ(log.frames.back().views.size(), 2u);
  EXPECT_GT(log.frames.back().views[0].drawn, 64 * 48 / 50);
}

// -------------------------------------------------------------------------------------------
// Hands edit the model as they do on the command line

TEST(VrApp, TheDemoSessionEditsTheModelExactlyAsTheCommandLineReplayDoes) {
  TempDir dir;
  const auto frames = as_xr(gestures::demo_session().frames);
  const std::string stream = write_stream(dir, frames);
  const std::string script = dir.file("s.xrscript", "semcage-xr-script 1\nhands session.hands\neye-size 48 36\n");
  const std::string log_path = dir.file("log"), vr_mesh = dir.file("vr.obj"), vr_script = dir.file("vr.script");
  const std::string recorded = dir.file("recorded.hands");
#if SEMCAGE_VR_VOICE
  const std::string chimes = dir.file("chimes.wav"), sound = " --no-sound --sound-out " + sh_quote(chimes);
#else
  const std::string sound;
#endif
  const ProcessRun vr = run_vr(critter_args() + " -o " + sh_quote(vr_mesh) + " --script-out " + sh_quote(vr_script) +
                                   " --stats --record-hands " + sh_quote(recorded) + sound,
                               script, log_path);
  ASSERT_EQ(vr.status, 0) << vr.out;
#if SEMCAGE_VR_VOICE
  expect_demo_chimes(chimes);  // each gesture acknowledged by the chime, on the session's clock
#endif
  // What the app took from XR_EXT_hand_tracking and the located views is the stream, exactly.
  const auto seen = gestures::read_hand_stream(recorded);
  ASSERT_EQ(seen.size(), frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    SCOPED_TRACE("frame " + std::to_string(k));
    ASSERT_EQ(seen[k].t, frames[k].t);
    ASSERT_EQ(seen[k].view.valid, frames[k].view.valid);
    ASSERT_EQ(seen[k].view.position, frames[k].view.position);
    ASSERT_EQ(seen[k].view.orientation.coeffs(), frames[k].view.orientation.coeffs());
    ASSERT_EQ(seen[k].view.angle_left, frames[k].view.angle_left);
    ASSERT_EQ(seen[k].view.angle_up, frames[k].view.angle_up);
    for (const auto side : {gestures::Side::Left, gestures::Side::Right}) {
      const auto &a = seen[k].hand(side), &b = frames[k].hand(side);
      ASSERT_EQ(a.active, b.active);
      if (!a.active) continue;
      for (int j = 0; j < gestures::kJointCount; ++j) {
        const auto &ja = a.joints[static_cast<std::size_t>(j)], &jb = b.joints[static_cast<std::size_t>(j)];
        ASSERT_EQ(ja.position, jb.position) << "joint " << j;
        ASSERT_EQ(ja.orientation.coeffs(), jb.orientation.coeffs()) << "joint " << j;
        ASSERT_EQ(ja.radius, jb.radius) << "joint " << j;
        ASSERT_EQ(ja.flags, jb.flags) << "joint " << j;
      }
    }
  }
  const std::string cli_mesh = dir.file("cli.obj"), cli_script = dir.file("cli.script");
  const ProcessRun cli = shell(sh_quote(SEMCAGE_CLI) + " gestures replay " + sh_quote(stream) + " " + critter_args() +
                               " -o " + sh_quote(cli_mesh) + " -s " + sh_quote(cli_script));
  ASSERT_EQ(cli.status, 0) << cli.out;

  // A selection is not an edit (no history entry): the pinch shows in the app's messages.
  EXPECT_NE(vr.out.find("gesture: selected the control points of"), std::string::npos) << vr.out;
  const std::vector<std::string> edits = commands_of(vr_script);
  EXPECT_EQ(edits, commands_of(cli_script)) << vr.out << "\n---\n" << cli.out;
  ASSERT_EQ(edits.size(), 2u) << vr.out;
  EXPECT_EQ(edits[0].rfind("translate ", 0), 0u);
  EXPECT_EQ(edits[1].rfind("rotate ", 0), 0u);
  EXPECT_TRUE(slurp(vr_mesh) == slurp(cli_mesh)) << "not the same mesh, bit for bit: they differ by up to "
                                                 << max_difference(io::read_mesh(vr_mesh), io::read_mesh(cli_mesh));
  EXPECT_GT(max_difference(io::read_mesh(vr_mesh), io::read_mesh(sample("critter.off"))), 1e-3) << "it moved";

  const XrLog log = read_log(log_path);
  EXPECT_TRUE(log.errors.empty()) << joined(log.errors);
  ASSERT_EQ(log.frames.size(), frames.size());
  for (const XrLog::Frame& f : log.frames) {
    ASSERT_EQ(f.layers, 1) << "frame " << f.index;
    ASSERT_EQ(f.hands, 2) << "frame " << f.index;
  }
  const auto stats = vr.out.find("stats: ");
  ASSERT_NE(stats, std::string::npos) << vr.out;
  std::cout << vr.out.substr(stats, vr.out.find('\n', stats) - stats) << "\n";
}

/// The demo session with the head turned, after its first frame (where the model is placed),
/// to look at a point of `part` that the gaze hovers; up to the end of the drag (before the
/// rotation). The model is placed as HandDriver::place does.
std::vector<gestures::TrackingFrame> look_at_part(const EditSession& s, int part, double pick_radius) {
  std::vector<gestures::TrackingFrame> frames = gestures::demo_session().frames;
  const gestures::View first = frames.front().view;
  const MatrixX3d& V = s.rest_mesh().V;
  const gestures::ModelPlacement placement =
      gestures::place_in_front(first, V.colwise().minCoeff().transpose(), V.colwise().maxCoeff().transpose());
  const Part& p = s.parts().parts[static_cast<std::size_t>(part)];
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int v : p.vertices) centre += V.row(v).transpose();
  centre /= static_cast<double>(p.vertices.size());
  std::vector<int> candidates = p.vertices;
  std::sort(candidates.begin(), candidates.end(), [&](int a, int b) {
    return (V.row(a).transpose() - centre).squaredNorm() < (V.row(b).transpose() - centre).squaredNorm();
  });
  std::optional<Eigen::Quaterniond> look;
  for (int v : candidates) {
    const Eigen::Vector3d target = placement.to_world(V.row(v).transpose());
    const Eigen::Vector3d dir = (target - first.position).normalized();
    const view::Ray gaze{placement.to_model(first.position), placement.direction_to_model(dir).normalized()};
    const Hover h = view::hover_target(gaze, s, pick_radius);
    if (h.kind == Hover::Kind::Part && h.index == part) {
      look = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d(0, 0, -1), dir);
      break;
    }
  }
  if (!look) return {};
  std::vector<gestures::TrackingFrame> out;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    if (frames[k].left.active) break;  // the left hand comes for the rotation: the drag is over
    if (k > 0) frames[k].view.orientation = *look;
    out.push_back(frames[k]);
  }
  return out;
}

/// `text` spoken by espeak-ng with half a second of silence around it, as a 16 kHz WAV; empty
/// when espeak-ng or sox is missing.
std::string spoken_wav(const TempDir& dir, const std::string& text) {
  if (shell("command -v espeak-ng && command -v sox").status != 0) return "";
  const std::string path = dir.file("spoken.wav");
  const ProcessRun r =
      shell("espeak-ng -v en-us -s 160 --stdout " + sh_quote(text) +
            " | sox -q -R -t wav - -r 16000 -c 1 -b 16 -e signed-integer " + sh_quote(path) + " pad 0.5 0.5");
  return r.status == 0 ? path : "";
}

/// Looks at `part_name`, selects it -- by the demo's pinch, or by saying `spoken` ("select", or
/// `select part NAME`; the right hand then comes into view only after the pinch) -- and drags; the mesh must be what
/// the edit script `level L; select part NAME; translate d` makes, with d the drag the app recorded.
void gaze_select_drag(const std::string& mesh, const std::string& cage, const std::string& annotations,
                      const std::string& part_name, const std::string& spoken = "") {
  TempDir dir;
  std::string wav;
  const bool voice = !spoken.empty();
  if (voice) {
    wav = spoken_wav(dir, spoken);
    if (wav.empty()) GTEST_SKIP() << "espeak-ng and sox are needed to make test speech (apt-get install espeak-ng sox)";
  }
  const io::Project project = io::load_project({mesh, cage, annotations, ""});
  EditSession s(project.mesh, project.cage, project.weights.W, project.parts);
  const int part = s.resolve_part(part_name, "test", 0);
  const int level = s.parts().parts[static_cast<std::size_t>(part)].level;
  s.apply(parse_command("level " + std::to_string(level)));
  const double radius = 0.02 * bounding_box_diagonal(project.mesh.V);
  std::vector<gestures::TrackingFrame> looking = look_at_part(s, part, radius);
  ASSERT_FALSE(looking.empty()) << "no point of " << part_name << " is visible from the demo's head";
  if (voice)
    for (auto& f : looking)
      if (f.t < 1.6) f.right.active = false;  // no pinch: the voice selects
  write_stream(dir, as_xr(looking));
  const std::string args =
      sh_quote(mesh) + " " + sh_quote(cage) + " -a " + sh_quote(annotations) + " --level " + std::to_string(level);
  const std::string vr_mesh = dir.file("vr.obj"), vr_script = dir.file("vr.script"), log_path = dir.file("log");
  // With voice, frames come at the headset's pace, as the speech does.
  const std::string script =
      dir.file("s.xrscript",
               std::string("semcage-xr-script 1\nhands session.hands\neye-size 48 36\n") + (voice ? "realtime\n" : ""));
  const ProcessRun vr = run_vr(args + " -o " + sh_quote(vr_mesh) + " --script-out " + sh_quote(vr_script) +
                                   (voice ? " --voice-wav " + sh_quote(wav) : std::string()),
                               script, log_path);
  if (voice && vr.out.find("error: voice:") != std::string::npos) GTEST_SKIP() << "voice cannot start here: " << vr.out;
  ASSERT_EQ(vr.status, 0) << vr.out;
  if (voice) {
    EXPECT_NE(vr.out.find("voice: select"), std::string::npos) << vr.out;  // the command as parsed
  }
  EXPECT_TRUE(read_log(log_path).errors.empty());
  std::vector<std::string> edits = commands_of(vr_script);
  edits.erase(std::remove_if(edits.begin(), edits.end(), [](const std::string& e) { return e.rfind("level", 0) == 0; }),
              edits.end());
  ASSERT_EQ(edits.size(), 1u) << vr.out;
  ASSERT_EQ(edits[0].rfind("translate ", 0), 0u) << vr.out;
  const std::string& path = s.parts().parts[static_cast<std::size_t>(part)].path;
  EXPECT_NE(vr.out.find("selected the control points of " + path), std::string::npos) << vr.out;

  const std::string expected_script = dir.file(
      "expected.script", "level " + std::to_string(level) + "\nselect part \"" + part_name + "\"\n" + edits[0] + "\n");
  const std::string expected_mesh = dir.file("expected.obj");
  const ProcessRun cli = shell(sh_quote(SEMCAGE_CLI) + " edit " + args.substr(0, args.find(" --level")) + " -s " +
                               sh_quote(expected_script) + " -o " + sh_quote(expected_mesh));
  ASSERT_EQ(cli.status, 0) << cli.out;
  const Mesh got = io::read_mesh(vr_mesh), want = io::read_mesh(expected_mesh);
  const double diagonal = bounding_box_diagonal(project.mesh.V);
  EXPECT_LT(max_difference(got, want), 1e-9 * diagonal) << vr.out;
  EXPECT_GT(max_difference(got, project.mesh), 1e-3 * diagonal) << "the part moved";
}

#define SEMCAGE_REQUIRE_SEED_HAND()                                               \
  do {                                                                            \
    if (!fs::exists(seed("hand.obj")))                                            \
      GTEST_SKIP() << "seed data not found at " SEMCAGE_SEED_DIR                  \
                      " (the authors' models are read from ../shared/data/seed)"; \
  } while (0)

#ifdef SEMCAGE_VR_VOICE
#define SEMCAGE_REQUIRE_VOICE() \
  do {                          \
  } while (0)
#else
#define SEMCAGE_REQUIRE_VOICE() GTEST_SKIP() << "semcage-vr was built without voice (no semcage_voice with VoiceInput)"
#endif

TEST(VrApp, LookingAtAPartAndPinchingSelectsItAndTheDragMovesIt) {
  gaze_select_drag(sample("critter.off"), sample("critter_cage.off"), sample("critter.triant"), "Snout");
}

TEST(VrApp, TheHandsIndexFingerByGazePinchAndDrag) {
  SEMCAGE_REQUIRE_SEED_HAND();
  gaze_select_drag(seed("hand.obj"), seed("hand_cage.obj"), seed("hand.triant"), "Index finger");
}

TEST(VrApp, ASpokenSelectionAndADragEditTheModel) {
  SEMCAGE_REQUIRE_VOICE();
  gaze_select_drag(sample("critter.off"), sample("critter_cage.off"), sample("critter.triant"), "Snout",
                   "select part snout");
}

// The issue's scenario: the head looks at the index finger, a WAV says "select", the right hand
// drags; the mesh is `select part "Index finger"` and the same translation.
TEST(VrApp, TheHandsIndexFingerByGazeVoiceAndDrag) {
  SEMCAGE_REQUIRE_VOICE();
  SEMCAGE_REQUIRE_SEED_HAND();
  gaze_select_drag(seed("hand.obj"), seed("hand_cage.obj"), seed("hand.triant"), "Index finger", "select");
}

TEST(VrApp, LookingAtAPartAndSayingSelectSelectsIt) {
  SEMCAGE_REQUIRE_VOICE();
  gaze_select_drag(sample("critter.off"), sample("critter_cage.off"), sample("critter.triant"), "Snout", "select");
}

/// A binary PPM (P6, 8 bits) as the runtime's snapshots write them; empty on failure.
struct Rgb8Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
  const unsigned char* at(int x, int y) const { return rgb.data() + 3 * (static_cast<std::size_t>(y) * width + x); }
};
Rgb8Image read_ppm(const std::string& path) {
  Rgb8Image img;
  std::ifstream in(path, std::ios::binary);
  std::string magic;
  int max = 0;
  in >> magic >> img.width >> img.height >> max;
  in.get();
  if (magic != "P6" || max != 255 || img.width <= 0 || img.height <= 0) return {};
  img.rgb.resize(static_cast<std::size_t>(img.width) * img.height * 3);
  in.read(reinterpret_cast<char*>(img.rgb.data()), static_cast<std::streamsize>(img.rgb.size()));
  return in ? img : Rgb8Image{};
}

/// Where two images of one size differ: the bounding box and the count of differing pixels.
struct Difference {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  long count = 0;
};
Difference difference(const Rgb8Image& a, const Rgb8Image& b) {
  Difference d;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      if (!std::equal(a.at(x, y), a.at(x, y) + 3, b.at(x, y))) {
        d.x0 = std::min(d.x0, x), d.y0 = std::min(d.y0, y), d.x1 = std::max(d.x1, x), d.y1 = std::max(d.y1, y);
        ++d.count;
      }
  return d;
}

// The issue's "shown as text", in the headset: what the voice heard and what the command did
// appear on a panel over the model, and nothing else in the picture changes. Three runs of one
// still head: "hide cage" from an edit script (no panel: the script is not heard), the same
// spoken after a sentence that is no command, and nothing at all; they differ exactly where they
// should.
TEST(VrApp, WhatTheVoiceHeardIsShownOverTheModelAndHideCageHidesIt) {
  SEMCAGE_REQUIRE_VOICE();
  TempDir dir;
  if (shell("command -v espeak-ng && command -v sox").status != 0) GTEST_SKIP() << "espeak-ng and sox are needed";
  const std::string speak = " | sox -q -R -t wav - -r 16000 -c 1 -b 16 -e signed-integer ";
  ASSERT_EQ(shell("espeak-ng -v en-us -s 160 --stdout 'where did i put my glasses'" + speak +
                  sh_quote(dir.file("a.wav")) + " pad 0.5 0.5 && espeak-ng -v en-us -s 160 --stdout 'hide cage'" +
                  speak + sh_quote(dir.file("b.wav")) + " pad 0.5 1.2 && sox " + sh_quote(dir.file("a.wav")) + " " +
                  sh_quote(dir.file("b.wav")) + " " + sh_quote(dir.file("talk.wav")))
                .status,
            0);
  const long last = 90 * 6;  // 6 s at the runtime's 90 Hz: the speech is 4-5 s long
  const auto script = [&](const std::string& name, bool realtime) {
    return dir.file(name + ".xrscript", "semcage-xr-script 1\nframes " + std::to_string(last + 1) + "\n" +
                                            (realtime ? "realtime\n" : "") + "eye-size 320 240\nsnapshot 10 " +
                                            dir.file(name + "-first") + "\nsnapshot " + std::to_string(last) + " " +
                                            dir.file(name + "-last") + "\n");
  };
  const ProcessRun spoken = run_vr(critter_args() + " --voice-wav " + sh_quote(dir.file("talk.wav")),
                                   script("spoken", true), dir.file("spoken.log"));
  if (spoken.out.find("error: voice:") != std::string::npos) GTEST_SKIP() << "voice cannot start here: " << spoken.out;
  ASSERT_EQ(spoken.status, 0) << spoken.out;
  ASSERT_NE(spoken.out.find("voice: hide cage"), std::string::npos) << spoken.out;
  ASSERT_NE(spoken.out.find("voice: heard (not a command"), std::string::npos) << spoken.out;
  const ProcessRun typed = run_vr(critter_args() + " -s " + sh_quote(dir.file("hide.script", "hide cage\n")),
                                  script("typed", false), dir.file("typed.log"));
  ASSERT_EQ(typed.status, 0) << typed.out;
  const ProcessRun still = run_vr(critter_args(), script("still", false), dir.file("still.log"));
  ASSERT_EQ(still.status, 0) << still.out;

  const Rgb8Image spoken_first = read_ppm(dir.file("spoken-first-0.ppm")),
                  spoken_last = read_ppm(dir.file("spoken-last-0.ppm")),
                  typed_last = read_ppm(dir.file("typed-last-0.ppm")),
                  still_first = read_ppm(dir.file("still-first-0.ppm")),
                  still_last = read_ppm(dir.file("still-last-0.ppm"));
  for (const Rgb8Image* img : {&spoken_first, &spoken_last, &typed_last, &still_first, &still_last})
    ASSERT_EQ(img->width, 320) << "a snapshot is missing or unreadable in " << dir.file("");
  // Before anything was heard there is no panel.
  EXPECT_EQ(difference(spoken_first, still_first).count, 0);
  // Hiding the cage changes the picture (the test would show nothing otherwise) ...
  const Difference cage = difference(still_last, typed_last);
  ASSERT_GT(cage.count, 200);
  // ... and the spoken command hid it too: the spoken run differs from the typed one only in a
  // flat, wide box above the model -- the panel.
  const Difference panel = difference(spoken_last, typed_last);
  ASSERT_GT(panel.count, 500) << "no panel in the headset";
  const int w = panel.x1 - panel.x0 + 1, h = panel.y1 - panel.y0 + 1;
  EXPECT_GT(w, 4 * h) << "not a panel's shape: " << w << " x " << h;
  EXPECT_GT(panel.count, w * h / 2) << "the differing pixels fill their box: a panel, not scattered edits";
  EXPECT_LT(panel.y1, cage.y0 + (cage.y1 - cage.y0) / 3) << "the panel sits at the cage's top, not over the model";
  // Its text: bright pixels on the panel's dark ground.
  long bright = 0;
  for (int y = panel.y0; y <= panel.y1; ++y)
    for (int x = panel.x0; x <= panel.x1; ++x) {
      const unsigned char* c = spoken_last.at(x, y);
      bright += std::max({c[0], c[1], c[2]}) > 110;
    }
  EXPECT_GT(bright, 20) << "no text on the panel";
}

#if SEMCAGE_VR_VOICE
// The enrolment without leaving the headset: the sentences appear on the panel one at a time,
// are read (here from a recording of espeak-ng reading them), the model is adapted into the
// state directory, and the voice commands that follow are decoded with it.
TEST(VrApp, TheEnrolmentIsReadInTheHeadsetAndTheCommandsThatFollowUseIt) {
  if (kAddressSanitizer) GTEST_SKIP() << "the enrolment's decoding and estimation take minutes under AddressSanitizer";
  SEMCAGE_REQUIRE_SPEECH_TOOLS();
  if (shell("command -v bw || test -x /usr/lib/sphinxtrain/bw").status != 0 && !std::getenv("SEMCAGE_SPHINXTRAIN_DIR"))
    GTEST_SKIP() << "enrolment needs sphinxtrain (apt-get install sphinxtrain sphinxbase-utils pocketsphinx)";
  TempDir dir;
  const auto clips = voice::test::synthesize({{"en-us", 160}}, voice::enrolment_prompts(), dir.file(""));
  std::vector<const voice::Pcm*> seq;
  for (const auto& c : clips[0]) seq.push_back(&c);
  const std::string reading = dir.file("reading.wav");
  voice::write_wav(reading, voice::test::make_stream(seq, 1.2, std::numeric_limits<double>::infinity(), 1u).pcm);
  const std::string command = spoken_wav(dir, "hide cage");
  ASSERT_FALSE(command.empty());

  // Real time, 50 s: reading the 124 s recording (decoded as fast as it goes) and estimating the
  // model took 18 s on this 2-core machine alone.
  const std::string state = dir.file("state"), enrolment = state + "/semcage/voice-enrolment";
  const std::string script =
      dir.file("e.xrscript", "semcage-xr-script 1\nframes 4500\nrealtime\neye-size 320 240\nsnapshot 30 " +
                                 dir.file("reading") + "\n");
  const ProcessRun vr =
      run_vr(critter_args() + " --voice-enrol-wav " + sh_quote(reading) + " --voice-wav " + sh_quote(command), script,
             dir.file("log"), SEMCAGE_XR_TEST_RUNTIME_JSON, "XDG_STATE_HOME=" + sh_quote(state) + " ");
  ASSERT_EQ(vr.status, 0) << vr.out;
  const std::size_t enrolled = vr.out.find("enrolment: enrolled"),
                    uses = vr.out.find("voice: with the enrolment in " + enrolment),
                    heard = vr.out.find("voice: hide cage");
  ASSERT_NE(enrolled, std::string::npos) << vr.out;
  EXPECT_NO_THROW(voice::check_adaptation(enrolment));
  ASSERT_NE(uses, std::string::npos) << vr.out;
  ASSERT_NE(heard, std::string::npos) << vr.out;
  EXPECT_LT(enrolled, uses);
  EXPECT_LT(uses, heard) << "the command was decoded before the enrolment was in";

  // While reading, the panel over the model holds the sentence: against a run with nothing to
  // show, the first frames differ in a wide box at the cage's top, several lines high.
  const ProcessRun still =
      run_vr(critter_args(),
             dir.file("s.xrscript",
                      "semcage-xr-script 1\nframes 31\neye-size 320 240\nsnapshot 30 " + dir.file("still") + "\n"),
             dir.file("still.log"));
  ASSERT_EQ(still.status, 0) << still.out;
  const Rgb8Image a = read_ppm(dir.file("reading-0.ppm")), b = read_ppm(dir.file("still-0.ppm"));
  ASSERT_EQ(a.width, 320);
  ASSERT_EQ(b.width, 320);
  const Difference panel = difference(a, b);
  ASSERT_GT(panel.count, 500) << "no panel while reading";
  const int w = panel.x1 - panel.x0 + 1, h = panel.y1 - panel.y0 + 1;
  EXPECT_GT(w, 2 * h);
  EXPECT_GT(panel.count, w * h / 2);
}
#endif

// -------------------------------------------------------------------------------------------
// The other OpenGL binding, and the mirror window (under Xvfb)

// Both fists carry the whole scene (the scene grab): pulled apart, the model grows in the eyes;
// brought together, it shrinks; either way nothing is edited.
TEST(VrApp, BothFistsMoveAndScaleTheWholeScene) {
  int grown = 0, shrunk = 0;
  for (std::uint64_t seed = 1; seed < 40 && (grown == 0 || shrunk == 0); ++seed) {
    const gestures::test::Trial trial = gestures::test::make_trial(gestures::GestureKind::SceneGrab, seed);
    const bool grows = trial.expect.stretch > 1.3, shrinks = trial.expect.stretch < 0.75;
    if ((!grows || grown > 0) && (!shrinks || shrunk > 0)) continue;
    SCOPED_TRACE(trial.name + ", distance ratio " + std::to_string(trial.expect.stretch));
    TempDir dir;
    write_stream(dir, as_xr(trial.frames));
    const std::string script = dir.file("s.xrscript", "semcage-xr-script 1\nhands session.hands\neye-size 64 48\n");
    const std::string log_path = dir.file("log"), edits = dir.file("edits.script");
    const ProcessRun vr = run_vr(critter_args() + " --no-sound --script-out " + sh_quote(edits), script, log_path);
    ASSERT_EQ(vr.status, 0) << vr.out;
    EXPECT_NE(vr.out.find("scene-grab done"), std::string::npos) << vr.out;
    EXPECT_TRUE(commands_of(edits).empty()) << "moving the scene is not an edit";
    const XrLog log = read_log(log_path);
    ASSERT_GT(log.frames.size(), 10u);
    const double before = double(log.frames.front().views[0].drawn), after = double(log.frames.back().views[0].drawn);
    ASSERT_GT(before, 0.0);
    // Area goes with the square of the scale; allow for the model's moving with the hands.
    if (grows) {
      EXPECT_GT(after / before, 1.2);
      ++grown;
    } else {
      EXPECT_LT(after / before, 0.8);
      ++shrunk;
    }
  }
  EXPECT_EQ(grown, 1);
  EXPECT_EQ(shrunk, 1);
}

TEST(VrApp, TheXlibBindingAndTheMirrorWindowWorkUnderXvfb) {
#ifndef SEMCAGE_HAVE_XVFB
  GTEST_SKIP() << "Xvfb not found (apt-get install xvfb)";
#else
  TempDir dir;
  const std::string script = dir.file("s.xrscript", "semcage-xr-script 1\nframes 6\neye-size 64 48\n");
  const std::string log_path = dir.file("log");
  const std::string xvfb = test::with_xvfb("1024x768x24");
  for (const std::string args : {"--graphics xlib", "--graphics xlib --mirror", "--graphics egl --mirror"}) {
    SCOPED_TRACE(args);
    const ProcessRun r = run_vr(critter_args() + " " + args, script, log_path, SEMCAGE_XR_TEST_RUNTIME_JSON, xvfb);
    ASSERT_EQ(r.status, 0) << r.out;
    const XrLog log = read_log(log_path);
    EXPECT_TRUE(log.errors.empty()) << joined(log.errors);
    EXPECT_TRUE(log.has(args.find("xlib") != std::string::npos ? "session binding xlib" : "session binding egl"));
    ASSERT_EQ(log.frames.size(), 6u);
    ASSERT_EQ(log.frames.back().views.size(), 2u);
    EXPECT_GT(log.frames.back().views[0].drawn, 64 * 48 / 50);
  }
#endif
}

}  // namespace
}  // namespace semcage
