// The scripted OpenXR test runtime: a runtime library the OpenXR loader loads like any other
// (XR_RUNTIME_JSON names its manifest), which plays a script (script.h) instead of tracking a
// headset, and writes what the application did to a log the tests read (docs/vr.md).
//
// It implements the loader-runtime negotiation and every core OpenXR 1.0 function (the action
// system as stubs returning XR_ERROR_FUNCTION_UNSUPPORTED: the loader's dispatch table must
// hold a function for every core command), XR_KHR_opengl_enable with XR_MNDX_egl_enable's EGL
// binding and the Xlib binding, and XR_EXT_hand_tracking. It validates what conformant
// runtimes would refuse (call order, handles, frame timing, layers, swapchain use) and logs
// each violation as an `error` line. Swapchain images are GL textures made in the app's
// context (current whenever the app calls into a GL runtime); at xrEndFrame the submitted eyes
// are read back (pixels drawn, a hash) for the log.

#define EGL_NO_X11
#include <EGL/egl.h>
#include <GL/glcorearb.h>

#define XR_USE_PLATFORM_EGL
#define XR_USE_GRAPHICS_API_OPENGL
#include <openxr/openxr.h>
#include <openxr/openxr_platform.h>
#include <openxr/openxr_reflection.h>

#include <dlfcn.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

#include "semcage/core/error.h"
#include "script.h"

// The loader-runtime interface (the loader's loader_interfaces.h, not shipped by Debian's
// libopenxr-dev): the two structures of xrNegotiateLoaderRuntimeInterface.
extern "C" {
enum XrLoaderInterfaceStructs {
  XR_LOADER_INTERFACE_STRUCT_UNINTIALIZED = 0,
  XR_LOADER_INTERFACE_STRUCT_LOADER_INFO = 1,
  XR_LOADER_INTERFACE_STRUCT_API_LAYER_REQUEST = 2,
  XR_LOADER_INTERFACE_STRUCT_RUNTIME_REQUEST = 3,
};
struct XrNegotiateLoaderInfo {
  XrLoaderInterfaceStructs structType;
  uint32_t structVersion;
  size_t structSize;
  uint32_t minInterfaceVersion;
  uint32_t maxInterfaceVersion;
  XrVersion minApiVersion;
  XrVersion maxApiVersion;
};
struct XrNegotiateRuntimeRequest {
  XrLoaderInterfaceStructs structType;
  uint32_t structVersion;
  size_t structSize;
  uint32_t runtimeInterfaceVersion;
  XrVersion runtimeApiVersion;
  PFN_xrGetInstanceProcAddr getInstanceProcAddr;
};
__attribute__((visibility("default"))) XrResult xrNegotiateLoaderRuntimeInterface(
    const XrNegotiateLoaderInfo* loaderInfo, XrNegotiateRuntimeRequest* runtimeRequest);
}

