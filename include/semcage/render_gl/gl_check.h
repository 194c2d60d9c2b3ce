#pragma once
// Every GL call that can fail goes through SEMCAGE_GL(call): on error it throws GlError naming
// the call, the error name and file:line (the hello_xr CHECK_XRCMD habit, for GL).

#include <glad/gl.h>

#include <initializer_list>
#include <stdexcept>
#include <string>
#include <utility>

namespace semcage::render {

/// A failed GL or EGL call; the message names it and where it was made.
struct GlError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// "GL_INVALID_ENUM", "GL_OUT_OF_MEMORY", ... for a glGetError() value.
const char* gl_error_name(GLenum e);

/// A program linked from its stages ({GL_VERTEX_SHADER, source}, ...); throws GlError with the
/// compiler's or linker's log.
GLuint link_program(std::initializer_list<std::pair<GLenum, const char*>> stages);

/// Throws GlError naming `call` and file:line when glGetError() reports an error (SEMCAGE_GL's check).
inline void check_gl(const char* call, const char* file, int line) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR)
    throw GlError(std::string(call) + " failed with " + gl_error_name(e) + " at " + file + ":" + std::to_string(line));
}

}  // namespace semcage::render

#define SEMCAGE_GL(call)                                    \
  do {                                                      \
    call;                                                   \
    ::semcage::render::check_gl(#call, __FILE__, __LINE__); \
  } while (0)
