#include "xr_program.h"

#include <glad/gl.h>

#define XR_USE_GRAPHICS_API_OPENGL
#include <openxr/openxr_platform.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <iostream>
#include <numeric>
#include <thread>

#include "semcage/render_gl/gl_check.h"
#include "semcage/render_gl/headless.h"
#include "xr_check.h"
#include "xr_convert.h"

namespace semcage::vr {
namespace {

// XR_MNDX_EGL_ENABLE_EXTENSION_NAME, which openxr_platform.h defines only with EGL's headers.
constexpr const char* kEglEnable = "XR_MNDX_egl_enable";

std::atomic<bool> g_interrupted{false};

void on_signal(int) { g_interrupted = true; }

double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

double wall_us() {
  using namespace std::chrono;
  return duration<double, std::micro>(steady_clock::now().time_since_epoch()).count();
}

const char* state_name(XrSessionState s) {
  switch (s) {
    case XR_SESSION_STATE_IDLE:
      return "IDLE";
    case XR_SESSION_STATE_READY:
      return "READY";
    case XR_SESSION_STATE_SYNCHRONIZED:
      return "SYNCHRONIZED";
    case XR_SESSION_STATE_VISIBLE:
      return "VISIBLE";
    case XR_SESSION_STATE_FOCUSED:
      return "FOCUSED";
    case XR_SESSION_STATE_STOPPING:
      return "STOPPING";
    case XR_SESSION_STATE_LOSS_PENDING:
      return "LOSS_PENDING";
    case XR_SESSION_STATE_EXITING:
      return "EXITING";
    default:
      return "UNKNOWN";
  }
}

const char* kEditorHint =
    "Without a headset, use the desktop editor: semcage-editor MESH CAGE -a ANNOTATIONS "
    "[--hands STREAM] (docs/editor.md, docs/vr.md).";

std::string runtime_hint() {
  std::string s =
      " An OpenXR runtime (e.g. Monado's monado-service, or SteamVR) must be installed and active: "
      "~/.config/openxr/1/active_runtime.json or /etc/xdg/openxr/1/active_runtime.json names it, or "
      "XR_RUNTIME_JSON=<manifest.json> does";
  if (const char* json = std::getenv("XR_RUNTIME_JSON")) s += std::string(" (now XR_RUNTIME_JSON=") + json + ")";
  return s + ". " + kEditorHint;
}

template <typename F>
void load(XrInstance instance, const char* name, F& fn) {
  PFN_xrVoidFunction f = nullptr;
  check_xr(xrGetInstanceProcAddr(instance, name, &f), ("xrGetInstanceProcAddr(" + std::string(name) + ")").c_str(),
           __FILE__, __LINE__);
  fn = reinterpret_cast<F>(f);
}

double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5))];
}

}  // namespace

/// One eye's swapchain, with a framebuffer per image (the image as colour, a shared depth
/// buffer) and, when multisampling, the multisampled target resolved into the image.
struct XrProgram::Swapchain {
  XrSwapchain handle = XR_NULL_HANDLE;
  int width = 0, height = 0;
  std::vector<XrSwapchainImageOpenGLKHR> images;
  std::vector<GLuint> framebuffers;
  GLuint depth = 0;
  std::unique_ptr<render::OffscreenTarget> msaa;
  std::uint32_t last_image = 0;

  ~Swapchain() {
    if (!framebuffers.empty()) glDeleteFramebuffers(static_cast<GLsizei>(framebuffers.size()), framebuffers.data());
    if (depth != 0) glDeleteRenderbuffers(1, &depth);
    msaa.reset();
    if (handle != XR_NULL_HANDLE) xrDestroySwapchain(handle);
  }
};

XrProgram::XrProgram(const XrOptions& options, Scene& scene) : options_(options), scene_(scene) {}

XrProgram::~XrProgram() { destroy(); }