namespace semcage::xr_test {
namespace {

constexpr uint32_t kLoaderInfoStructVersion = 1, kRuntimeInfoStructVersion = 1, kLoaderRuntimeVersion = 1;
constexpr uint32_t kImagesPerSwapchain = 3;
constexpr int kViewCount = 2;

// ---------------------------------------------------------------------------------------------
// Names

const char* result_name(XrResult r) {
  switch (r) {
#define SEMCAGE_CASE(name, value) \
  case name:                      \
    return #name;
    XR_LIST_ENUM_XrResult(SEMCAGE_CASE)
#undef SEMCAGE_CASE
        default : return nullptr;
  }
}

const char* structure_name(XrStructureType t) {
  switch (t) {
#define SEMCAGE_CASE(name, value) \
  case name:                      \
    return #name;
    XR_LIST_ENUM_XrStructureType(SEMCAGE_CASE)
#undef SEMCAGE_CASE
        default : return nullptr;
  }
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

// ---------------------------------------------------------------------------------------------
// The log: one line per event, flushed as written so a crashing app leaves what happened.

class Log {
public:
  void open(const std::string& path) {
    if (path.empty()) return;
    out_.open(path, std::ios::trunc);
    if (!out_) std::cerr << "semcage test runtime: cannot write the log " << path << "\n";
    line("semcage-xr-log 1");
  }
  void line(const std::string& s) {
    if (out_.is_open()) out_ << s << std::endl;
  }
  void close() { out_.close(); }

private:
  std::ofstream out_;
};

// ---------------------------------------------------------------------------------------------
// GL: the few functions the runtime needs, loaded from the app's binding.

struct Gl {
  PFNGLGENTEXTURESPROC GenTextures = nullptr;
  PFNGLDELETETEXTURESPROC DeleteTextures = nullptr;
  PFNGLBINDTEXTUREPROC BindTexture = nullptr;
  PFNGLTEXIMAGE2DPROC TexImage2D = nullptr;
  PFNGLTEXPARAMETERIPROC TexParameteri = nullptr;
  PFNGLGETINTEGERVPROC GetIntegerv = nullptr;
  PFNGLGETTEXIMAGEPROC GetTexImage = nullptr;
  PFNGLPIXELSTOREIPROC PixelStorei = nullptr;
  PFNGLBINDBUFFERPROC BindBuffer = nullptr;
  PFNGLGETERRORPROC GetError = nullptr;
  PFNGLGETSTRINGPROC GetString = nullptr;
  void* (*current_context)() = nullptr;  ///< eglGetCurrentContext / glXGetCurrentContext

  template <typename F>
  bool load(F& f, void* (*get)(const char*), const char* name) {
    f = reinterpret_cast<F>(get(name));
    return f != nullptr;
  }
  bool load_all(void* (*get)(const char*)) {
    return load(GenTextures, get, "glGenTextures") && load(DeleteTextures, get, "glDeleteTextures") &&
           load(BindTexture, get, "glBindTexture") && load(TexImage2D, get, "glTexImage2D") &&
           load(TexParameteri, get, "glTexParameteri") && load(GetIntegerv, get, "glGetIntegerv") &&
           load(GetTexImage, get, "glGetTexImage") && load(PixelStorei, get, "glPixelStorei") &&
           load(BindBuffer, get, "glBindBuffer") && load(GetError, get, "glGetError") &&
           load(GetString, get, "glGetString");
  }
};

PFNEGLGETPROCADDRESSPROC g_egl_get_proc = nullptr;
void* egl_get(const char* name) { return reinterpret_cast<void*>(g_egl_get_proc(name)); }

using GlxGetProc = void (*(*)(const unsigned char*))();
GlxGetProc g_glx_get_proc = nullptr;
void* glx_get(const char* name) {
  return reinterpret_cast<void*>(g_glx_get_proc(reinterpret_cast<const unsigned char*>(name)));
}

// ---------------------------------------------------------------------------------------------
// Poses (double; composition with the identity is exact, so hands in LOCAL come back bit for bit)

struct Pose {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};
Pose compose(const Pose& a, const Pose& b) { return {a.q * b.q, a.p + a.q * b.p}; }
Pose inverse(const Pose& a) {
  const Eigen::Quaterniond c = a.q.conjugate();
  return {c, -(c * a.p)};
}
Pose from_xr(const XrPosef& x) {
  return {Eigen::Quaterniond(x.orientation.w, x.orientation.x, x.orientation.y, x.orientation.z),
          Eigen::Vector3d(x.position.x, x.position.y, x.position.z)};
}
XrPosef to_xr(const Pose& a) {
  XrPosef x;
  x.orientation = {static_cast<float>(a.q.x()), static_cast<float>(a.q.y()), static_cast<float>(a.q.z()),
                   static_cast<float>(a.q.w())};
  x.position = {static_cast<float>(a.p.x()), static_cast<float>(a.p.y()), static_cast<float>(a.p.z())};
  return x;
}

// ---------------------------------------------------------------------------------------------
// Objects. Handles are pointers to these, checked against the live set before use.

struct Instance;
struct Session;

struct Space {
  Session* session;
  XrReferenceSpaceType type;
  Pose pose;  ///< in its reference space
};

struct Swapchain {
  Session* session;
  int id;
  std::int64_t format;
  int width, height;
  std::vector<GLuint> images;
  std::uint32_t next = 0;
  std::deque<std::uint32_t> acquired;  ///< oldest first
  bool oldest_waited = false;
  long released_frame = -1;  ///< frames ended when an image was last released
  int last_released = -1;
};

struct HandTracker {
  Session* session;
  XrHandEXT hand;
};

struct Session {
  Instance* instance;
  XrSessionState state = XR_SESSION_STATE_UNKNOWN;
  bool running = false;
  bool egl = true;
  Gl gl;
  void* context = nullptr;  ///< the app's GL context at xrCreateSession
  long frames_waited = 0, frames_ended = 0;
  bool waited = false, in_frame = false;
  XrTime waited_time = 0, frame_time = 0;
  long frame_index = -1;  ///< of the frame in progress
  int hand_locates = 0;
  double cpu_at_wait = 0, wall_at_wait = 0;
  std::size_t timeline_next = 0;
  bool stop_requested = false;
  double wall_start = -1;
};

struct Instance {
  Script script;
  std::set<std::string> extensions;
  bool gl_requirements_asked = false;
  bool lost = false;
  std::deque<XrEventDataBuffer> events;
  std::vector<XrTime> frame_times;  ///< of the scripted frames
  XrTime period = 11111111;
  std::vector<std::string> paths{""};
  Session* session = nullptr;
  int next_swapchain_id = 1;
  Log log;
};

std::recursive_mutex g_mutex;
Instance* g_instance = nullptr;
std::set<const void*> g_live;  // every live object

template <typename T>
T* live(T* p) {
  return p != nullptr && g_live.count(p) ? p : nullptr;
}
template <typename T, typename H>
T* object(H handle) {
  return live(reinterpret_cast<T*>(handle));
}
template <typename H, typename T>
H handle_of(T* p) {
  g_live.insert(p);
  return reinterpret_cast<H>(p);
}
template <typename T>
void release(T* p) {
  g_live.erase(p);
  delete p;
}

double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}
double wall_us() {
  using namespace std::chrono;
  return duration<double, std::micro>(steady_clock::now().time_since_epoch()).count();
}

/// Logs a violation of the specification and returns its result.
XrResult fail(XrResult r, const std::string& call, const std::string& what) {
  if (g_instance) g_instance->log.line("error " + call + " " + (result_name(r) ? result_name(r) : "?") + ": " + what);
  std::cerr << "semcage test runtime: " << call << ": " << what << "\n";
  return r;
}

template <typename T>
bool is_type(const T* s, XrStructureType t) {
  return s != nullptr && s->type == t;
}

/// The two-call idiom: reports the count, fills up to capacity.
template <typename T, typename Fill>
XrResult two_call(const char* call, uint32_t capacity, uint32_t* count, T* out, std::size_t n, Fill fill) {
  if (count == nullptr) return fail(XR_ERROR_VALIDATION_FAILURE, call, "the count output is null");
  *count = static_cast<uint32_t>(n);
  if (capacity == 0) return XR_SUCCESS;
  if (capacity < n) return XR_ERROR_SIZE_INSUFFICIENT;
  if (out == nullptr) return fail(XR_ERROR_VALIDATION_FAILURE, call, "the array is null");
  for (std::size_t i = 0; i < n; ++i) fill(out[i], i);
  return XR_SUCCESS;
}

// ---------------------------------------------------------------------------------------------
// The script's world

/// The script SEMCAGE_XR_SCRIPT names (read once, again when the variable changes), or the
/// default: a still head, no hands, focused until the app ends the session. A bad script is
/// reported on stderr and fails.
const Script* current_script() {
  static std::string loaded_path;
  static std::unique_ptr<Script> script;
  const char* env = std::getenv("SEMCAGE_XR_SCRIPT");
  const std::string path = env != nullptr ? env : "";
  if (script && path == loaded_path) return script.get();
  script.reset();
  loaded_path = path;
  try {
    if (path.empty()) {
      script = std::make_unique<Script>();
      script->timeline = {{0, "focused"}};
    } else {
      script = std::make_unique<Script>(read_script(path));
    }
  } catch (const std::exception& e) {
    std::cerr << "semcage test runtime: " << e.what() << "\n";
    return nullptr;
  }
  return script.get();
}

bool load_script(Script& out) {
  const Script* s = current_script();
  if (s == nullptr) return false;
  out = *s;
  return true;
}

const char* const kExtensions[] = {XR_KHR_OPENGL_ENABLE_EXTENSION_NAME, XR_MNDX_EGL_ENABLE_EXTENSION_NAME,
                                   XR_EXT_HAND_TRACKING_EXTENSION_NAME};
uint32_t extension_version(const std::string& name) {
  if (name == XR_KHR_OPENGL_ENABLE_EXTENSION_NAME) return XR_KHR_opengl_enable_SPEC_VERSION;
  if (name == XR_MNDX_EGL_ENABLE_EXTENSION_NAME) return XR_MNDX_egl_enable_SPEC_VERSION;
  return XR_EXT_hand_tracking_SPEC_VERSION;
}
std::vector<std::string> offered_extensions(const Script& s) {
  std::vector<std::string> out;
  for (const char* e : kExtensions)
    if (std::find(s.without.begin(), s.without.end(), e) == s.without.end()) out.emplace_back(e);
  return out;
}

/// The scripted frame shown at `time`: the last frame not after it, or -1 past the stream.
long frame_at(const Instance& in, XrTime time) {
  const auto& ts = in.frame_times;
  if (in.script.frames.empty()) return -1;
  if (time > ts.back() + in.period / 2) return -1;
  const auto it = std::upper_bound(ts.begin(), ts.end(), time);
  return it == ts.begin() ? 0 : static_cast<long>(it - ts.begin()) - 1;
}

XrTime time_of_frame(const Instance& in, long k) {
  if (!in.frame_times.empty()) {
    const long last = static_cast<long>(in.frame_times.size()) - 1;
    return k <= last ? in.frame_times[static_cast<std::size_t>(k)] : in.frame_times.back() + (k - last) * in.period;
  }
  return 1000000000LL + static_cast<XrTime>(std::llround(static_cast<double>(k) * 1e9 / in.script.frame_rate));
}

/// The head at `time`, and its field of view; false when the script has no view then.
bool head_at(const Instance& in, XrTime time, Pose& head, gestures::View& view) {
  const long k = frame_at(in, time);
  if (in.script.frames.empty()) {
    view = gestures::View{};
    view.valid = true;
    view.position = Eigen::Vector3d(0, 1.6, 0);
  } else {
    const std::size_t i = k < 0 ? in.script.frames.size() - 1 : static_cast<std::size_t>(k);
    view = in.script.frames[i].view;
  }
  head.q = view.orientation;
  head.p = view.position;
  return view.valid;
}

/// A space's pose in the world (LOCAL and STAGE are the world; VIEW is the head).
bool world_pose(const Instance& in, const Space& s, XrTime time, Pose& out) {
  Pose base;
  bool valid = true;
  if (s.type == XR_REFERENCE_SPACE_TYPE_VIEW) {
    gestures::View v;
    valid = head_at(in, time, base, v);
  }
  out = compose(base, s.pose);
  return valid;
}

// ---------------------------------------------------------------------------------------------
// Session states

void queue_state(Session& s, XrSessionState state) {
  s.state = state;
  XrEventDataBuffer b{XR_TYPE_EVENT_DATA_BUFFER};
  auto& e = *reinterpret_cast<XrEventDataSessionStateChanged*>(&b);
  e.type = XR_TYPE_EVENT_DATA_SESSION_STATE_CHANGED;
  e.next = nullptr;
  e.session = reinterpret_cast<XrSession>(&s);
  e.state = state;
  e.time = time_of_frame(*s.instance, s.frames_waited);
  s.instance->events.push_back(b);
  s.instance->log.line(std::string("state ") + state_name(state));
}

int running_level(XrSessionState s) {
  switch (s) {
    case XR_SESSION_STATE_SYNCHRONIZED:
      return 1;
    case XR_SESSION_STATE_VISIBLE:
      return 2;
    case XR_SESSION_STATE_FOCUSED:
      return 3;
    default:
      return 0;
  }
}
XrSessionState running_state(int level) {
  return level == 1 ? XR_SESSION_STATE_SYNCHRONIZED : level == 2 ? XR_SESSION_STATE_VISIBLE : XR_SESSION_STATE_FOCUSED;
}

/// Moves a running session to `target` through the states between (focused -> visible ->
/// synchronized -> stopping, and up).
void go_to(Session& s, const std::string& target) {
  if (s.state == XR_SESSION_STATE_LOSS_PENDING || s.state == XR_SESSION_STATE_STOPPING) return;
  if (target == "loss-pending") {
    queue_state(s, XR_SESSION_STATE_LOSS_PENDING);
    return;
  }
  if (target == "instance-loss") {
    XrEventDataBuffer b{XR_TYPE_EVENT_DATA_BUFFER};
    auto& e = *reinterpret_cast<XrEventDataInstanceLossPending*>(&b);
    e.type = XR_TYPE_EVENT_DATA_INSTANCE_LOSS_PENDING;
    e.next = nullptr;
    e.lossTime = time_of_frame(*s.instance, s.frames_waited);
    s.instance->events.push_back(b);
    s.instance->log.line("instance-loss-pending");
    return;
  }
  if (!s.running) return;
  const int want = target == "synchronized" ? 1 : target == "visible" ? 2 : target == "focused" ? 3 : 0;
  int level = std::max(1, running_level(s.state));
  if (running_level(s.state) == 0) queue_state(s, XR_SESSION_STATE_SYNCHRONIZED);
  while (level < std::max(want, 1)) queue_state(s, running_state(++level));
  while (level > std::max(want, 1)) queue_state(s, running_state(--level));
  if (target == "stopping") queue_state(s, XR_SESSION_STATE_STOPPING);
}

void apply_timeline(Session& s) {
  const auto& tl = s.instance->script.timeline;
  while (s.timeline_next < tl.size() && tl[s.timeline_next].frame <= s.frames_ended)
    go_to(s, tl[s.timeline_next++].state);
  if (!s.stop_requested && s.frames_ended >= s.instance->script.max_frames && s.running) {
    s.stop_requested = true;
    s.instance->log.line("note stopping after " + std::to_string(s.frames_ended) + " frames (max-frames)");
    go_to(s, "stopping");
  }
}

// ---------------------------------------------------------------------------------------------
// GL images

bool context_current(const Session& s) {
  return s.gl.current_context == nullptr || s.gl.current_context() == s.context;
}

struct SavedGl {
  GLint texture = 0, unpack = 0, pack = 0, pack_alignment = 4;
};
SavedGl save_gl(const Gl& gl) {
  SavedGl g;
  gl.GetIntegerv(GL_TEXTURE_BINDING_2D, &g.texture);
  gl.GetIntegerv(GL_PIXEL_UNPACK_BUFFER_BINDING, &g.unpack);
  gl.GetIntegerv(GL_PIXEL_PACK_BUFFER_BINDING, &g.pack);
  gl.GetIntegerv(GL_PACK_ALIGNMENT, &g.pack_alignment);
  gl.BindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
  gl.BindBuffer(GL_PIXEL_PACK_BUFFER, 0);
  return g;
}
void restore_gl(const Gl& gl, const SavedGl& g) {
  gl.BindTexture(GL_TEXTURE_2D, static_cast<GLuint>(g.texture));
  gl.BindBuffer(GL_PIXEL_UNPACK_BUFFER, static_cast<GLuint>(g.unpack));
  gl.BindBuffer(GL_PIXEL_PACK_BUFFER, static_cast<GLuint>(g.pack));
  gl.PixelStorei(GL_PACK_ALIGNMENT, g.pack_alignment);
}

/// Reads an image's rect back: the pixels unlike its corner pixel, and an FNV-1a hash.
void read_image(const Session& s, const Swapchain& sc, GLuint texture, const XrRect2Di& rect, long* drawn,
                std::uint32_t* hash, const std::string& ppm) {
  const Gl& gl = s.gl;
  const SavedGl saved = save_gl(gl);
  std::vector<std::uint8_t> rgba(4 * static_cast<std::size_t>(sc.width) * static_cast<std::size_t>(sc.height));
  gl.BindTexture(GL_TEXTURE_2D, texture);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.GetTexImage(GL_TEXTURE_2D, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  restore_gl(gl, saved);
  std::uint32_t h = 2166136261u;
  long count = 0;
  const auto at = [&](int x, int y) { return &rgba[4 * (static_cast<std::size_t>(y) * sc.width + x)]; };
  const std::uint8_t* corner = at(rect.offset.x, rect.offset.y);
  for (int y = rect.offset.y; y < rect.offset.y + rect.extent.height; ++y)
    for (int x = rect.offset.x; x < rect.offset.x + rect.extent.width; ++x) {
      const std::uint8_t* p = at(x, y);
      if (p[0] != corner[0] || p[1] != corner[1] || p[2] != corner[2]) ++count;
      for (int c = 0; c < 4; ++c) h = (h ^ p[c]) * 16777619u;
    }
  *drawn = count;
  *hash = h;
  if (!ppm.empty()) {
    std::ofstream out(ppm, std::ios::binary);
    out << "P6\n" << rect.extent.width << " " << rect.extent.height << "\n255\n";
    for (int y = rect.offset.y + rect.extent.height - 1; y >= rect.offset.y; --y)  // GL's row 0 is the bottom
      for (int x = rect.offset.x; x < rect.offset.x + rect.extent.width; ++x)
        out.write(reinterpret_cast<const char*>(at(x, y)), 3);
  }
}

// ---------------------------------------------------------------------------------------------
// Instance

XRAPI_ATTR XrResult XRAPI_CALL EnumerateApiLayerProperties(uint32_t capacity, uint32_t* count,
                                                           XrApiLayerProperties* properties) {
  return two_call("xrEnumerateApiLayerProperties", capacity, count, properties, 0,
                  [](XrApiLayerProperties&, std::size_t) {});
}

XRAPI_ATTR XrResult XRAPI_CALL EnumerateInstanceExtensionProperties(const char* layer, uint32_t capacity,
                                                                    uint32_t* count,
                                                                    XrExtensionProperties* properties) {
  std::lock_guard lock(g_mutex);
  if (layer != nullptr && *layer != '\0') return XR_ERROR_API_LAYER_NOT_PRESENT;
  const Script* script = current_script();
  if (script == nullptr) return XR_ERROR_RUNTIME_FAILURE;
  const std::vector<std::string> names = offered_extensions(*script);
  for (uint32_t i = 0; properties != nullptr && i < std::min<std::size_t>(capacity, names.size()); ++i)
    if (properties[i].type != XR_TYPE_EXTENSION_PROPERTIES)
      return fail(XR_ERROR_VALIDATION_FAILURE, "xrEnumerateInstanceExtensionProperties",
                  "a property is not XR_TYPE_EXTENSION_PROPERTIES");
  return two_call("xrEnumerateInstanceExtensionProperties", capacity, count, properties, names.size(),
                  [&](XrExtensionProperties& p, std::size_t i) {
                    std::snprintf(p.extensionName, sizeof p.extensionName, "%s", names[i].c_str());
                    p.extensionVersion = extension_version(names[i]);
                  });
}

XRAPI_ATTR XrResult XRAPI_CALL CreateInstance(const XrInstanceCreateInfo* info, XrInstance* instance) {
  std::lock_guard lock(g_mutex);
  if (!is_type(info, XR_TYPE_INSTANCE_CREATE_INFO) || instance == nullptr)
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrCreateInstance", "bad XrInstanceCreateInfo");
  if (g_instance != nullptr) return fail(XR_ERROR_LIMIT_REACHED, "xrCreateInstance", "one instance at a time");
  const XrVersion v = info->applicationInfo.apiVersion;
  if (XR_VERSION_MAJOR(v) != 1 || XR_VERSION_MINOR(v) != 0) return XR_ERROR_API_VERSION_UNSUPPORTED;
  auto in = std::make_unique<Instance>();
  if (!load_script(in->script)) return XR_ERROR_RUNTIME_FAILURE;
  const std::vector<std::string> offered = offered_extensions(in->script);
  std::string list;
  for (uint32_t i = 0; i < info->enabledExtensionCount; ++i) {
    const std::string e = info->enabledExtensionNames[i];
    if (std::find(offered.begin(), offered.end(), e) == offered.end()) return XR_ERROR_EXTENSION_NOT_PRESENT;
    in->extensions.insert(e);
    list += " " + e;
  }
  const char* log = std::getenv("SEMCAGE_XR_LOG");
  in->log.open(log != nullptr && *log != '\0' ? log : in->script.log_path);
  // Frame times: the stream's, in nanoseconds; XrTime must be positive, so a stream starting at
  // or before 0 is shifted to start at 1 s.
  const auto& frames = in->script.frames;
  if (!frames.empty()) {
    const double offset = frames.front().t > 0.0 ? 0.0 : 1.0 - frames.front().t;
    if (offset != 0.0) in->log.line("note times shifted by " + std::to_string(offset) + " s (XrTime must be positive)");
    for (const auto& f : frames) in->frame_times.push_back(static_cast<XrTime>(std::llround((f.t + offset) * 1e9)));
    if (frames.size() > 1)
      in->period = (in->frame_times.back() - in->frame_times.front()) / static_cast<XrTime>(frames.size() - 1);
  } else {
    in->period = static_cast<XrTime>(std::llround(1e9 / in->script.frame_rate));
  }
  in->log.line("instance app " + std::string(info->applicationInfo.applicationName) + " api " +
               std::to_string(XR_VERSION_MAJOR(v)) + "." + std::to_string(XR_VERSION_MINOR(v)) + "." +
               std::to_string(XR_VERSION_PATCH(v)) + " extensions" + list);
  in->log.line("script " + in->script.source + " frames " + std::to_string(in->script.scripted_frames()));
  g_instance = in.release();
  *instance = handle_of<XrInstance>(g_instance);
  return XR_SUCCESS;
}

void destroy_session(Session* s);

XRAPI_ATTR XrResult XRAPI_CALL DestroyInstance(XrInstance instance) {
  std::lock_guard lock(g_mutex);
  Instance* in = object<Instance>(instance);
  if (in == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (in->session != nullptr) destroy_session(in->session);
  in->log.line("destroy-instance");
  in->log.close();
  g_instance = nullptr;
  release(in);
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL GetInstanceProperties(XrInstance instance, XrInstanceProperties* p) {
  std::lock_guard lock(g_mutex);
  if (object<Instance>(instance) == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (!is_type(p, XR_TYPE_INSTANCE_PROPERTIES))
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrGetInstanceProperties", "not XR_TYPE_INSTANCE_PROPERTIES");
  p->runtimeVersion = XR_MAKE_VERSION(0, 1, 0);
  std::snprintf(p->runtimeName, sizeof p->runtimeName, "semcage scripted test runtime");
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL PollEvent(XrInstance instance, XrEventDataBuffer* event) {
  std::lock_guard lock(g_mutex);
  Instance* in = object<Instance>(instance);
  if (in == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (event == nullptr) return fail(XR_ERROR_VALIDATION_FAILURE, "xrPollEvent", "null event buffer");
  if (in->events.empty()) return XR_EVENT_UNAVAILABLE;
  *event = in->events.front();
  in->events.pop_front();
  if (event->type == XR_TYPE_EVENT_DATA_INSTANCE_LOSS_PENDING) in->lost = true;
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL ResultToString(XrInstance instance, XrResult value,
                                              char buffer[XR_MAX_RESULT_STRING_SIZE]) {
  std::lock_guard lock(g_mutex);
  if (object<Instance>(instance) == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (const char* n = result_name(value))
    std::snprintf(buffer, XR_MAX_RESULT_STRING_SIZE, "%s", n);
  else
    std::snprintf(buffer, XR_MAX_RESULT_STRING_SIZE, "XR_UNKNOWN_%s_%d", value < 0 ? "FAILURE" : "SUCCESS",
                  static_cast<int>(value));
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL StructureTypeToString(XrInstance instance, XrStructureType value,
                                                     char buffer[XR_MAX_STRUCTURE_NAME_SIZE]) {
  std::lock_guard lock(g_mutex);
  if (object<Instance>(instance) == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (const char* n = structure_name(value))
    std::snprintf(buffer, XR_MAX_STRUCTURE_NAME_SIZE, "%s", n);
  else
    std::snprintf(buffer, XR_MAX_STRUCTURE_NAME_SIZE, "XR_UNKNOWN_STRUCTURE_TYPE_%d", static_cast<int>(value));
  return XR_SUCCESS;
}

constexpr XrSystemId kSystem = 1;

XRAPI_ATTR XrResult XRAPI_CALL GetSystem(XrInstance instance, const XrSystemGetInfo* info, XrSystemId* system) {
  std::lock_guard lock(g_mutex);
  Instance* in = object<Instance>(instance);
  if (in == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (!is_type(info, XR_TYPE_SYSTEM_GET_INFO) || system == nullptr)
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrGetSystem", "bad XrSystemGetInfo");
  if (info->formFactor != XR_FORM_FACTOR_HEAD_MOUNTED_DISPLAY) return XR_ERROR_FORM_FACTOR_UNSUPPORTED;
  if (!in->script.hmd) {
    in->log.line("system none (no-hmd)");
    return XR_ERROR_FORM_FACTOR_UNAVAILABLE;
  }
  *system = kSystem;
  in->log.line("system hmd");
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL GetSystemProperties(XrInstance instance, XrSystemId system, XrSystemProperties* p) {
  std::lock_guard lock(g_mutex);
  Instance* in = object<Instance>(instance);
  if (in == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (system != kSystem) return XR_ERROR_SYSTEM_INVALID;
  if (!is_type(p, XR_TYPE_SYSTEM_PROPERTIES))
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrGetSystemProperties", "not XR_TYPE_SYSTEM_PROPERTIES");
  p->systemId = kSystem;
  p->vendorId = 0x5eca;
  std::snprintf(p->systemName, sizeof p->systemName, "semcage scripted headset");
  p->graphicsProperties.maxSwapchainImageWidth = 4096;
  p->graphicsProperties.maxSwapchainImageHeight = 4096;
  p->graphicsProperties.maxLayerCount = XR_MIN_COMPOSITION_LAYERS_SUPPORTED;
  p->trackingProperties.orientationTracking = XR_TRUE;
  p->trackingProperties.positionTracking = XR_TRUE;
  for (auto* n = static_cast<XrBaseOutStructure*>(p->next); n != nullptr; n = n->next)
    if (n->type == XR_TYPE_SYSTEM_HAND_TRACKING_PROPERTIES_EXT &&
        in->extensions.count(XR_EXT_HAND_TRACKING_EXTENSION_NAME))
      reinterpret_cast<XrSystemHandTrackingPropertiesEXT*>(n)->supportsHandTracking =
          in->script.hand_tracking ? XR_TRUE : XR_FALSE;
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL EnumerateEnvironmentBlendModes(XrInstance instance, XrSystemId system,
                                                              XrViewConfigurationType type, uint32_t capacity,
                                                              uint32_t* count, XrEnvironmentBlendMode* modes) {
  std::lock_guard lock(g_mutex);
  if (object<Instance>(instance) == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (system != kSystem) return XR_ERROR_SYSTEM_INVALID;
  if (type != XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO) return XR_ERROR_VIEW_CONFIGURATION_TYPE_UNSUPPORTED;
  return two_call("xrEnumerateEnvironmentBlendModes", capacity, count, modes, 1,
                  [](XrEnvironmentBlendMode& m, std::size_t) { m = XR_ENVIRONMENT_BLEND_MODE_OPAQUE; });
}

XRAPI_ATTR XrResult XRAPI_CALL EnumerateViewConfigurations(XrInstance instance, XrSystemId system, uint32_t capacity,
                                                           uint32_t* count, XrViewConfigurationType* types) {
  std::lock_guard lock(g_mutex);
  if (object<Instance>(instance) == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (system != kSystem) return XR_ERROR_SYSTEM_INVALID;
  return two_call("xrEnumerateViewConfigurations", capacity, count, types, 1,
                  [](XrViewConfigurationType& t, std::size_t) { t = XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO; });
}

XRAPI_ATTR XrResult XRAPI_CALL GetViewConfigurationProperties(XrInstance instance, XrSystemId system,
                                                              XrViewConfigurationType type,
                                                              XrViewConfigurationProperties* p) {
  std::lock_guard lock(g_mutex);
  if (object<Instance>(instance) == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (system != kSystem) return XR_ERROR_SYSTEM_INVALID;
  if (type != XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO) return XR_ERROR_VIEW_CONFIGURATION_TYPE_UNSUPPORTED;
  if (!is_type(p, XR_TYPE_VIEW_CONFIGURATION_PROPERTIES))
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrGetViewConfigurationProperties", "bad output");
  p->viewConfigurationType = type;
  p->fovMutable = XR_FALSE;
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL EnumerateViewConfigurationViews(XrInstance instance, XrSystemId system,
                                                               XrViewConfigurationType type, uint32_t capacity,
                                                               uint32_t* count, XrViewConfigurationView* views) {
  std::lock_guard lock(g_mutex);
  Instance* in = object<Instance>(instance);
  if (in == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (system != kSystem) return XR_ERROR_SYSTEM_INVALID;
  if (type != XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO) return XR_ERROR_VIEW_CONFIGURATION_TYPE_UNSUPPORTED;
  return two_call("xrEnumerateViewConfigurationViews", capacity, count, views, kViewCount,
                  [&](XrViewConfigurationView& v, std::size_t) {
                    v.recommendedImageRectWidth = static_cast<uint32_t>(in->script.eye_width);
                    v.recommendedImageRectHeight = static_cast<uint32_t>(in->script.eye_height);
                    v.maxImageRectWidth = v.maxImageRectHeight = 4096;
                    v.recommendedSwapchainSampleCount = 1;
                    v.maxSwapchainSampleCount = 1;
                  });
}

XRAPI_ATTR XrResult XRAPI_CALL GetOpenGLGraphicsRequirementsKHR(XrInstance instance, XrSystemId system,
                                                                XrGraphicsRequirementsOpenGLKHR* r) {
  std::lock_guard lock(g_mutex);
  Instance* in = object<Instance>(instance);
  if (in == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (system != kSystem) return XR_ERROR_SYSTEM_INVALID;
  if (!is_type(r, XR_TYPE_GRAPHICS_REQUIREMENTS_OPENGL_KHR))
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrGetOpenGLGraphicsRequirementsKHR", "bad output");
  r->minApiVersionSupported = XR_MAKE_VERSION(3, 3, 0);
  r->maxApiVersionSupported = XR_MAKE_VERSION(4, 6, 0);
  in->gl_requirements_asked = true;
  return XR_SUCCESS;
}

// ---------------------------------------------------------------------------------------------
// Session

XRAPI_ATTR XrResult XRAPI_CALL CreateSession(XrInstance instance, const XrSessionCreateInfo* info, XrSession* session) {
  std::lock_guard lock(g_mutex);
  Instance* in = object<Instance>(instance);
  if (in == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (in->lost) return XR_ERROR_INSTANCE_LOST;
  if (!is_type(info, XR_TYPE_SESSION_CREATE_INFO) || session == nullptr)
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrCreateSession", "bad XrSessionCreateInfo");
  if (info->systemId != kSystem) return XR_ERROR_SYSTEM_INVALID;
  if (!in->gl_requirements_asked)
    return fail(XR_ERROR_GRAPHICS_REQUIREMENTS_CALL_MISSING, "xrCreateSession",
                "xrGetOpenGLGraphicsRequirementsKHR was not called first");
  if (in->session != nullptr) return fail(XR_ERROR_LIMIT_REACHED, "xrCreateSession", "one session at a time");
  auto s = std::make_unique<Session>();
  s->instance = in;
  std::string binding;
  for (auto* n = static_cast<const XrBaseInStructure*>(info->next); n != nullptr; n = n->next) {
    if (n->type == XR_TYPE_GRAPHICS_BINDING_EGL_MNDX) {
      if (!in->extensions.count(XR_MNDX_EGL_ENABLE_EXTENSION_NAME))
        return fail(XR_ERROR_VALIDATION_FAILURE, "xrCreateSession",
                    "an EGL binding without XR_MNDX_egl_enable enabled");
      const auto* b = reinterpret_cast<const XrGraphicsBindingEGLMNDX*>(n);
      if (b->getProcAddress == nullptr || b->display == EGL_NO_DISPLAY || b->context == EGL_NO_CONTEXT)
        return fail(XR_ERROR_GRAPHICS_DEVICE_INVALID, "xrCreateSession",
                    "the EGL binding lacks a display, context or getProcAddress");
      g_egl_get_proc = b->getProcAddress;
      if (!s->gl.load_all(egl_get))
        return fail(XR_ERROR_GRAPHICS_DEVICE_INVALID, "xrCreateSession", "eglGetProcAddress gives no GL functions");
      s->gl.current_context = reinterpret_cast<void* (*)()>(egl_get("eglGetCurrentContext"));
      s->context = b->context;
      s->egl = true;
      binding = "egl";
      break;
    }
    if (n->type == XR_TYPE_GRAPHICS_BINDING_OPENGL_XLIB_KHR) {
      void* lib = dlopen("libGL.so.1", RTLD_NOW | RTLD_LOCAL);
      if (lib != nullptr) g_glx_get_proc = reinterpret_cast<GlxGetProc>(dlsym(lib, "glXGetProcAddressARB"));
      if (g_glx_get_proc == nullptr || !s->gl.load_all(glx_get))
        return fail(XR_ERROR_GRAPHICS_DEVICE_INVALID, "xrCreateSession", "libGL.so.1 gives no GL functions");
      s->gl.current_context = reinterpret_cast<void* (*)()>(glx_get("glXGetCurrentContext"));
      struct XlibBinding {  // XrGraphicsBindingOpenGLXlibKHR without Xlib's types
        XrStructureType type;
        const void* next;
        void* xDisplay;
        uint32_t visualid;
        void* glxFBConfig;
        unsigned long glxDrawable;
        void* glxContext;
      };
      const auto* b = reinterpret_cast<const XlibBinding*>(n);
      if (b->xDisplay == nullptr || b->glxContext == nullptr)
        return fail(XR_ERROR_GRAPHICS_DEVICE_INVALID, "xrCreateSession", "the Xlib binding lacks a display or context");
      s->context = b->glxContext;
      s->egl = false;
      binding = "xlib";
      break;
    }
  }
  if (binding.empty())
    return fail(XR_ERROR_GRAPHICS_DEVICE_INVALID, "xrCreateSession",
                "no XrGraphicsBindingEGLMNDX or XrGraphicsBindingOpenGLXlibKHR in the next chain");
  if (!context_current(*s))
    return fail(XR_ERROR_GRAPHICS_DEVICE_INVALID, "xrCreateSession", "the binding's GL context is not current");
  const auto* renderer = reinterpret_cast<const char*>(s->gl.GetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(s->gl.GetString(GL_VERSION));
  in->log.line("session binding " + binding + " renderer " + (renderer ? renderer : "?") + " version " +
               (version ? version : "?"));
  in->session = s.release();
  *session = handle_of<XrSession>(in->session);
  queue_state(*in->session, XR_SESSION_STATE_IDLE);
  queue_state(*in->session, XR_SESSION_STATE_READY);
  return XR_SUCCESS;
}

std::vector<Space*> g_spaces;
std::vector<Swapchain*> g_swapchains;
std::vector<HandTracker*> g_trackers;

void destroy_swapchain(Swapchain* sc) {
  if (!sc->images.empty()) {
    if (context_current(*sc->session))
      sc->session->gl.DeleteTextures(static_cast<GLsizei>(sc->images.size()), sc->images.data());
    else
      fail(XR_ERROR_GRAPHICS_DEVICE_INVALID, "xrDestroySwapchain",
           "swapchain " + std::to_string(sc->id) + ": the session's GL context is not current (its images leak)");
  }
  g_swapchains.erase(std::remove(g_swapchains.begin(), g_swapchains.end(), sc), g_swapchains.end());
  release(sc);
}

void destroy_session(Session* s) {
  for (Swapchain* sc : std::vector<Swapchain*>(g_swapchains))
    if (sc->session == s) destroy_swapchain(sc);
  for (Space* sp : std::vector<Space*>(g_spaces))
    if (sp->session == s) {
      g_spaces.erase(std::remove(g_spaces.begin(), g_spaces.end(), sp), g_spaces.end());
      release(sp);
    }
  for (HandTracker* h : std::vector<HandTracker*>(g_trackers))
    if (h->session == s) {
      g_trackers.erase(std::remove(g_trackers.begin(), g_trackers.end(), h), g_trackers.end());
      release(h);
    }
  s->instance->log.line("destroy-session");
  s->instance->session = nullptr;
  release(s);
}

XRAPI_ATTR XrResult XRAPI_CALL DestroySession(XrSession session) {
  std::lock_guard lock(g_mutex);
  Session* s = object<Session>(session);
  if (s == nullptr) return XR_ERROR_HANDLE_INVALID;
  destroy_session(s);
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL BeginSession(XrSession session, const XrSessionBeginInfo* info) {
  std::lock_guard lock(g_mutex);
  Session* s = object<Session>(session);
  if (s == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (s->instance->lost) return XR_ERROR_INSTANCE_LOST;
  if (!is_type(info, XR_TYPE_SESSION_BEGIN_INFO))
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrBeginSession", "bad XrSessionBeginInfo");
  if (s->running) return fail(XR_ERROR_SESSION_RUNNING, "xrBeginSession", "already running");
  if (s->state != XR_SESSION_STATE_READY) return fail(XR_ERROR_SESSION_NOT_READY, "xrBeginSession", "not READY");
  if (info->primaryViewConfigurationType != XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO)
    return XR_ERROR_VIEW_CONFIGURATION_TYPE_UNSUPPORTED;
  s->running = true;
  s->instance->log.line("begin-session stereo");
  s->wall_start = -1;
  apply_timeline(*s);
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL EndSession(XrSession session) {
  std::lock_guard lock(g_mutex);
  Session* s = object<Session>(session);
  if (s == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (!s->running) return fail(XR_ERROR_SESSION_NOT_RUNNING, "xrEndSession", "not running");
  if (s->state != XR_SESSION_STATE_STOPPING)
    return fail(XR_ERROR_SESSION_NOT_STOPPING, "xrEndSession", std::string("in state ") + state_name(s->state));
  s->running = false;
  s->instance->log.line("end-session frames " + std::to_string(s->frames_ended));
  queue_state(*s, XR_SESSION_STATE_IDLE);
  queue_state(*s, XR_SESSION_STATE_EXITING);
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL RequestExitSession(XrSession session) {
  std::lock_guard lock(g_mutex);
  Session* s = object<Session>(session);
  if (s == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (!s->running) return fail(XR_ERROR_SESSION_NOT_RUNNING, "xrRequestExitSession", "not running");
  s->instance->log.line("request-exit");
  s->stop_requested = true;
  go_to(*s, "stopping");
  return XR_SUCCESS;
}

// ---------------------------------------------------------------------------------------------
// Spaces

const XrReferenceSpaceType kSpaces[] = {XR_REFERENCE_SPACE_TYPE_VIEW, XR_REFERENCE_SPACE_TYPE_LOCAL,
                                        XR_REFERENCE_SPACE_TYPE_STAGE};

XRAPI_ATTR XrResult XRAPI_CALL EnumerateReferenceSpaces(XrSession session, uint32_t capacity, uint32_t* count,
                                                        XrReferenceSpaceType* spaces) {
  std::lock_guard lock(g_mutex);
  if (object<Session>(session) == nullptr) return XR_ERROR_HANDLE_INVALID;
  return two_call("xrEnumerateReferenceSpaces", capacity, count, spaces, 3,
                  [](XrReferenceSpaceType& t, std::size_t i) { t = kSpaces[i]; });
}

XRAPI_ATTR XrResult XRAPI_CALL CreateReferenceSpace(XrSession session, const XrReferenceSpaceCreateInfo* info,
                                                    XrSpace* space) {
  std::lock_guard lock(g_mutex);
  Session* s = object<Session>(session);
  if (s == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (!is_type(info, XR_TYPE_REFERENCE_SPACE_CREATE_INFO) || space == nullptr)
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrCreateReferenceSpace", "bad XrReferenceSpaceCreateInfo");
  if (std::find(std::begin(kSpaces), std::end(kSpaces), info->referenceSpaceType) == std::end(kSpaces))
    return XR_ERROR_REFERENCE_SPACE_UNSUPPORTED;
  const Pose p = from_xr(info->poseInReferenceSpace);
  if (std::abs(p.q.norm() - 1.0) > 1e-3)
    return fail(XR_ERROR_POSE_INVALID, "xrCreateReferenceSpace", "orientation not unit");
  auto* sp = new Space{s, info->referenceSpaceType, p};
  g_spaces.push_back(sp);
  *space = handle_of<XrSpace>(sp);
  const char* name = info->referenceSpaceType == XR_REFERENCE_SPACE_TYPE_VIEW    ? "VIEW"
                     : info->referenceSpaceType == XR_REFERENCE_SPACE_TYPE_LOCAL ? "LOCAL"
                                                                                 : "STAGE";
  s->instance->log.line(std::string("space ") + name);
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL GetReferenceSpaceBoundsRect(XrSession session, XrReferenceSpaceType,
                                                           XrExtent2Df* bounds) {
  std::lock_guard lock(g_mutex);
  if (object<Session>(session) == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (bounds == nullptr) return XR_ERROR_VALIDATION_FAILURE;
  *bounds = {0.f, 0.f};
  return XR_SPACE_BOUNDS_UNAVAILABLE;
}

XRAPI_ATTR XrResult XRAPI_CALL LocateSpace(XrSpace space, XrSpace base, XrTime time, XrSpaceLocation* location) {
  std::lock_guard lock(g_mutex);
  Space* a = object<Space>(space);
  Space* b = object<Space>(base);
  if (a == nullptr || b == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (a->session->instance->lost) return XR_ERROR_INSTANCE_LOST;
  if (!is_type(location, XR_TYPE_SPACE_LOCATION))
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrLocateSpace", "not XR_TYPE_SPACE_LOCATION");
  if (time <= 0) return fail(XR_ERROR_TIME_INVALID, "xrLocateSpace", "time " + std::to_string(time));
  Pose wa, wb;
  const Instance& in = *a->session->instance;
  const bool valid = world_pose(in, *a, time, wa) && world_pose(in, *b, time, wb);
  location->pose = to_xr(compose(inverse(wb), wa));
  location->locationFlags = valid
                                ? XR_SPACE_LOCATION_ORIENTATION_VALID_BIT | XR_SPACE_LOCATION_POSITION_VALID_BIT |
                                      XR_SPACE_LOCATION_ORIENTATION_TRACKED_BIT | XR_SPACE_LOCATION_POSITION_TRACKED_BIT
                                : 0;
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL DestroySpace(XrSpace space) {
  std::lock_guard lock(g_mutex);
  Space* sp = object<Space>(space);
  if (sp == nullptr) return XR_ERROR_HANDLE_INVALID;
  g_spaces.erase(std::remove(g_spaces.begin(), g_spaces.end(), sp), g_spaces.end());
  release(sp);
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL LocateViews(XrSession session, const XrViewLocateInfo* info, XrViewState* state,
                                           uint32_t capacity, uint32_t* count, XrView* views) {
  std::lock_guard lock(g_mutex);
  Session* s = object<Session>(session);
  if (s == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (s->instance->lost) return XR_ERROR_INSTANCE_LOST;
  if (!is_type(info, XR_TYPE_VIEW_LOCATE_INFO) || !is_type(state, XR_TYPE_VIEW_STATE))
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrLocateViews", "bad XrViewLocateInfo or XrViewState");
  if (info->viewConfigurationType != XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO)
    return XR_ERROR_VIEW_CONFIGURATION_TYPE_UNSUPPORTED;
  Space* base = object<Space>(info->space);
  if (base == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (info->displayTime <= 0)
    return fail(XR_ERROR_TIME_INVALID, "xrLocateViews", "time " + std::to_string(info->displayTime));
  for (uint32_t i = 0; views != nullptr && i < std::min<uint32_t>(capacity, kViewCount); ++i)
    if (views[i].type != XR_TYPE_VIEW)
      return fail(XR_ERROR_VALIDATION_FAILURE, "xrLocateViews", "a view is not XR_TYPE_VIEW");
  const Instance& in = *s->instance;
  Pose head, wb;
  gestures::View v;
  const bool valid = head_at(in, info->displayTime, head, v) && world_pose(in, *base, info->displayTime, wb);
  state->viewStateFlags = valid ? XR_VIEW_STATE_ORIENTATION_VALID_BIT | XR_VIEW_STATE_POSITION_VALID_BIT |
                                      XR_VIEW_STATE_ORIENTATION_TRACKED_BIT | XR_VIEW_STATE_POSITION_TRACKED_BIT
                                : 0;
  return two_call("xrLocateViews", capacity, count, views, kViewCount, [&](XrView& out, std::size_t i) {
    Pose eye;
    eye.p = Eigen::Vector3d((i == 0 ? -0.5 : 0.5) * in.script.ipd, 0, 0);
    out.pose = to_xr(compose(inverse(wb), compose(head, eye)));
    out.fov = {static_cast<float>(v.angle_left), static_cast<float>(v.angle_right), static_cast<float>(v.angle_up),
               static_cast<float>(v.angle_down)};
  });
}

// ---------------------------------------------------------------------------------------------
// Swapchains

const std::int64_t kFormats[] = {GL_SRGB8_ALPHA8, GL_RGBA8, GL_DEPTH_COMPONENT24};

XRAPI_ATTR XrResult XRAPI_CALL EnumerateSwapchainFormats(XrSession session, uint32_t capacity, uint32_t* count,
                                                         int64_t* formats) {
  std::lock_guard lock(g_mutex);
  if (object<Session>(session) == nullptr) return XR_ERROR_HANDLE_INVALID;
  return two_call("xrEnumerateSwapchainFormats", capacity, count, formats, 3,
                  [](int64_t& f, std::size_t i) { f = kFormats[i]; });
}

XRAPI_ATTR XrResult XRAPI_CALL CreateSwapchain(XrSession session, const XrSwapchainCreateInfo* info,
                                               XrSwapchain* swapchain) {
  std::lock_guard lock(g_mutex);
  Session* s = object<Session>(session);
  if (s == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (s->instance->lost) return XR_ERROR_INSTANCE_LOST;
  if (!is_type(info, XR_TYPE_SWAPCHAIN_CREATE_INFO) || swapchain == nullptr)
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrCreateSwapchain", "bad XrSwapchainCreateInfo");
  if (std::find(std::begin(kFormats), std::end(kFormats), info->format) == std::end(kFormats))
    return fail(XR_ERROR_SWAPCHAIN_FORMAT_UNSUPPORTED, "xrCreateSwapchain", "format " + std::to_string(info->format));
  if (info->sampleCount != 1 || info->faceCount != 1 || info->arraySize != 1 || info->mipCount != 1)
    return fail(XR_ERROR_FEATURE_UNSUPPORTED, "xrCreateSwapchain", "only 1 sample, face, layer and mip");
  if (info->width == 0 || info->height == 0 || info->width > 4096 || info->height > 4096)
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrCreateSwapchain", "size out of 1..4096");
  if (!context_current(*s))
    return fail(XR_ERROR_GRAPHICS_DEVICE_INVALID, "xrCreateSwapchain", "the session's GL context is not current");
  auto* sc = new Swapchain;
  sc->session = s;
  sc->id = s->instance->next_swapchain_id++;
  sc->format = info->format;
  sc->width = static_cast<int>(info->width);
  sc->height = static_cast<int>(info->height);
  const Gl& gl = s->gl;
  const SavedGl saved = save_gl(gl);
  sc->images.resize(kImagesPerSwapchain);
  gl.GenTextures(static_cast<GLsizei>(sc->images.size()), sc->images.data());
  const bool depth = info->format == GL_DEPTH_COMPONENT24;
  for (GLuint t : sc->images) {
    gl.BindTexture(GL_TEXTURE_2D, t);
    gl.TexImage2D(GL_TEXTURE_2D, 0, static_cast<GLint>(info->format), sc->width, sc->height, 0,
                  depth ? GL_DEPTH_COMPONENT : GL_RGBA, depth ? GL_UNSIGNED_INT : GL_UNSIGNED_BYTE, nullptr);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  }
  restore_gl(gl, saved);
  if (const GLenum e = gl.GetError(); e != GL_NO_ERROR) {
    gl.DeleteTextures(static_cast<GLsizei>(sc->images.size()), sc->images.data());
    delete sc;
    return fail(XR_ERROR_RUNTIME_FAILURE, "xrCreateSwapchain", "GL error " + std::to_string(e) + " making the images");
  }
  g_swapchains.push_back(sc);
  *swapchain = handle_of<XrSwapchain>(sc);
  char fmt[16];
  std::snprintf(fmt, sizeof fmt, "0x%04llx", static_cast<unsigned long long>(info->format));
  s->instance->log.line("swapchain " + std::to_string(sc->id) + " format " + fmt + " size " +
                        std::to_string(sc->width) + " " + std::to_string(sc->height) + " images " +
                        std::to_string(sc->images.size()));
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL DestroySwapchain(XrSwapchain swapchain) {
  std::lock_guard lock(g_mutex);
  Swapchain* sc = object<Swapchain>(swapchain);
  if (sc == nullptr) return XR_ERROR_HANDLE_INVALID;
  sc->session->instance->log.line("destroy-swapchain " + std::to_string(sc->id));
  destroy_swapchain(sc);
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL EnumerateSwapchainImages(XrSwapchain swapchain, uint32_t capacity, uint32_t* count,
                                                        XrSwapchainImageBaseHeader* images) {
  std::lock_guard lock(g_mutex);
  Swapchain* sc = object<Swapchain>(swapchain);
  if (sc == nullptr) return XR_ERROR_HANDLE_INVALID;
  auto* gl_images = reinterpret_cast<XrSwapchainImageOpenGLKHR*>(images);
  for (uint32_t i = 0; images != nullptr && i < std::min<std::size_t>(capacity, sc->images.size()); ++i)
    if (gl_images[i].type != XR_TYPE_SWAPCHAIN_IMAGE_OPENGL_KHR)
      return fail(XR_ERROR_VALIDATION_FAILURE, "xrEnumerateSwapchainImages", "not XR_TYPE_SWAPCHAIN_IMAGE_OPENGL_KHR");
  return two_call("xrEnumerateSwapchainImages", capacity, count, gl_images, sc->images.size(),
                  [&](XrSwapchainImageOpenGLKHR& im, std::size_t i) { im.image = sc->images[i]; });
}

XRAPI_ATTR XrResult XRAPI_CALL AcquireSwapchainImage(XrSwapchain swapchain, const XrSwapchainImageAcquireInfo* info,
                                                     uint32_t* index) {
  std::lock_guard lock(g_mutex);
  Swapchain* sc = object<Swapchain>(swapchain);
  if (sc == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (info != nullptr && info->type != XR_TYPE_SWAPCHAIN_IMAGE_ACQUIRE_INFO)
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrAcquireSwapchainImage", "bad XrSwapchainImageAcquireInfo");
  if (index == nullptr) return XR_ERROR_VALIDATION_FAILURE;
  if (sc->acquired.size() == sc->images.size())
    return fail(XR_ERROR_CALL_ORDER_INVALID, "xrAcquireSwapchainImage", "every image is already acquired");
  *index = sc->next;
  if (sc->acquired.empty()) sc->oldest_waited = false;
  sc->acquired.push_back(sc->next);
  sc->next = (sc->next + 1) % static_cast<uint32_t>(sc->images.size());
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL WaitSwapchainImage(XrSwapchain swapchain, const XrSwapchainImageWaitInfo* info) {
  std::lock_guard lock(g_mutex);
  Swapchain* sc = object<Swapchain>(swapchain);
  if (sc == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (!is_type(info, XR_TYPE_SWAPCHAIN_IMAGE_WAIT_INFO))
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrWaitSwapchainImage", "bad XrSwapchainImageWaitInfo");
  if (sc->acquired.empty() || sc->oldest_waited)
    return fail(XR_ERROR_CALL_ORDER_INVALID, "xrWaitSwapchainImage", "no acquired image to wait for");
  sc->oldest_waited = true;
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL ReleaseSwapchainImage(XrSwapchain swapchain, const XrSwapchainImageReleaseInfo* info) {
  std::lock_guard lock(g_mutex);
  Swapchain* sc = object<Swapchain>(swapchain);
  if (sc == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (info != nullptr && info->type != XR_TYPE_SWAPCHAIN_IMAGE_RELEASE_INFO)
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrReleaseSwapchainImage", "bad XrSwapchainImageReleaseInfo");
  if (sc->acquired.empty() || !sc->oldest_waited)
    return fail(XR_ERROR_CALL_ORDER_INVALID, "xrReleaseSwapchainImage", "the oldest acquired image was not waited for");
  sc->last_released = static_cast<int>(sc->acquired.front());
  sc->released_frame = sc->session->frames_ended;  // released for the frame being made
  sc->acquired.pop_front();
  sc->oldest_waited = false;
  return XR_SUCCESS;
}

// ---------------------------------------------------------------------------------------------
// Frames

XRAPI_ATTR XrResult XRAPI_CALL WaitFrame(XrSession session, const XrFrameWaitInfo* info, XrFrameState* state) {
  std::unique_lock lock(g_mutex);
  Session* s = object<Session>(session);
  if (s == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (s->instance->lost) return XR_ERROR_INSTANCE_LOST;
  if (info != nullptr && info->type != XR_TYPE_FRAME_WAIT_INFO)
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrWaitFrame", "bad XrFrameWaitInfo");
  if (!is_type(state, XR_TYPE_FRAME_STATE)) return fail(XR_ERROR_VALIDATION_FAILURE, "xrWaitFrame", "bad XrFrameState");
  if (!s->running) return fail(XR_ERROR_SESSION_NOT_RUNNING, "xrWaitFrame", "the session is not running");
  if (s->waited) return fail(XR_ERROR_CALL_ORDER_INVALID, "xrWaitFrame", "called again before xrBeginFrame");
  const long k = s->frames_waited++;
  const Instance& in = *s->instance;
  state->predictedDisplayTime = time_of_frame(in, k);
  state->predictedDisplayPeriod = time_of_frame(in, k + 1) - state->predictedDisplayTime;
  state->shouldRender = running_level(s->state) >= 2 ? XR_TRUE : XR_FALSE;
  s->waited = true;
  s->waited_time = state->predictedDisplayTime;
  if (in.script.realtime) {
    const double since_first = static_cast<double>(state->predictedDisplayTime - time_of_frame(in, 0)) * 1e-3;
    if (s->wall_start < 0) s->wall_start = wall_us() - since_first;
    const double due = s->wall_start + since_first;
    const double now = wall_us();
    if (due > now) {
      lock.unlock();
      std::this_thread::sleep_for(std::chrono::microseconds(static_cast<long>(due - now)));
      lock.lock();
    }
  }
  s->cpu_at_wait = thread_cpu_us();
  s->wall_at_wait = wall_us();
  return s->state == XR_SESSION_STATE_LOSS_PENDING ? XR_SESSION_LOSS_PENDING : XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL BeginFrame(XrSession session, const XrFrameBeginInfo* info) {
  std::lock_guard lock(g_mutex);
  Session* s = object<Session>(session);
  if (s == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (s->instance->lost) return XR_ERROR_INSTANCE_LOST;
  if (info != nullptr && info->type != XR_TYPE_FRAME_BEGIN_INFO)
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrBeginFrame", "bad XrFrameBeginInfo");
  if (!s->running) return fail(XR_ERROR_SESSION_NOT_RUNNING, "xrBeginFrame", "the session is not running");
  if (!s->waited) return fail(XR_ERROR_CALL_ORDER_INVALID, "xrBeginFrame", "no xrWaitFrame before it");
  XrResult r = XR_SUCCESS;
  if (s->in_frame) {
    s->instance->log.line("frame " + std::to_string(s->frame_index) + " discarded");
    r = XR_FRAME_DISCARDED;
  }
  s->waited = false;
  s->in_frame = true;
  s->frame_time = s->waited_time;
  s->frame_index = s->frames_waited - 1;
  s->hand_locates = 0;
  return r;
}

XRAPI_ATTR XrResult XRAPI_CALL EndFrame(XrSession session, const XrFrameEndInfo* info) {
  std::lock_guard lock(g_mutex);
  const double cpu = thread_cpu_us(), wall = wall_us();
  Session* s = object<Session>(session);
  if (s == nullptr) return XR_ERROR_HANDLE_INVALID;
  Instance& in = *s->instance;
  if (in.lost) return XR_ERROR_INSTANCE_LOST;
  const char* call = "xrEndFrame";
  if (!is_type(info, XR_TYPE_FRAME_END_INFO)) return fail(XR_ERROR_VALIDATION_FAILURE, call, "bad XrFrameEndInfo");
  if (!s->running) return fail(XR_ERROR_SESSION_NOT_RUNNING, call, "the session is not running");
  if (!s->in_frame) return fail(XR_ERROR_CALL_ORDER_INVALID, call, "no xrBeginFrame before it");
  if (info->displayTime != s->frame_time)
    return fail(
        XR_ERROR_TIME_INVALID, call,
        "displayTime " + std::to_string(info->displayTime) + " is not the frame's " + std::to_string(s->frame_time));
  if (info->environmentBlendMode != XR_ENVIRONMENT_BLEND_MODE_OPAQUE)
    return fail(XR_ERROR_ENVIRONMENT_BLEND_MODE_UNSUPPORTED, call, "blend mode not OPAQUE");
  if (info->layerCount > XR_MIN_COMPOSITION_LAYERS_SUPPORTED)
    return fail(XR_ERROR_LAYER_LIMIT_EXCEEDED, call, "too many layers");
  if (info->layerCount > 0 && info->layers == nullptr) return fail(XR_ERROR_VALIDATION_FAILURE, call, "null layers");

  std::ostringstream line;
  const long k = s->frame_index;
  line << "frame " << k << " time " << info->displayTime << " render " << (running_level(s->state) >= 2 ? 1 : 0)
       << " hands " << s->hand_locates << " layers " << info->layerCount;
  const Snapshot* snapshot = nullptr;
  for (const Snapshot& sn : in.script.snapshots)
    if (sn.frame == k) snapshot = &sn;
  for (uint32_t l = 0; l < info->layerCount; ++l) {
    const XrCompositionLayerBaseHeader* layer = info->layers[l];
    if (layer == nullptr) return fail(XR_ERROR_LAYER_INVALID, call, "a null layer");
    if (layer->type != XR_TYPE_COMPOSITION_LAYER_PROJECTION) {
      const char* name = structure_name(layer->type);
      line << " layer " << (name ? name : "?");
      continue;
    }
    const auto* p = reinterpret_cast<const XrCompositionLayerProjection*>(layer);
    if (object<Space>(p->space) == nullptr) return fail(XR_ERROR_HANDLE_INVALID, call, "the projection layer's space");
    if (p->viewCount != kViewCount || p->views == nullptr)
      return fail(XR_ERROR_VALIDATION_FAILURE, call,
                  "a projection layer needs 2 views, got " + std::to_string(p->viewCount));
    line << " projection views " << p->viewCount;
    for (uint32_t v = 0; v < p->viewCount; ++v) {
      const XrCompositionLayerProjectionView& pv = p->views[v];
      if (pv.type != XR_TYPE_COMPOSITION_LAYER_PROJECTION_VIEW)
        return fail(XR_ERROR_VALIDATION_FAILURE, call, "a view is not XR_TYPE_COMPOSITION_LAYER_PROJECTION_VIEW");
      Swapchain* sc = object<Swapchain>(pv.subImage.swapchain);
      if (sc == nullptr) return fail(XR_ERROR_HANDLE_INVALID, call, "view " + std::to_string(v) + "'s swapchain");
      if (sc->last_released < 0 || sc->released_frame != s->frames_ended)
        return fail(XR_ERROR_LAYER_INVALID, call,
                    "swapchain " + std::to_string(sc->id) + " released no image this frame");
      const XrRect2Di& r = pv.subImage.imageRect;
      if (r.offset.x < 0 || r.offset.y < 0 || r.extent.width <= 0 || r.extent.height <= 0 ||
          r.offset.x + r.extent.width > sc->width || r.offset.y + r.extent.height > sc->height)
        return fail(XR_ERROR_SWAPCHAIN_RECT_INVALID, call, "view " + std::to_string(v) + "'s image rect");
      if (pv.subImage.imageArrayIndex != 0) return fail(XR_ERROR_VALIDATION_FAILURE, call, "imageArrayIndex");
      line << " view " << v << " swapchain " << sc->id << " image " << sc->last_released << " rect " << r.offset.x
           << " " << r.offset.y << " " << r.extent.width << " " << r.extent.height;
      if (in.script.readback && context_current(*s)) {
        long drawn = 0;
        std::uint32_t hash = 0;
        read_image(*s, *sc, sc->images[static_cast<std::size_t>(sc->last_released)], r, &drawn, &hash,
                   snapshot ? snapshot->prefix + "-" + std::to_string(v) + ".ppm" : std::string());
        char h[16];
        std::snprintf(h, sizeof h, "%08x", hash);
        line << " drawn " << drawn << " hash " << h;
      }
    }
  }
  line << " app-cpu-us " << static_cast<long>(cpu - s->cpu_at_wait) << " app-wall-us "
       << static_cast<long>(wall - s->wall_at_wait);
  in.log.line(line.str());
  s->in_frame = false;
  ++s->frames_ended;
  apply_timeline(*s);
  return XR_SUCCESS;
}

// ---------------------------------------------------------------------------------------------
// Paths

XRAPI_ATTR XrResult XRAPI_CALL StringToPath(XrInstance instance, const char* string, XrPath* path) {
  std::lock_guard lock(g_mutex);
  Instance* in = object<Instance>(instance);
  if (in == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (string == nullptr || path == nullptr) return XR_ERROR_VALIDATION_FAILURE;
  const std::string s = string;
  if (s.empty() || s[0] != '/' || s.back() == '/' || s.size() >= XR_MAX_PATH_LENGTH)
    return XR_ERROR_PATH_FORMAT_INVALID;
  const auto it = std::find(in->paths.begin(), in->paths.end(), s);
  if (it != in->paths.end()) {
    *path = static_cast<XrPath>(it - in->paths.begin());
  } else {
    in->paths.push_back(s);
    *path = static_cast<XrPath>(in->paths.size() - 1);
  }
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL PathToString(XrInstance instance, XrPath path, uint32_t capacity, uint32_t* count,
                                            char* buffer) {
  std::lock_guard lock(g_mutex);
  Instance* in = object<Instance>(instance);
  if (in == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (path == XR_NULL_PATH || path >= in->paths.size()) return XR_ERROR_PATH_INVALID;
  const std::string& s = in->paths[path];
  return two_call("xrPathToString", capacity, count, buffer, s.size() + 1,
                  [&](char& c, std::size_t i) { c = i < s.size() ? s[i] : '\0'; });
}

// ---------------------------------------------------------------------------------------------
// XR_EXT_hand_tracking

XRAPI_ATTR XrResult XRAPI_CALL CreateHandTrackerEXT(XrSession session, const XrHandTrackerCreateInfoEXT* info,
                                                    XrHandTrackerEXT* tracker) {
  std::lock_guard lock(g_mutex);
  Session* s = object<Session>(session);
  if (s == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (!is_type(info, XR_TYPE_HAND_TRACKER_CREATE_INFO_EXT) || tracker == nullptr)
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrCreateHandTrackerEXT", "bad XrHandTrackerCreateInfoEXT");
  if (info->hand != XR_HAND_LEFT_EXT && info->hand != XR_HAND_RIGHT_EXT)
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrCreateHandTrackerEXT", "hand is neither left nor right");
  if (info->handJointSet != XR_HAND_JOINT_SET_DEFAULT_EXT)
    return fail(XR_ERROR_VALIDATION_FAILURE, "xrCreateHandTrackerEXT", "joint set is not DEFAULT");
  if (!s->instance->script.hand_tracking) return XR_ERROR_FEATURE_UNSUPPORTED;
  auto* h = new HandTracker{s, info->hand};
  g_trackers.push_back(h);
  *tracker = handle_of<XrHandTrackerEXT>(h);
  s->instance->log.line(std::string("hand-tracker ") + (info->hand == XR_HAND_LEFT_EXT ? "left" : "right"));
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL DestroyHandTrackerEXT(XrHandTrackerEXT tracker) {
  std::lock_guard lock(g_mutex);
  HandTracker* h = object<HandTracker>(tracker);
  if (h == nullptr) return XR_ERROR_HANDLE_INVALID;
  g_trackers.erase(std::remove(g_trackers.begin(), g_trackers.end(), h), g_trackers.end());
  release(h);
  return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL LocateHandJointsEXT(XrHandTrackerEXT tracker, const XrHandJointsLocateInfoEXT* info,
                                                   XrHandJointLocationsEXT* locations) {
  std::lock_guard lock(g_mutex);
  HandTracker* h = object<HandTracker>(tracker);
  if (h == nullptr) return XR_ERROR_HANDLE_INVALID;
  Session& s = *h->session;
  const char* call = "xrLocateHandJointsEXT";
  if (s.instance->lost) return XR_ERROR_INSTANCE_LOST;
  if (!is_type(info, XR_TYPE_HAND_JOINTS_LOCATE_INFO_EXT) || !is_type(locations, XR_TYPE_HAND_JOINT_LOCATIONS_EXT))
    return fail(XR_ERROR_VALIDATION_FAILURE, call, "bad XrHandJointsLocateInfoEXT or XrHandJointLocationsEXT");
  if (locations->jointCount != XR_HAND_JOINT_COUNT_EXT || locations->jointLocations == nullptr)
    return fail(XR_ERROR_VALIDATION_FAILURE, call, "jointCount must be XR_HAND_JOINT_COUNT_EXT (26)");
  Space* base = object<Space>(info->baseSpace);
  if (base == nullptr) return XR_ERROR_HANDLE_INVALID;
  if (info->time <= 0) return fail(XR_ERROR_TIME_INVALID, call, "time " + std::to_string(info->time));
  ++s.hand_locates;
  const Instance& in = *s.instance;
  const long k = frame_at(in, info->time);
  const gestures::HandFrame* hand = nullptr;
  if (k >= 0) {
    const auto& f = in.script.frames[static_cast<std::size_t>(k)];
    hand = h->hand == XR_HAND_LEFT_EXT ? &f.left : &f.right;
  }
  Pose wb;
  const bool base_valid = world_pose(in, *base, info->time, wb);
  const bool active = hand != nullptr && hand->active && base_valid && s.state == XR_SESSION_STATE_FOCUSED;
  locations->isActive = active ? XR_TRUE : XR_FALSE;
  const Pose to_base = inverse(wb);
  for (uint32_t j = 0; j < XR_HAND_JOINT_COUNT_EXT; ++j) {
    XrHandJointLocationEXT& out = locations->jointLocations[j];
    if (!active) {
      out = XrHandJointLocationEXT{};
      out.pose.orientation.w = 1.f;
      continue;
    }
    const gestures::JointLocation& jl = hand->joints[j];
    out.pose = to_xr(compose(to_base, Pose{jl.orientation, jl.position}));
    out.radius = static_cast<float>(jl.radius);
    out.locationFlags = jl.flags;
  }
  for (auto* n = static_cast<XrBaseOutStructure*>(locations->next); n != nullptr; n = n->next)
    if (n->type == XR_TYPE_HAND_JOINT_VELOCITIES_EXT) {
      auto* v = reinterpret_cast<XrHandJointVelocitiesEXT*>(n);
      for (uint32_t j = 0; v->jointVelocities != nullptr && j < v->jointCount; ++j) v->jointVelocities[j] = {};
    }
  return XR_SUCCESS;
}

// ---------------------------------------------------------------------------------------------
// The action system: not simulated. The loader needs a function for every core command.

template <typename PFN>
struct Unsupported;
template <typename... Args>
struct Unsupported<XrResult(XRAPI_PTR*)(Args...)> {
  static XRAPI_ATTR XrResult XRAPI_CALL call(Args...) { return XR_ERROR_FUNCTION_UNSUPPORTED; }
};

XRAPI_ATTR XrResult XRAPI_CALL GetInstanceProcAddr(XrInstance instance, const char* name, PFN_xrVoidFunction* function);

struct Entry {
  PFN_xrVoidFunction fn;
  const char* extension;  ///< nullptr for core functions
};

const std::unordered_map<std::string_view, Entry>& functions() {
#define SEMCAGE_FN(name, impl)                                      \
  {                                                                 \
#name, { reinterpret_cast<PFN_xrVoidFunction>(&impl), nullptr } \
  }
#define SEMCAGE_EXT(name, impl, ext)                            \
  {                                                             \
#name, { reinterpret_cast<PFN_xrVoidFunction>(&impl), ext } \
  }
#define SEMCAGE_STUB(name)                                                                   \
  {                                                                                          \
#name, { reinterpret_cast<PFN_xrVoidFunction>(&Unsupported<PFN_##name>::call), nullptr } \
  }
  static const std::unordered_map<std::string_view, Entry> table = {
      SEMCAGE_FN(xrGetInstanceProcAddr, GetInstanceProcAddr),
      SEMCAGE_FN(xrEnumerateApiLayerProperties, EnumerateApiLayerProperties),
      SEMCAGE_FN(xrEnumerateInstanceExtensionProperties, EnumerateInstanceExtensionProperties),
      SEMCAGE_FN(xrCreateInstance, CreateInstance),
      SEMCAGE_FN(xrDestroyInstance, DestroyInstance),
      SEMCAGE_FN(xrGetInstanceProperties, GetInstanceProperties),
      SEMCAGE_FN(xrPollEvent, PollEvent),
      SEMCAGE_FN(xrResultToString, ResultToString),
      SEMCAGE_FN(xrStructureTypeToString, StructureTypeToString),
      SEMCAGE_FN(xrGetSystem, GetSystem),
      SEMCAGE_FN(xrGetSystemProperties, GetSystemProperties),
      SEMCAGE_FN(xrEnumerateEnvironmentBlendModes, EnumerateEnvironmentBlendModes),
      SEMCAGE_FN(xrCreateSession, CreateSession),
      SEMCAGE_FN(xrDestroySession, DestroySession),
      SEMCAGE_FN(xrEnumerateReferenceSpaces, EnumerateReferenceSpaces),
      SEMCAGE_FN(xrCreateReferenceSpace, CreateReferenceSpace),
      SEMCAGE_FN(xrGetReferenceSpaceBoundsRect, GetReferenceSpaceBoundsRect),
      SEMCAGE_STUB(xrCreateActionSpace),
      SEMCAGE_FN(xrLocateSpace, LocateSpace),
      SEMCAGE_FN(xrDestroySpace, DestroySpace),
      SEMCAGE_FN(xrEnumerateViewConfigurations, EnumerateViewConfigurations),
      SEMCAGE_FN(xrGetViewConfigurationProperties, GetViewConfigurationProperties),
      SEMCAGE_FN(xrEnumerateViewConfigurationViews, EnumerateViewConfigurationViews),
      SEMCAGE_FN(xrEnumerateSwapchainFormats, EnumerateSwapchainFormats),
      SEMCAGE_FN(xrCreateSwapchain, CreateSwapchain),
      SEMCAGE_FN(xrDestroySwapchain, DestroySwapchain),
      SEMCAGE_FN(xrEnumerateSwapchainImages, EnumerateSwapchainImages),
      SEMCAGE_FN(xrAcquireSwapchainImage, AcquireSwapchainImage),
      SEMCAGE_FN(xrWaitSwapchainImage, WaitSwapchainImage),
      SEMCAGE_FN(xrReleaseSwapchainImage, ReleaseSwapchainImage),
      SEMCAGE_FN(xrBeginSession, BeginSession),
      SEMCAGE_FN(xrEndSession, EndSession),
      SEMCAGE_FN(xrRequestExitSession, RequestExitSession),
      SEMCAGE_FN(xrWaitFrame, WaitFrame),
      SEMCAGE_FN(xrBeginFrame, BeginFrame),
      SEMCAGE_FN(xrEndFrame, EndFrame),
      SEMCAGE_FN(xrLocateViews, LocateViews),
      SEMCAGE_FN(xrStringToPath, StringToPath),
      SEMCAGE_FN(xrPathToString, PathToString),
      SEMCAGE_STUB(xrCreateActionSet),
      SEMCAGE_STUB(xrDestroyActionSet),
      SEMCAGE_STUB(xrCreateAction),
      SEMCAGE_STUB(xrDestroyAction),
      SEMCAGE_STUB(xrSuggestInteractionProfileBindings),
      SEMCAGE_STUB(xrAttachSessionActionSets),
      SEMCAGE_STUB(xrGetCurrentInteractionProfile),
      SEMCAGE_STUB(xrGetActionStateBoolean),
      SEMCAGE_STUB(xrGetActionStateFloat),
      SEMCAGE_STUB(xrGetActionStateVector2f),
      SEMCAGE_STUB(xrGetActionStatePose),
      SEMCAGE_STUB(xrSyncActions),
      SEMCAGE_STUB(xrEnumerateBoundSourcesForAction),
      SEMCAGE_STUB(xrGetInputSourceLocalizedName),
      SEMCAGE_STUB(xrApplyHapticFeedback),
      SEMCAGE_STUB(xrStopHapticFeedback),
      SEMCAGE_EXT(xrGetOpenGLGraphicsRequirementsKHR, GetOpenGLGraphicsRequirementsKHR,
                  XR_KHR_OPENGL_ENABLE_EXTENSION_NAME),
      SEMCAGE_EXT(xrCreateHandTrackerEXT, CreateHandTrackerEXT, XR_EXT_HAND_TRACKING_EXTENSION_NAME),
      SEMCAGE_EXT(xrDestroyHandTrackerEXT, DestroyHandTrackerEXT, XR_EXT_HAND_TRACKING_EXTENSION_NAME),
      SEMCAGE_EXT(xrLocateHandJointsEXT, LocateHandJointsEXT, XR_EXT_HAND_TRACKING_EXTENSION_NAME),
  };
#undef SEMCAGE_FN
#undef SEMCAGE_EXT
#undef SEMCAGE_STUB
  return table;
}

XRAPI_ATTR XrResult XRAPI_CALL GetInstanceProcAddr(XrInstance instance, const char* name,
                                                   PFN_xrVoidFunction* function) {
  std::lock_guard lock(g_mutex);
  if (name == nullptr || function == nullptr) return XR_ERROR_VALIDATION_FAILURE;
  *function = nullptr;
  const auto& table = functions();
  const auto it = table.find(name);
  if (instance == XR_NULL_HANDLE) {
    const std::string_view n = name;
    if (n != "xrEnumerateInstanceExtensionProperties" && n != "xrEnumerateApiLayerProperties" &&
        n != "xrCreateInstance")
      return XR_ERROR_HANDLE_INVALID;
  } else {
    Instance* in = object<Instance>(instance);
    if (in == nullptr) return XR_ERROR_HANDLE_INVALID;
    if (it != table.end() && it->second.extension != nullptr && !in->extensions.count(it->second.extension))
      return XR_ERROR_FUNCTION_UNSUPPORTED;
  }
  if (it == table.end()) return XR_ERROR_FUNCTION_UNSUPPORTED;
  *function = it->second.fn;
  return XR_SUCCESS;
}

}  // namespace
}  // namespace semcage::xr_test

extern "C" XrResult xrNegotiateLoaderRuntimeInterface(const XrNegotiateLoaderInfo* loader,
                                                      XrNegotiateRuntimeRequest* request) {
  using namespace semcage::xr_test;
  if (loader == nullptr || loader->structType != XR_LOADER_INTERFACE_STRUCT_LOADER_INFO ||
      loader->structVersion != kLoaderInfoStructVersion || loader->structSize != sizeof(XrNegotiateLoaderInfo))
    return XR_ERROR_INITIALIZATION_FAILED;
  if (request == nullptr || request->structType != XR_LOADER_INTERFACE_STRUCT_RUNTIME_REQUEST ||
      request->structVersion != kRuntimeInfoStructVersion || request->structSize != sizeof(XrNegotiateRuntimeRequest))
    return XR_ERROR_INITIALIZATION_FAILED;
  if (loader->minInterfaceVersion > kLoaderRuntimeVersion || loader->maxInterfaceVersion < kLoaderRuntimeVersion)
    return XR_ERROR_INITIALIZATION_FAILED;
  if (loader->maxApiVersion < XR_MAKE_VERSION(1, 0, 0) || loader->minApiVersion >= XR_MAKE_VERSION(1, 1, 0))
    return XR_ERROR_INITIALIZATION_FAILED;
  request->runtimeInterfaceVersion = kLoaderRuntimeVersion;
  request->runtimeApiVersion = XR_CURRENT_API_VERSION;
  request->getInstanceProcAddr = &GetInstanceProcAddr;
  return XR_SUCCESS;
}
