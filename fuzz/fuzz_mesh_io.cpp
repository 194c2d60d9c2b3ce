// libFuzzer target for the mesh readers. Malformed input must surface as InputError; any other
// exception, a crash, a sanitizer report or a huge allocation is a bug in the reader.

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "semcage/core/error.h"
#include "semcage/io/mesh_io.h"

namespace {

template <typename Reader>
void run(Reader reader, const std::string& bytes) {
  std::istringstream in(bytes, std::ios::in | std::ios::binary);
  try {
    const semcage::Mesh m = reader(in);
    // A successful read must give indices the rest of the program can trust.
    for (Eigen::Index f = 0; f < m.F.rows(); ++f)
      for (int k = 0; k < 3; ++k)
        if (m.F(f, k) < 0 || m.F(f, k) >= m.V.rows()) __builtin_trap();
  } catch (const semcage::InputError&) {}
}

}  // namespace

// A PLY that was read is written back byte for byte when unedited, and read again with the same
// faces when every vertex moved.
void ply_keeping(const std::string& bytes) {
  semcage::Mesh m;
  try {
    std::istringstream in(bytes, std::ios::in | std::ios::binary);
    m = semcage::io::read_ply(in, "fuzz.ply");
  } catch (const semcage::InputError&) {
    return;
  }
  std::ostringstream same(std::ios::out | std::ios::binary);
  semcage::io::write_ply_keeping(same, m, bytes);
  if (same.str() != bytes) __builtin_trap();
  semcage::Mesh edited = m;
  edited.V = (m.V.array() * 0.5 + 0.25).matrix();
  std::ostringstream out(std::ios::out | std::ios::binary);
  semcage::io::write_ply_keeping(out, edited, bytes);
  std::istringstream again(out.str(), std::ios::in | std::ios::binary);
  try {
    if (semcage::io::read_ply(again, "again.ply").F != m.F) __builtin_trap();
  } catch (const semcage::InputError&) {
    __builtin_trap();  // the writer made a file its reader refuses
  }
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  ply_keeping(bytes);
  run([](std::istream& in) { return semcage::io::read_obj(in, "fuzz.obj"); }, bytes);
  run([](std::istream& in) { return semcage::io::read_off(in, "fuzz.off"); }, bytes);
  run([](std::istream& in) { return semcage::io::read_ply(in, "fuzz.ply"); }, bytes);
  return 0;
}