void XrProgram::destroy() {
  for (XrHandTrackerEXT& h : hands_)
    if (h != XR_NULL_HANDLE && destroy_hand_tracker_ != nullptr) {
      destroy_hand_tracker_(h);
      h = XR_NULL_HANDLE;
    }
  // xrDestroySwapchain: every submitted GL command that uses its images must have completed.
  if (!swapchains_.empty() && graphics_) glFinish();
  swapchains_.clear();  // GL names deleted while the context is current
  if (view_space_ != XR_NULL_HANDLE) xrDestroySpace(view_space_);
  if (app_space_ != XR_NULL_HANDLE) xrDestroySpace(app_space_);
  view_space_ = app_space_ = XR_NULL_HANDLE;
  if (session_ != XR_NULL_HANDLE) xrDestroySession(session_);
  session_ = XR_NULL_HANDLE;
  scene_.stop_rendering();
  set_result_instance(XR_NULL_HANDLE);
  if (instance_ != XR_NULL_HANDLE) xrDestroyInstance(instance_);
  instance_ = XR_NULL_HANDLE;
  graphics_.reset();
}

int XrProgram::run() {
  create_instance();
  create_system();
  create_graphics();
  create_session();
  create_swapchains();
  scene_.start_rendering();

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  while (!exit_) {
    if (g_interrupted && !exit_requested_) {
      std::cerr << "interrupted: ending the session\n";
      exit_requested_ = true;
      if (running_)
        SEMCAGE_XR(xrRequestExitSession(session_));
      else
        exit_ = true;
    }
    const bool had_events = poll_events();
    if (exit_) break;
    if (running_) {
      frame();
    } else if (!had_events) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));  // waiting for READY
    }
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  scene_.stop_gestures();
  return exit_code_;
}

void XrProgram::create_instance() {
  std::uint32_t count = 0;
  XrResult r = xrEnumerateInstanceExtensionProperties(nullptr, 0, &count, nullptr);
  if (XR_FAILED(r))
    throw MissingError("no OpenXR runtime: xrEnumerateInstanceExtensionProperties failed with " + result_name(r) + "." +
                       runtime_hint());
  std::vector<XrExtensionProperties> extensions(count, {XR_TYPE_EXTENSION_PROPERTIES});
  SEMCAGE_XR(xrEnumerateInstanceExtensionProperties(nullptr, count, &count, extensions.data()));
  auto offered = [&](const char* name) {
    return std::any_of(extensions.begin(), extensions.end(),
                       [&](const XrExtensionProperties& e) { return std::strcmp(e.extensionName, name) == 0; });
  };
  if (!offered(XR_KHR_OPENGL_ENABLE_EXTENSION_NAME))
    throw MissingError("the OpenXR runtime does not offer OpenGL (" XR_KHR_OPENGL_ENABLE_EXTENSION_NAME
                       "), which semcage-vr renders with. " +
                       std::string(kEditorHint));
  if (!offered(XR_EXT_HAND_TRACKING_EXTENSION_NAME))
    throw MissingError("no hand tracking: the OpenXR runtime does not offer " XR_EXT_HAND_TRACKING_EXTENSION_NAME
                       ", which semcage-vr takes its gestures from (enable hand tracking in the runtime or "
                       "the headset's settings). " +
                       std::string(kEditorHint));
  const bool egl = offered(kEglEnable);
  switch (options_.binding) {
    case XrOptions::Binding::Auto:
      use_egl_ = egl;
      break;
    case XrOptions::Binding::Egl:
      if (!egl)
        throw MissingError(std::string("--graphics egl: the OpenXR runtime does not offer ") + kEglEnable +
                           " (use --graphics xlib)");
      use_egl_ = true;
      break;
    case XrOptions::Binding::Xlib:
      use_egl_ = false;
      break;
  }

  std::vector<const char*> enabled = {XR_KHR_OPENGL_ENABLE_EXTENSION_NAME, XR_EXT_HAND_TRACKING_EXTENSION_NAME};
  if (use_egl_) enabled.push_back(kEglEnable);
  XrInstanceCreateInfo info{XR_TYPE_INSTANCE_CREATE_INFO};
  std::strncpy(info.applicationInfo.applicationName, "semcage-vr", XR_MAX_APPLICATION_NAME_SIZE - 1);
  info.applicationInfo.applicationVersion = 1;
  std::strncpy(info.applicationInfo.engineName, "semcage", XR_MAX_ENGINE_NAME_SIZE - 1);
  info.applicationInfo.engineVersion = 1;
  info.applicationInfo.apiVersion = XR_MAKE_VERSION(1, 0, XR_VERSION_PATCH(XR_CURRENT_API_VERSION));
  info.enabledExtensionCount = static_cast<std::uint32_t>(enabled.size());
  info.enabledExtensionNames = enabled.data();
  r = xrCreateInstance(&info, &instance_);
  if (r == XR_ERROR_RUNTIME_UNAVAILABLE || r == XR_ERROR_RUNTIME_FAILURE)
    throw MissingError("no OpenXR runtime: xrCreateInstance failed with " + result_name(r) + "." + runtime_hint());
  check_xr(r, "xrCreateInstance(&info, &instance_)", __FILE__, __LINE__);
  set_result_instance(instance_);

  XrInstanceProperties properties{XR_TYPE_INSTANCE_PROPERTIES};
  SEMCAGE_XR(xrGetInstanceProperties(instance_, &properties));
  runtime_name_ = properties.runtimeName;
  std::cerr << "OpenXR runtime: " << runtime_name_ << " " << XR_VERSION_MAJOR(properties.runtimeVersion) << "."
            << XR_VERSION_MINOR(properties.runtimeVersion) << "." << XR_VERSION_PATCH(properties.runtimeVersion)
            << "\n";

  load(instance_, "xrGetOpenGLGraphicsRequirementsKHR", get_gl_requirements_);
  load(instance_, "xrCreateHandTrackerEXT", create_hand_tracker_);
  load(instance_, "xrDestroyHandTrackerEXT", destroy_hand_tracker_);
  load(instance_, "xrLocateHandJointsEXT", locate_hand_joints_);
}

