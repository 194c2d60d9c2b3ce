#pragma once
// Rendering without a window: an EGL context on Mesa's surfaceless platform (no display, no GPU
// needed: llvmpipe) and an offscreen framebuffer read back into an Image.

#include <memory>
#include <string>

#include <glad/gl.h>

#include "semcage/image/image.h"
#include "semcage/render_gl/renderer.h"

namespace semcage::render {

/// An OpenGL 3.3 core context with no surface, current on the creating thread. Throws GlError
/// with the failing EGL call and its error when no such context can be made.
class HeadlessContext {
public:
  HeadlessContext();
  ~HeadlessContext();  ///< releases the context and the display
  HeadlessContext(const HeadlessContext&) = delete;
  HeadlessContext& operator=(const HeadlessContext&) = delete;
  std::string renderer_name() const;  ///< GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"

private:
  struct Egl;
  std::unique_ptr<Egl> egl_;
};

/// Whether the current context renders in software (Mesa llvmpipe, softpipe, swrast), where
/// multisampling costs more than the rest of a frame (see docs/performance.md).
bool software_renderer();

/// An offscreen colour + depth framebuffer, 4x multisampled, resolved on read.
class OffscreenTarget {
public:
  /// `width` by `height` pixels, `samples` per pixel, in the current context. Throws GlError when a
  /// framebuffer is incomplete.
  OffscreenTarget(int width, int height, int samples = 4);
  ~OffscreenTarget();
  OffscreenTarget(const OffscreenTarget&) = delete;
  OffscreenTarget& operator=(const OffscreenTarget&) = delete;
  /// Where Renderer::draw draws: the multisampled framebuffer, the whole viewport.
  FrameTarget target() const { return {msaa_fbo_, 0, 0, width_, height_}; }
  Image read() const;  ///< resolves and reads back; row 0 at the top
  /// Resolves into `framebuffer` (0: the window's), whose size must be the target's.
  void blit_to(GLuint framebuffer) const;
  int width() const { return width_; }
  int height() const { return height_; }

private:
  int width_, height_;
  GLuint msaa_fbo_ = 0, msaa_color_ = 0, msaa_depth_ = 0, resolve_fbo_ = 0, resolve_color_ = 0;
};

}  // namespace semcage::render
