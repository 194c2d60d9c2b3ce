#include "semcage/render_gl/headless.h"

#include <glad/egl.h>

#include <algorithm>

#include "semcage/render_gl/gl_check.h"

namespace semcage::render {
namespace {

[[noreturn]] void egl_fail(const char* call) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%04x", static_cast<unsigned>(eglGetError()));
  throw GlError(std::string(call) + " failed (EGL error " + buf +
                "); headless rendering needs Mesa's EGL (libegl1, libgl1-mesa-dri)");
}

}  // namespace

struct HeadlessContext::Egl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
};

HeadlessContext::HeadlessContext() : egl_(std::make_unique<Egl>()) {
  if (!gladLoaderLoadEGL(EGL_NO_DISPLAY)) throw GlError("gladLoaderLoadEGL failed: libEGL not found");
  auto get_platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_platform_display) throw GlError("eglGetPlatformDisplayEXT is not available");
  egl_->display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (egl_->display == EGL_NO_DISPLAY) egl_fail("eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA)");
  EGLint major = 0, minor = 0;
  if (!eglInitialize(egl_->display, &major, &minor)) egl_fail("eglInitialize");
  if (!gladLoaderLoadEGL(egl_->display)) throw GlError("gladLoaderLoadEGL(display) failed");
  if (!eglBindAPI(EGL_OPENGL_API)) egl_fail("eglBindAPI(EGL_OPENGL_API)");
  const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint count = 0;
  if (!eglChooseConfig(egl_->display, config_attribs, &config, 1, &count)) egl_fail("eglChooseConfig");
  const EGLint context_attribs[] = {
      EGL_CONTEXT_MAJOR_VERSION,           3,       EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
      EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  egl_->context =
      eglCreateContext(egl_->display, count > 0 ? config : EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, context_attribs);
  if (egl_->context == EGL_NO_CONTEXT) egl_fail("eglCreateContext(OpenGL 3.3 core)");
  if (!eglMakeCurrent(egl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, egl_->context)) egl_fail("eglMakeCurrent");
  if (!gladLoaderLoadGL()) throw GlError("gladLoaderLoadGL failed");
}

HeadlessContext::~HeadlessContext() {
  if (egl_->display != EGL_NO_DISPLAY) {
    eglMakeCurrent(egl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (egl_->context != EGL_NO_CONTEXT) eglDestroyContext(egl_->display, egl_->context);
    eglTerminate(egl_->display);
  }
}

std::string HeadlessContext::renderer_name() const {
  const auto* s = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return s ? s : "";
}

OffscreenTarget::OffscreenTarget(int width, int height, int samples) : width_(width), height_(height) {
  GLint max_samples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  samples = std::clamp(samples, 0, max_samples);
  SEMCAGE_GL(glGenFramebuffers(1, &msaa_fbo_));
  glGenRenderbuffers(1, &msaa_color_);
  glGenRenderbuffers(1, &msaa_depth_);
  glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo_);
  glBindRenderbuffer(GL_RENDERBUFFER, msaa_color_);
  SEMCAGE_GL(glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, width, height));
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, msaa_color_);
  glBindRenderbuffer(GL_RENDERBUFFER, msaa_depth_);
  SEMCAGE_GL(glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, width, height));
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, msaa_depth_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw GlError("offscreen multisampled framebuffer is incomplete");
  glGenFramebuffers(1, &resolve_fbo_);
  glGenRenderbuffers(1, &resolve_color_);
  glBindFramebuffer(GL_FRAMEBUFFER, resolve_fbo_);
  glBindRenderbuffer(GL_RENDERBUFFER, resolve_color_);
  SEMCAGE_GL(glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height));
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolve_color_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw GlError("offscreen resolve framebuffer is incomplete");
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

OffscreenTarget::~OffscreenTarget() {
  const GLuint fbos[] = {msaa_fbo_, resolve_fbo_};
  glDeleteFramebuffers(2, fbos);
  const GLuint rbs[] = {msaa_color_, msaa_depth_, resolve_color_};
  glDeleteRenderbuffers(3, rbs);
}

void OffscreenTarget::blit_to(GLuint framebuffer) const {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, msaa_fbo_);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffer);
  SEMCAGE_GL(glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST));
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
}

bool software_renderer() {
  const auto* name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  if (name == nullptr) return false;
  const std::string r(name);
  for (const char* s : {"llvmpipe", "softpipe", "swrast", "Software"})
    if (r.find(s) != std::string::npos) return true;
  return false;
}

Image OffscreenTarget::read() const {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, msaa_fbo_);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo_);
  SEMCAGE_GL(glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST));
  glBindFramebuffer(GL_READ_FRAMEBUFFER, resolve_fbo_);
  std::vector<std::uint8_t> rgba(4 * static_cast<std::size_t>(width_) * height_);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  SEMCAGE_GL(glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data()));
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  Image img;
  img.width = width_;
  img.height = height_;
  img.rgb.resize(3 * static_cast<std::size_t>(width_) * height_);
  for (int y = 0; y < height_; ++y)  // GL's row 0 is the bottom
    for (int x = 0; x < width_; ++x)
      for (int k = 0; k < 3; ++k)
        img.rgb[3 * (static_cast<std::size_t>(y) * width_ + x) + k] =
            rgba[4 * (static_cast<std::size_t>(height_ - 1 - y) * width_ + x) + k];
  return img;
}

}  // namespace semcage::render