void XrProgram::create_system() {
  XrSystemGetInfo info{XR_TYPE_SYSTEM_GET_INFO};
  info.formFactor = XR_FORM_FACTOR_HEAD_MOUNTED_DISPLAY;
  const XrResult r = xrGetSystem(instance_, &info, &system_);
  if (r == XR_ERROR_FORM_FACTOR_UNAVAILABLE || r == XR_ERROR_FORM_FACTOR_UNSUPPORTED)
    throw MissingError("no headset: the OpenXR runtime " + runtime_name_ +
                       " has no head-mounted display (xrGetSystem failed with " + result_name(r) +
                       "); connect and switch on the headset. " + kEditorHint);
  check_xr(r, "xrGetSystem(instance_, &info, &system_)", __FILE__, __LINE__);

  XrSystemHandTrackingPropertiesEXT hand{XR_TYPE_SYSTEM_HAND_TRACKING_PROPERTIES_EXT};
  XrSystemProperties properties{XR_TYPE_SYSTEM_PROPERTIES, &hand};
  SEMCAGE_XR(xrGetSystemProperties(instance_, system_, &properties));
  std::cerr << "headset: " << properties.systemName << "\n";
  if (hand.supportsHandTracking != XR_TRUE)
    throw MissingError("no hand tracking: the headset " + std::string(properties.systemName) + " on " + runtime_name_ +
                       " does not track hands (XrSystemHandTrackingPropertiesEXT::supportsHandTracking is false). " +
                       kEditorHint);

  std::uint32_t count = 0;
  SEMCAGE_XR(xrEnumerateViewConfigurations(instance_, system_, 0, &count, nullptr));
  std::vector<XrViewConfigurationType> configurations(count);
  SEMCAGE_XR(xrEnumerateViewConfigurations(instance_, system_, count, &count, configurations.data()));
  if (std::find(configurations.begin(), configurations.end(), XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO) ==
      configurations.end())
    throw MissingError("the headset has no stereo view configuration (XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO)");

  SEMCAGE_XR(xrEnumerateEnvironmentBlendModes(instance_, system_, XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO, 0, &count,
                                              nullptr));
  std::vector<XrEnvironmentBlendMode> modes(count);
  SEMCAGE_XR(xrEnumerateEnvironmentBlendModes(instance_, system_, XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO, count,
                                              &count, modes.data()));
  if (modes.empty()) throw MissingError("the headset offers no environment blend mode");
  blend_mode_ = std::find(modes.begin(), modes.end(), XR_ENVIRONMENT_BLEND_MODE_OPAQUE) != modes.end()
                    ? XR_ENVIRONMENT_BLEND_MODE_OPAQUE
                    : modes.front();
}

