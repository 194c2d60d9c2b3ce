// libFuzzer target for OBJ with attributes: any OBJ the reader accepts, moved (every position
// translated and stretched) and written back by write_obj_keeping, must read back as the same
// triangles with the moved positions, and unmoved it must come back byte for byte (for files
// whose lines all end in a newline). Anything else -- a crash, a sanitizer report, another
// mesh -- is a bug in the writer.

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "semcage/core/error.h"
#include "semcage/io/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  semcage::Mesh rest;
  try {
    std::istringstream in(text);
    rest = semcage::io::read_obj(in, "fuzz.obj");
  } catch (const semcage::InputError&) {
    return 0;
  }
  if (!text.empty() && text.back() == '\n' && text.find('\r') == std::string::npos) {
    std::ostringstream same;
    semcage::io::write_obj_keeping(same, rest, text);
    if (same.str() != text && text.substr(0, 3) != "\xEF\xBB\xBF") __builtin_trap();
  }
  semcage::Mesh moved = rest;
  moved.V.col(0) = moved.V.col(0) * 2.0;
  moved.V.array() += 0.5;
  std::ostringstream out;
  semcage::io::write_obj_keeping(out, moved, text);
  std::istringstream back_in(out.str());
  semcage::Mesh back;
  try {
    back = semcage::io::read_obj(back_in, "back.obj");
  } catch (const semcage::InputError&) {
    if (moved.V.allFinite()) __builtin_trap();  // a moved finite mesh must read back
    return 0;
  }
  if (back.F != rest.F || back.V.rows() != moved.V.rows()) __builtin_trap();
  if (moved.V.allFinite() && back.V != moved.V) __builtin_trap();
  return 0;
}
