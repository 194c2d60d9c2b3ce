#pragma once
// The OpenXR session of semcage-vr, in the shape of hello_xr's OpenXrProgram: instance, system,
// graphics (graphics.h), session, reference spaces, hand trackers and one swapchain per eye;
// then the loop of polling events (the session's state changes) and rendering frames (wait,
// begin, locate the head, the eyes and the hands, track, draw both eyes, end with a projection
// layer). Every XR call is checked (xr_check.h).

#include <openxr/openxr.h>

#include <array>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "graphics.h"
#include "scene.h"

namespace semcage::vr {

/// What the user lacks to run in VR: no runtime, no headset, no hand tracking, no OpenGL
/// binding. The message names it and what to do instead.
struct MissingError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct XrOptions {
  enum class Binding { Auto, Egl, Xlib };
  Binding binding = Binding::Auto;  ///< Auto: EGL when the runtime offers XR_MNDX_egl_enable, else Xlib
  bool mirror = false;              ///< a desktop window showing the left eye
  bool stage = false;               ///< STAGE as the tracking space (default LOCAL)
  int msaa = -1;                    ///< samples per pixel; -1: 4 on a GPU, none in software
  long max_frames = -1;             ///< ask the runtime to end the session after this many frames
  bool stats = false;               ///< print per-frame CPU times at the end
};

/// Per-frame times of the app's thread, microseconds.
struct FrameStats {
  std::vector<double> cpu_us;    ///< thread CPU time from xrWaitFrame's return to xrEndFrame
  std::vector<double> wall_us;   ///< wall time, same span
  std::vector<double> track_us;  ///< thread CPU: locating head, eyes and hands, and the hands' edits
  std::vector<double> draw_us;   ///< thread CPU: uploads and both eyes' draw calls
};

class XrProgram {
public:
  XrProgram(const XrOptions& options, Scene& scene);
  ~XrProgram();
  XrProgram(const XrProgram&) = delete;
  XrProgram& operator=(const XrProgram&) = delete;

  /// Runs the session until the runtime ends it. Returns the exit status: 0 when the session
  /// ended normally (STOPPING, then EXITING), 1 when it or the instance was lost. Throws
  /// MissingError before a session exists when something needed is missing, XrError for a
  /// failed call, GraphicsError / render::GlError for GL.
  int run();

  const FrameStats& stats() const { return stats_; }
  /// Prints stats() as one paragraph.
  void print_stats() const;

private:
  struct Swapchain;
  void create_instance();
  void create_system();
  void create_graphics();
  void create_session();
  void create_swapchains();
  void destroy();
  bool poll_events();  ///< false when nothing was pending
  void on_state(XrSessionState state);
  void frame();
  void locate_hands(XrTime time, gestures::TrackingFrame& frame);

  XrOptions options_;
  Scene& scene_;
  std::unique_ptr<Graphics> graphics_;
  XrInstance instance_ = XR_NULL_HANDLE;
  XrSystemId system_ = XR_NULL_SYSTEM_ID;
  XrSession session_ = XR_NULL_HANDLE;
  XrSpace app_space_ = XR_NULL_HANDLE, view_space_ = XR_NULL_HANDLE;
  std::array<XrHandTrackerEXT, 2> hands_{XR_NULL_HANDLE, XR_NULL_HANDLE};
  std::vector<std::unique_ptr<Swapchain>> swapchains_;
  std::vector<XrView> views_;
  std::vector<XrCompositionLayerProjectionView> projection_views_;
  XrEnvironmentBlendMode blend_mode_ = XR_ENVIRONMENT_BLEND_MODE_OPAQUE;
  bool use_egl_ = true;
  std::string runtime_name_;

  PFN_xrVoidFunction get_gl_requirements_ = nullptr;
  PFN_xrCreateHandTrackerEXT create_hand_tracker_ = nullptr;
  PFN_xrDestroyHandTrackerEXT destroy_hand_tracker_ = nullptr;
  PFN_xrLocateHandJointsEXT locate_hand_joints_ = nullptr;

  XrSessionState state_ = XR_SESSION_STATE_UNKNOWN;
  bool running_ = false;  ///< between xrBeginSession and xrEndSession
  bool exit_ = false;     ///< leave the loop
  bool exit_requested_ = false;
  int exit_code_ = 0;
  long frames_ = 0;
  FrameStats stats_;
};

}  // namespace semcage::vr