void XrProgram::create_graphics() {
  // The runtime's OpenGL requirements must be asked for before the session is made.
  XrGraphicsRequirementsOpenGLKHR requirements{XR_TYPE_GRAPHICS_REQUIREMENTS_OPENGL_KHR};
  SEMCAGE_XR(reinterpret_cast<PFN_xrGetOpenGLGraphicsRequirementsKHR>(get_gl_requirements_)(instance_, system_,
                                                                                            &requirements));
  graphics_ = use_egl_ ? make_egl_graphics(options_.mirror) : make_xlib_graphics(options_.mirror);
  std::cerr << "graphics: " << graphics_->description() << "\n";
  const unsigned long long version = current_gl_version();
  if (version < requirements.minApiVersionSupported)
    throw GraphicsError("the OpenXR runtime needs OpenGL " +
                        std::to_string(XR_VERSION_MAJOR(requirements.minApiVersionSupported)) + "." +
                        std::to_string(XR_VERSION_MINOR(requirements.minApiVersionSupported)) + ", the context has " +
                        std::to_string(XR_VERSION_MAJOR(version)) + "." + std::to_string(XR_VERSION_MINOR(version)));
}

void XrProgram::create_session() {
  XrSessionCreateInfo info{XR_TYPE_SESSION_CREATE_INFO};
  info.next = graphics_->session_binding();
  info.systemId = system_;
  SEMCAGE_XR(xrCreateSession(instance_, &info, &session_));

  std::uint32_t count = 0;
  SEMCAGE_XR(xrEnumerateReferenceSpaces(session_, 0, &count, nullptr));
  std::vector<XrReferenceSpaceType> spaces(count);
  SEMCAGE_XR(xrEnumerateReferenceSpaces(session_, count, &count, spaces.data()));
  XrReferenceSpaceType type = XR_REFERENCE_SPACE_TYPE_LOCAL;
  if (options_.stage) {
    if (std::find(spaces.begin(), spaces.end(), XR_REFERENCE_SPACE_TYPE_STAGE) != spaces.end())
      type = XR_REFERENCE_SPACE_TYPE_STAGE;
    else
      std::cerr << "note: the runtime has no STAGE space; tracking in LOCAL\n";
  }
  XrReferenceSpaceCreateInfo space{XR_TYPE_REFERENCE_SPACE_CREATE_INFO};
  space.poseInReferenceSpace.orientation.w = 1.0f;
  space.referenceSpaceType = type;
  SEMCAGE_XR(xrCreateReferenceSpace(session_, &space, &app_space_));
  space.referenceSpaceType = XR_REFERENCE_SPACE_TYPE_VIEW;
  SEMCAGE_XR(xrCreateReferenceSpace(session_, &space, &view_space_));

  for (int side = 0; side < 2; ++side) {
    XrHandTrackerCreateInfoEXT hand{XR_TYPE_HAND_TRACKER_CREATE_INFO_EXT};
    hand.hand = side == 0 ? XR_HAND_LEFT_EXT : XR_HAND_RIGHT_EXT;
    hand.handJointSet = XR_HAND_JOINT_SET_DEFAULT_EXT;
    SEMCAGE_XR(create_hand_tracker_(session_, &hand, &hands_[static_cast<std::size_t>(side)]));
  }
}

