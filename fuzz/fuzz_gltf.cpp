// libFuzzer target for glTF: reading a .gltf or .glb from memory must give a mesh the rest of the
// program can trust or an InputError; whatever was read must be written back (deformed, as a
// morph target, with its parts and a cage node) and read again with the same vertices and faces.
// A crash, a sanitizer report, another exception or a huge allocation is a bug.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "semcage/core/error.h"
#include "semcage/io/mesh_io.h"

namespace {

void check(const semcage::Mesh& m) {
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (m.F(f, k) < 0 || m.F(f, k) >= m.V.rows()) __builtin_trap();
  if (!m.V.allFinite()) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace semcage::io;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const bool binary = bytes.substr(0, 4) == "glTF";
  MeshSource source;
  semcage::Mesh mesh;
  try {
    mesh = read_gltf(bytes, binary, "", binary ? "fuzz.glb" : "fuzz.gltf", nullptr, &source);
  } catch (const semcage::InputError&) {
    return 0;
  }
  check(mesh);
  if (mesh.V.rows() > 100000) return 0;                                // large but valid: reading was the test
  if (mesh.V.size() && mesh.V.cwiseAbs().maxCoeff() > 1e30) return 0;  // the edit below would leave float range
  semcage::Mesh edited = mesh;
  edited.V = ((mesh.V * 1.25).array() + 0.5).matrix();
  static const std::string dir =
      (std::filesystem::temp_directory_path() / ("semcage_fuzz_gltf_" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(dir);
  for (const auto mode : {GltfExport::Deformed, GltfExport::MorphTarget}) {
    MeshWriteOptions options;
    options.gltf_export = mode;
    options.parts = source.parts ? &*source.parts : nullptr;
    options.cage = &mesh;
    const std::string out = dir + (mode == GltfExport::Deformed ? "/out.glb" : "/out.gltf");
    write_mesh(out, edited, source, options);  // an exception here is a bug: what was read must be writable
    MeshSource again;
    const semcage::Mesh back = read_mesh(out, nullptr, &again);
    check(back);
    if (back.V.rows() != mesh.V.rows() || back.F != mesh.F) __builtin_trap();
    if (source.parts && (!again.parts || again.parts->annotations.size() != source.parts->annotations.size()))
      __builtin_trap();
  }
  return 0;
}
