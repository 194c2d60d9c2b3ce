// The EGL binding (XR_MNDX_egl_enable): the display, config and context of the current EGL
// context, and eglGetProcAddress for the runtime to load GL with.
#include <glad/egl.h>
#include <glad/gl.h>

#define XR_USE_PLATFORM_EGL
#define XR_USE_GRAPHICS_API_OPENGL
#include <openxr/openxr.h>
#include <openxr/openxr_platform.h>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "graphics.h"
#include "semcage/render_gl/gl_check.h"
#include "semcage/render_gl/headless.h"

namespace semcage::vr {

using GlError = GraphicsError;

void load_gl(void* (*get_proc)(const char* name)) {
  if (!gladLoadGL(reinterpret_cast<GLADloadfunc>(get_proc)))
    throw GlError("gladLoadGL failed (OpenGL 3.3 core needed)");
}

unsigned long long current_gl_version() {
  GLint major = 0, minor = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  return XR_MAKE_VERSION(major, minor, 0);
}

void blit_to_window(unsigned framebuffer, int width, int height, int window_width, int window_height) {
  if (width <= 0 || height <= 0 || window_width <= 0 || window_height <= 0) return;
  const double s = std::min(double(window_width) / width, double(window_height) / height);
  const int w = static_cast<int>(width * s), h = static_cast<int>(height * s);
  const int x = (window_width - w) / 2, y = (window_height - h) / 2;
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glViewport(0, 0, window_width, window_height);
  glClearColor(0.f, 0.f, 0.f, 1.f);
  glClear(GL_COLOR_BUFFER_BIT);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer);
  SEMCAGE_GL(glBlitFramebuffer(0, 0, width, height, x, y, x + w, y + h, GL_COLOR_BUFFER_BIT, GL_LINEAR));
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

namespace {

std::string hex(unsigned v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%04x", v);
  return b;
}

[[noreturn]] void egl_fail(const char* call) {
  throw GlError(std::string(call) + " failed (EGL error " + hex(static_cast<unsigned>(eglGetError())) + ")");
}

PFNEGLGETPROCADDRESSPROC get_proc_address() {
  // The app's EGL; the runtime loads GL through it (XR_MNDX_egl_enable).
  return glad_eglGetProcAddress;
}

/// Fills the binding from the current EGL context.
XrGraphicsBindingEGLMNDX binding_of_current() {
  XrGraphicsBindingEGLMNDX b{XR_TYPE_GRAPHICS_BINDING_EGL_MNDX};
  b.getProcAddress = get_proc_address();
  b.display = eglGetCurrentDisplay();
  b.context = eglGetCurrentContext();
  if (b.display == EGL_NO_DISPLAY || b.context == EGL_NO_CONTEXT) egl_fail("eglGetCurrentContext");
  EGLint id = 0;
  if (!eglQueryContext(b.display, b.context, EGL_CONFIG_ID, &id)) egl_fail("eglQueryContext(EGL_CONFIG_ID)");
  const EGLint attribs[] = {EGL_CONFIG_ID, id, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint count = 0;
  // A context made without a config (EGL_KHR_no_config_context) reports id 0: none to pass.
  if (id != 0 && eglChooseConfig(b.display, attribs, &config, 1, &count) && count > 0) b.config = config;
  return b;
}

class HeadlessEgl final : public Graphics {
public:
  HeadlessEgl() : binding_(binding_of_current()) {}
  const void* session_binding() const override { return &binding_; }
  std::string description() const override {
    return "EGL (XR_MNDX_egl_enable), surfaceless, " + context_.renderer_name();
  }

private:
  render::HeadlessContext context_;  // made current first
  XrGraphicsBindingEGLMNDX binding_;
};

class WindowEgl final : public Graphics {
public:
  WindowEgl() {
    glfwSetErrorCallback([](int code, const char* what) { std::fprintf(stderr, "GLFW error %d: %s\n", code, what); });
    if (!glfwInit()) throw GlError("glfwInit failed: the mirror window needs a display (drop --mirror to run without)");
    glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_API);
    glfwWindowHint(GLFW_CONTEXT_CREATION_API, GLFW_EGL_CONTEXT_API);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    window_ = glfwCreateWindow(960, 540, "semcage-vr: left eye", nullptr, nullptr);
    if (!window_) {
      glfwTerminate();
      throw GlError("glfwCreateWindow(EGL, OpenGL 3.3 core) failed");
    }
    glfwMakeContextCurrent(window_);
    glfwSwapInterval(0);  // the runtime paces the frames
    if (!gladLoaderLoadEGL(EGL_NO_DISPLAY)) throw GlError("gladLoaderLoadEGL failed: libEGL not found");
    if (!gladLoaderLoadEGL(eglGetCurrentDisplay())) throw GlError("gladLoaderLoadEGL(display) failed");
    if (!gladLoadGL(reinterpret_cast<GLADloadfunc>(glfwGetProcAddress))) throw GlError("gladLoadGL failed");
    binding_ = binding_of_current();
  }
  ~WindowEgl() override {
    glfwDestroyWindow(window_);
    glfwTerminate();
  }
  const void* session_binding() const override { return &binding_; }
  std::string description() const override {
    const auto* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    return std::string("EGL (XR_MNDX_egl_enable), mirror window, ") + (r ? r : "");
  }
  bool has_mirror() const override { return true; }
  bool present_mirror(unsigned framebuffer, int width, int height) override {
    int ww = 0, wh = 0;
    glfwGetFramebufferSize(window_, &ww, &wh);
    blit_to_window(framebuffer, width, height, ww, wh);
    glfwSwapBuffers(window_);
    glfwPollEvents();
    return !glfwWindowShouldClose(window_);
  }

private:
  GLFWwindow* window_ = nullptr;
  XrGraphicsBindingEGLMNDX binding_{XR_TYPE_GRAPHICS_BINDING_EGL_MNDX};
};

}  // namespace

std::unique_ptr<Graphics> make_egl_graphics(bool mirror) {
  if (mirror) return std::make_unique<WindowEgl>();
  return std::make_unique<HeadlessEgl>();
}

}  // namespace semcage::vr