void XrProgram::create_swapchains() {
  std::uint32_t count = 0;
  SEMCAGE_XR(xrEnumerateViewConfigurationViews(instance_, system_, XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO, 0, &count,
                                               nullptr));
  std::vector<XrViewConfigurationView> configs(count, {XR_TYPE_VIEW_CONFIGURATION_VIEW});
  SEMCAGE_XR(xrEnumerateViewConfigurationViews(instance_, system_, XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO, count,
                                               &count, configs.data()));
  views_.assign(count, {XR_TYPE_VIEW});
  projection_views_.assign(count, {XR_TYPE_COMPOSITION_LAYER_PROJECTION_VIEW});

  SEMCAGE_XR(xrEnumerateSwapchainFormats(session_, 0, &count, nullptr));
  std::vector<std::int64_t> formats(count);
  SEMCAGE_XR(xrEnumerateSwapchainFormats(session_, count, &count, formats.data()));
  // The renderer writes display-ready colours (as into the desktop's framebuffer), so an sRGB
  // image is taken without GL_FRAMEBUFFER_SRGB: the values are stored as written and the
  // compositor reads them as sRGB, as a monitor does.
  std::int64_t format = 0;
  for (const std::int64_t want : {std::int64_t{GL_SRGB8_ALPHA8}, std::int64_t{GL_RGBA8}})
    if (format == 0 && std::find(formats.begin(), formats.end(), want) != formats.end()) format = want;
  if (format == 0) throw GraphicsError("the OpenXR runtime offers neither GL_SRGB8_ALPHA8 nor GL_RGBA8 swapchains");

  const int samples = options_.msaa >= 0 ? options_.msaa : (render::software_renderer() ? 0 : 4);
  for (const XrViewConfigurationView& v : configs) {
    auto sc = std::make_unique<Swapchain>();
    sc->width = static_cast<int>(v.recommendedImageRectWidth);
    sc->height = static_cast<int>(v.recommendedImageRectHeight);
    XrSwapchainCreateInfo info{XR_TYPE_SWAPCHAIN_CREATE_INFO};
    info.usageFlags = XR_SWAPCHAIN_USAGE_COLOR_ATTACHMENT_BIT | XR_SWAPCHAIN_USAGE_SAMPLED_BIT;
    info.format = format;
    info.sampleCount = 1;
    info.width = v.recommendedImageRectWidth;
    info.height = v.recommendedImageRectHeight;
    info.faceCount = 1;
    info.arraySize = 1;
    info.mipCount = 1;
    SEMCAGE_XR(xrCreateSwapchain(session_, &info, &sc->handle));
    std::uint32_t images = 0;
    SEMCAGE_XR(xrEnumerateSwapchainImages(sc->handle, 0, &images, nullptr));
    sc->images.assign(images, {XR_TYPE_SWAPCHAIN_IMAGE_OPENGL_KHR});
    SEMCAGE_XR(xrEnumerateSwapchainImages(sc->handle, images, &images,
                                          reinterpret_cast<XrSwapchainImageBaseHeader*>(sc->images.data())));

    glGenRenderbuffers(1, &sc->depth);
    glBindRenderbuffer(GL_RENDERBUFFER, sc->depth);
    SEMCAGE_GL(glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, sc->width, sc->height));
    sc->framebuffers.resize(images);
    glGenFramebuffers(static_cast<GLsizei>(images), sc->framebuffers.data());
    for (std::uint32_t k = 0; k < images; ++k) {
      glBindFramebuffer(GL_FRAMEBUFFER, sc->framebuffers[k]);
      SEMCAGE_GL(glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, sc->images[k].image, 0));
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, sc->depth);
      if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw GraphicsError("the framebuffer of swapchain image " + std::to_string(k) + " (GL texture " +
                            std::to_string(sc->images[k].image) + ") is incomplete");
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (samples > 0) sc->msaa = std::make_unique<render::OffscreenTarget>(sc->width, sc->height, samples);
    std::cerr << "swapchain: " << sc->width << " x " << sc->height << ", " << images << " images, "
              << (format == GL_SRGB8_ALPHA8 ? "GL_SRGB8_ALPHA8"
                                            : "GL_RGBA8 (no sRGB swapchain offered: the compositor takes "
                                              "the display-ready colours as linear, so they look pale)")
              << (samples > 0 ? ", " + std::to_string(samples) + "x multisampled" : "") << "\n";
    swapchains_.push_back(std::move(sc));
  }
}

bool XrProgram::poll_events() {
  bool any = false;
  for (;;) {
    XrEventDataBuffer event{XR_TYPE_EVENT_DATA_BUFFER};
    const XrResult r = SEMCAGE_XR(xrPollEvent(instance_, &event));
    if (r == XR_EVENT_UNAVAILABLE) return any;
    any = true;
    switch (event.type) {
      case XR_TYPE_EVENT_DATA_INSTANCE_LOSS_PENDING:
        std::cerr << "error: the OpenXR runtime is going away (instance loss pending); saving and leaving\n";
        exit_ = true;
        exit_code_ = 1;
        return any;
      case XR_TYPE_EVENT_DATA_SESSION_STATE_CHANGED: {
        const auto& e = *reinterpret_cast<const XrEventDataSessionStateChanged*>(&event);
        if (e.session == session_) on_state(e.state);
        if (exit_) return any;
        break;
      }
      case XR_TYPE_EVENT_DATA_EVENTS_LOST:
        std::cerr << "note: the runtime lost " << reinterpret_cast<const XrEventDataEventsLost*>(&event)->lostEventCount
                  << " event(s)\n";
        break;
      default:
        break;  // reference space changes, interaction profiles: nothing to do
    }
  }
}

