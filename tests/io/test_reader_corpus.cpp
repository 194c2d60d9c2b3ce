// Every file of Debian's assimp-testmodels (about 700: meshes of many formats, textures, and a
// folder of malformed files made to break readers) fed to each of semcage's mesh readers as
// hostile input: each one loads, or is refused with an InputError naming the file -- no other
// exception, no crash (CI runs this under AddressSanitizer and UndefinedBehaviorSanitizer), no
// hang, bounded memory.

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "semcage/io/mesh_io.h"
#include "semcage/io/weights_io.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace semcage;

namespace {

const std::string kPackage = "/usr/share/assimp";  // its models/ and the rest of the package

std::string refusal(const std::string& path, int reader) {
  std::ifstream in(path, std::ios::binary);
  try {
    switch (reader) {
      case 0:
        io::read_obj(in, path);
        break;
      case 1:
        io::read_off(in, path);
        break;
      case 2:
        io::read_ply(in, path);
        break;
      default:
        io::read_coord(in, path);
    }
    return {};
  } catch (const InputError& e) {
    return e.what();
  }
}

}  // namespace

TEST(ReaderCorpus, EveryFileOfAssimpsTestModelsLoadsOrIsRefusedNamingIt) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  std::size_t files = 0, refused = 0;
  for (const auto& entry : fs::recursive_directory_iterator(kPackage)) {
    if (!entry.is_regular_file()) continue;
    ++files;
    const std::string path = entry.path().string();
    for (int reader = 0; reader < 4; ++reader) {
      SCOPED_TRACE(path + " as " +
                   std::string(reader == 0   ? "OBJ"
                               : reader == 1 ? "OFF"
                               : reader == 2 ? "PLY"
                                             : ".coord"));
      std::string message;
      EXPECT_NO_FATAL_FAILURE(message = refusal(path, reader));
      if (message.empty()) continue;
      ++refused;
      EXPECT_EQ(message.rfind(path + ":", 0), 0u) << "the message names the file: " << message;
    }
  }
  EXPECT_GT(files, 500u);  // 595 in Debian 12's package
  EXPECT_GT(refused, files) << "most files are no mesh of a given format";
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  EXPECT_LT(usage.ru_maxrss, 512L * 1024) << "KiB at the peak: a hostile header made a reader allocate";
}

// The same files through read_mesh, each by its own extension: OBJ, OFF and PLY by semcage's
// readers, glTF by tinygltf, the rest (FBX, COLLADA, 3DS, ...) by Assimp. Each loads or is
// refused naming the file; a loaded mesh has indices the program can trust.
TEST(ReaderCorpus, EveryMeshFileLoadsByItsExtensionOrIsRefusedNamingIt) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  std::size_t meshes = 0, loaded = 0, through_assimp = 0;
  for (const auto& entry : fs::recursive_directory_iterator(kPackage + "/models")) {
    if (!entry.is_regular_file()) continue;
    const std::string path = entry.path().string();
    io::MeshFormat format;
    try {
      format = io::mesh_format_from_path(path);
    } catch (const InputError&) {
      continue;  // a texture, a material library, a text file
    }
    ++meshes;
    SCOPED_TRACE(path);
    try {
      io::MeshSource source;
      const Mesh m = io::read_mesh(path, nullptr, &source);
      for (Eigen::Index f = 0; f < m.F.rows(); ++f)
        for (int k = 0; k < 3; ++k) ASSERT_TRUE(m.F(f, k) >= 0 && m.F(f, k) < m.V.rows());
      EXPECT_TRUE(m.V.allFinite());
      ++loaded;
      through_assimp += format == io::MeshFormat::Assimp && m.F.rows() > 0;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path + ":", 0), 0u) << "the message names the file: " << e.what();
    }
  }
  EXPECT_GT(meshes, 250u);  // 292 in Debian 12's package
  EXPECT_GT(loaded, meshes / 2);
  EXPECT_GT(through_assimp, 100u) << "FBX, COLLADA, 3DS, STL, X3D, ... read through Assimp";
  std::cout << meshes << " mesh files: " << loaded << " loaded (" << through_assimp
            << " with triangles through Assimp)\n";
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  EXPECT_LT(usage.ru_maxrss, 1024L * 1024) << "KiB at the peak";
}

// What the package's malformed files are refused for: each message says what is wrong.
TEST(ReaderCorpus, TheMalformedFilesAreRefusedForWhatIsWrong) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  const std::string m = kPackage + "/models/";
  const auto read = [](const std::string& path) {
    try {
      io::read_mesh(path);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(read(m + "OBJ/box_UTF16BE.obj").find("UTF-16 (big endian) text"), std::string::npos)
      << "was an empty mesh, silently";
  EXPECT_NE(read(m + "invalid/OutOfMemory.off").find("vertex count 353535235358 exceeds what the file can hold"),
            std::string::npos);
  EXPECT_NE(read(m + "invalid/malformed.obj").find(":28: face index 0 is invalid"), std::string::npos);
  EXPECT_NE(read(m + "invalid/empty.ply").find("not a PLY file"), std::string::npos);
  EXPECT_NE(read(m + "invalid/empty.off").find("empty OFF file"), std::string::npos);
  EXPECT_NE(read(m + "OBJ/number_formats.obj").find("bad vertex coordinate '3.1+e2'"), std::string::npos);
}