void XrProgram::on_state(XrSessionState state) {
  const XrSessionState previous = state_;
  state_ = state;
  std::cerr << "session state: " << state_name(state) << "\n";
  if (previous == XR_SESSION_STATE_FOCUSED && state != XR_SESSION_STATE_FOCUSED) scene_.stop_gestures();
  switch (state) {
    case XR_SESSION_STATE_READY: {
      XrSessionBeginInfo info{XR_TYPE_SESSION_BEGIN_INFO};
      info.primaryViewConfigurationType = XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO;
      SEMCAGE_XR(xrBeginSession(session_, &info));
      running_ = true;
      break;
    }
    case XR_SESSION_STATE_STOPPING:
      SEMCAGE_XR(xrEndSession(session_));
      running_ = false;
      break;
    case XR_SESSION_STATE_EXITING:
      exit_ = true;
      break;
    case XR_SESSION_STATE_LOSS_PENDING:
      std::cerr << "error: the OpenXR runtime lost the session (headset disconnected?); saving and leaving\n";
      exit_ = true;
      exit_code_ = 1;
      break;
    default:
      break;
  }
}

void XrProgram::locate_hands(XrTime time, gestures::TrackingFrame& frame) {
  std::array<XrHandJointLocationEXT, XR_HAND_JOINT_COUNT_EXT> joints{};
  for (int side = 0; side < 2; ++side) {
    XrHandJointLocationsEXT locations{XR_TYPE_HAND_JOINT_LOCATIONS_EXT};
    locations.jointCount = XR_HAND_JOINT_COUNT_EXT;
    locations.jointLocations = joints.data();
    XrHandJointsLocateInfoEXT info{XR_TYPE_HAND_JOINTS_LOCATE_INFO_EXT};
    info.baseSpace = app_space_;
    info.time = time;
    SEMCAGE_XR(locate_hand_joints_(hands_[static_cast<std::size_t>(side)], &info, &locations));
    (side == 0 ? frame.left : frame.right) = to_hand_frame(locations);
  }
}

void XrProgram::frame() {
  XrFrameWaitInfo wait{XR_TYPE_FRAME_WAIT_INFO};
  XrFrameState state{XR_TYPE_FRAME_STATE};
  SEMCAGE_XR(xrWaitFrame(session_, &wait, &state));
  const double cpu0 = thread_cpu_us(), wall0 = wall_us();
  XrFrameBeginInfo begin{XR_TYPE_FRAME_BEGIN_INFO};
  SEMCAGE_XR(xrBeginFrame(session_, &begin));
  const XrTime time = state.predictedDisplayTime;

  XrSpaceLocation head{XR_TYPE_SPACE_LOCATION};
  SEMCAGE_XR(xrLocateSpace(view_space_, app_space_, time, &head));
  XrViewLocateInfo locate{XR_TYPE_VIEW_LOCATE_INFO};
  locate.viewConfigurationType = XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO;
  locate.displayTime = time;
  locate.space = app_space_;
  XrViewState view_state{XR_TYPE_VIEW_STATE};
  std::uint32_t count = 0;
  SEMCAGE_XR(
      xrLocateViews(session_, &locate, &view_state, static_cast<std::uint32_t>(views_.size()), &count, views_.data()));
  if (state_ == XR_SESSION_STATE_FOCUSED) {
    gestures::TrackingFrame tracked;
    tracked.t = to_seconds(time);
    tracked.view = to_view(head, std::span<const XrView>(views_.data(), count));
    locate_hands(time, tracked);
    scene_.track(tracked);
  }
  scene_.poll_voice();
  const double cpu1 = thread_cpu_us();

  constexpr XrViewStateFlags kViewsValid = XR_VIEW_STATE_POSITION_VALID_BIT | XR_VIEW_STATE_ORIENTATION_VALID_BIT;
  XrCompositionLayerProjection layer{XR_TYPE_COMPOSITION_LAYER_PROJECTION};
  const XrCompositionLayerBaseHeader* layers[] = {reinterpret_cast<const XrCompositionLayerBaseHeader*>(&layer)};
  std::uint32_t layer_count = 0;
  bool mirror_open = true;
  if (state.shouldRender == XR_TRUE && (view_state.viewStateFlags & kViewsValid) == kViewsValid &&
      count == swapchains_.size()) {
    scene_.prepare_draw();
    for (std::uint32_t i = 0; i < count; ++i) {
      Swapchain& sc = *swapchains_[i];
      XrSwapchainImageAcquireInfo acquire{XR_TYPE_SWAPCHAIN_IMAGE_ACQUIRE_INFO};
      SEMCAGE_XR(xrAcquireSwapchainImage(sc.handle, &acquire, &sc.last_image));
      XrSwapchainImageWaitInfo wait_image{XR_TYPE_SWAPCHAIN_IMAGE_WAIT_INFO};
      wait_image.timeout = XR_INFINITE_DURATION;
      SEMCAGE_XR(xrWaitSwapchainImage(sc.handle, &wait_image));
      const Eigen::Matrix4d view = eye_view_matrix(views_[i].pose);
      const Eigen::Matrix4d projection = projection_from_fov(views_[i].fov, 0.05, 100.0);
      const GLuint fbo = sc.framebuffers[sc.last_image];
      if (sc.msaa) {
        scene_.draw(sc.msaa->target(), view, projection);
        sc.msaa->blit_to(fbo);
      } else {
        scene_.draw({fbo, 0, 0, sc.width, sc.height}, view, projection);
      }
      // The mirror reads the left eye while its image is still acquired: once released, the
      // compositor may be reading or reusing it (Swapchain Image Management).
      if (i == 0 && graphics_->has_mirror()) mirror_open = graphics_->present_mirror(fbo, sc.width, sc.height);
      XrSwapchainImageReleaseInfo release{XR_TYPE_SWAPCHAIN_IMAGE_RELEASE_INFO};
      SEMCAGE_XR(xrReleaseSwapchainImage(sc.handle, &release));

      XrCompositionLayerProjectionView& pv = projection_views_[i];
      pv = {XR_TYPE_COMPOSITION_LAYER_PROJECTION_VIEW};
      pv.pose = views_[i].pose;
      pv.fov = views_[i].fov;
      pv.subImage.swapchain = sc.handle;
      pv.subImage.imageRect.offset = {0, 0};
      pv.subImage.imageRect.extent = {sc.width, sc.height};
      pv.subImage.imageArrayIndex = 0;
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    layer.space = app_space_;
    layer.viewCount = count;
    layer.views = projection_views_.data();
    layer_count = 1;
  }
  const double cpu2 = thread_cpu_us();

  XrFrameEndInfo end{XR_TYPE_FRAME_END_INFO};
  end.displayTime = time;
  end.environmentBlendMode = blend_mode_;
  end.layerCount = layer_count;
  end.layers = layers;
  stats_.cpu_us.push_back(cpu2 - cpu0);
  stats_.wall_us.push_back(wall_us() - wall0);
  stats_.track_us.push_back(cpu1 - cpu0);
  stats_.draw_us.push_back(cpu2 - cpu1);
  SEMCAGE_XR(xrEndFrame(session_, &end));
  ++frames_;

  if (!mirror_open && !exit_requested_) {
    std::cerr << "the mirror window was closed: ending the session\n";
    exit_requested_ = true;
    SEMCAGE_XR(xrRequestExitSession(session_));
  }
  if (options_.max_frames >= 0 && frames_ >= options_.max_frames && !exit_requested_) {
    exit_requested_ = true;
    SEMCAGE_XR(xrRequestExitSession(session_));
  }
}

void XrProgram::print_stats() const {
  const auto ms = [](double us) { return std::to_string(us / 1000.0).substr(0, 6) + " ms"; };
  std::cerr << "stats: " << stats_.cpu_us.size()
            << " frames; app thread CPU per frame (xrWaitFrame's return to xrEndFrame): mean "
            << ms(mean(stats_.cpu_us)) << ", median " << ms(percentile(stats_.cpu_us, 0.5)) << ", 95th percentile "
            << ms(percentile(stats_.cpu_us, 0.95)) << ", max " << ms(percentile(stats_.cpu_us, 1.0))
            << "; tracking and edits mean " << ms(mean(stats_.track_us)) << ", drawing both eyes mean "
            << ms(mean(stats_.draw_us)) << "; wall mean " << ms(mean(stats_.wall_us)) << "\n";
}

}  // namespace semcage::vr
