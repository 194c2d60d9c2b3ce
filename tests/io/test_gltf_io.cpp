// glTF 2.0 through read_mesh / write_mesh, checked on files others made (assimp-testmodels), with
// tinygltf read independently of semcage's flattening and every written file run through the
// Khronos glTF validator.

#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "semcage/io/mesh_io.h"
#include "test_support.h"

namespace semcage::io {
namespace {

namespace fs = std::filesystem;

const std::string kGltf = test::kAssimpModels + "/glTF2/";

// The validator's verdict on `files`: its exit status (0: no errors) and report.
std::pair<int, std::string> validate(const std::vector<std::string>& files) {
  std::string cmd = "node " SEMCAGE_GLTF_VALIDATOR;
  for (const std::string& f : files) cmd += " '" + f + "'";
  cmd += " 2>&1";
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {-1, "cannot run " + cmd};
  char buf[4096];
  while (const std::size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}
std::pair<int, std::string> validate(const std::string& file) { return validate(std::vector<std::string>{file}); }

#define EXPECT_VALID_GLTF(file)                                            \
  do {                                                                     \
    const auto [rc, report] = validate(file);                              \
    EXPECT_EQ(rc, 0) << "glTF validator on " << (file) << ":\n" << report; \
  } while (0)

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("semcage_gltf_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// tinygltf's own reading of a file (no semcage code), for comparing attributes.
tinygltf::Model load(const std::string& file) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err, warn;
  const bool binary = file.size() > 4 && file.substr(file.size() - 4) == ".glb";
  const bool ok =
      binary ? loader.LoadBinaryFromFile(&m, &err, &warn, file) : loader.LoadASCIIFromFile(&m, &err, &warn, file);
  EXPECT_TRUE(ok) << file << ": " << err;
  return m;
}

// Accessor values as floats, tightly packed (float accessors only; enough for these tests).
std::vector<float> values(const tinygltf::Model& m, int accessor) {
  const auto& a = m.accessors.at(static_cast<std::size_t>(accessor));
  const auto& v = m.bufferViews.at(static_cast<std::size_t>(a.bufferView));
  const int n = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
  const std::size_t stride = v.byteStride ? v.byteStride : static_cast<std::size_t>(n) * 4;
  const unsigned char* p = m.buffers.at(static_cast<std::size_t>(v.buffer)).data.data() + v.byteOffset + a.byteOffset;
  std::vector<float> out(a.count * static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < a.count; ++i) std::memcpy(&out[i * n], p + i * stride, static_cast<std::size_t>(n) * 4);
  return out;
}

Mesh read(const std::string& file, MeshSource* source = nullptr) {
  MeshSource ignored;
  return read_mesh(file, nullptr, source ? source : &ignored);
}

Eigen::Affine3d some_similarity() { return test::similarity(1.5); }
Mesh moved(const Mesh& mesh, const Eigen::Affine3d& T) { return test::transformed(mesh, T); }

TEST(GltfIo, EveryGltfOfTheTestModelsLoadsOrIsRefusedNamingTheFile) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  int loaded = 0, refused = 0;
  for (const auto& e : fs::recursive_directory_iterator(kGltf)) {
    const std::string ext = e.path().extension().string();
    if (ext != ".gltf" && ext != ".glb") continue;
    const std::string file = e.path().string();
    try {
      const Mesh m = read(file);
      for (Eigen::Index f = 0; f < m.F.rows(); ++f)
        for (int k = 0; k < 3; ++k) ASSERT_LT(m.F(f, k), m.V.rows()) << file;
      EXPECT_TRUE(m.V.allFinite()) << file;
      ++loaded;
    } catch (const InputError& err) {
      EXPECT_EQ(err.file(), file);
      EXPECT_FALSE(err.detail().empty());
      ++refused;
    }
  }
  EXPECT_GT(loaded, 30);
  EXPECT_GT(refused, 5);  // wrongTypes, IndexOutOfRange, MissingBin, RecursiveNodes, draco, infinites, ...
}

// Every test model that loads and that the validator finds no error in is written back edited, in
// both exports and both containers, and the validator finds no error in what was written.
TEST(GltfIo, EveryValidTestModelIsWrittenBackValid) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  const fs::path dir = scratch("corpus");
  std::vector<std::string> inputs;
  for (const auto& e : fs::recursive_directory_iterator(kGltf))
    if (e.path().extension() == ".gltf" || e.path().extension() == ".glb") inputs.push_back(e.path().string());
  std::sort(inputs.begin(), inputs.end());
  std::vector<std::string> written;
  int n = 0;
  for (const std::string& in : inputs) {
    MeshSource source;
    Mesh rest;
    try {
      rest = read(in, &source);
    } catch (const InputError&) {
      continue;
    }
    if (rest.F.rows() == 0 || validate(in).first != 0) continue;
    const Mesh edited = moved(rest, some_similarity());
    for (const auto mode : {GltfExport::Deformed, GltfExport::MorphTarget})
      for (const std::string ext : {".gltf", ".glb"}) {
        const fs::path out = dir / (std::to_string(n++) + ext);
        MeshWriteOptions options;
        options.gltf_export = mode;
        write_mesh(out.string(), edited, source, options);
        written.push_back(out.string());
        const Mesh back = read(out.string());
        EXPECT_LT((back.V - (mode == GltfExport::Deformed ? edited.V : rest.V)).cwiseAbs().maxCoeff(),
                  1e-5 * (1 + edited.V.cwiseAbs().maxCoeff()))
            << in << " -> " << out;
      }
  }
  EXPECT_GT(n, 40);
  const auto [rc, report] = validate(written);
  EXPECT_EQ(rc, 0) << report;
}

TEST(GltfIo, KnownBadFilesAreRefusedSayingWhy) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  const auto error = [](const std::string& file) {
    try {
      read(kGltf + file);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error("IndexOutOfRange/IndexOutOfRange.gltf").find("past its"), std::string::npos);
  EXPECT_NE(error("RecursiveNodes/RecursiveNodes.gltf").find("ancestor"), std::string::npos);
  EXPECT_NE(error("BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb").find("not finite"), std::string::npos);
  EXPECT_NE(error("draco/2CylinderEngine.gltf").find("KHR_draco_mesh_compression"), std::string::npos);
  EXPECT_NE(error("MissingBin/BoxTextured.gltf").find("MissingBin/BoxTextured.gltf"), std::string::npos);
}

// The flattened mesh is each node's geometry placed in world space: checked against tinygltf's
// own parse, placing BoxTextured's single node by its matrix.
TEST(GltfIo, TheMeshIsTheSceneInWorldSpace) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  const std::string file = kGltf + "BoxTextured-glTF/BoxTextured.gltf";
  const Mesh mesh = read(file);
  const tinygltf::Model m = load(file);
  const auto& prim = m.meshes[0].primitives[0];
  const std::vector<float> x = values(m, prim.attributes.at("POSITION"));
  ASSERT_EQ(mesh.V.rows() * 3, static_cast<Eigen::Index>(x.size()));
  EXPECT_EQ(mesh.F.rows(), static_cast<Eigen::Index>(m.accessors[static_cast<std::size_t>(prim.indices)].count / 3));
  Eigen::Matrix4d world = Eigen::Matrix4d::Identity();  // BoxTextured: node 0 (matrix) holds node 1 (the mesh)
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) world(r, c) = m.nodes[0].matrix.empty() ? (r == c) : m.nodes[0].matrix[c * 4 + r];
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    const Eigen::Vector4d p = world * Eigen::Vector4d(x[3 * i], x[3 * i + 1], x[3 * i + 2], 1);
    EXPECT_LT((mesh.V.row(i).transpose() - p.head<3>()).norm(), 1e-6);
  }
}

// Written without an edit, as .gltf and as .glb: valid, and every attribute, material, texture
// and image as read.
TEST(GltfIo, AnUneditedAssetIsWrittenBackWhole) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  const fs::path dir = scratch("unedited");
  for (const std::string in : {"BoxTextured-glTF/BoxTextured.gltf", "BoxTextured-glTF-Binary/BoxTextured.glb",
                               "BoxTextured-glTF-Embedded/BoxTextured.gltf"}) {
    MeshSource source;
    const Mesh mesh = read(kGltf + in, &source);
    for (const std::string ext : {".gltf", ".glb"}) {
      const std::string out = (dir / ("box" + ext)).string();
      write_mesh(out, mesh, source);
      EXPECT_VALID_GLTF(out);
      const tinygltf::Model a = load(kGltf + in), b = load(out);
      const auto& pa = a.meshes[0].primitives[0];
      const auto& pb = b.meshes[0].primitives[0];
      for (const std::string attr : {"POSITION", "NORMAL", "TEXCOORD_0"})
        EXPECT_EQ(values(a, pa.attributes.at(attr)), values(b, pb.attributes.at(attr)))
            << in << " -> " << out << " " << attr;
      EXPECT_EQ(a.materials.size(), b.materials.size());
      EXPECT_EQ(a.textures.size(), b.textures.size());
      ASSERT_EQ(a.images.size(), b.images.size());
      EXPECT_EQ(a.images[0].image, b.images[0].image) << "the texture's bytes";
      EXPECT_EQ(read(out).V, mesh.V);
    }
  }
}

// A similarity of the whole scene: positions, normals (rotated, exactly up to float rounding) and
// min/max (the validator checks them) follow; texture coordinates stay bit for bit.
TEST(GltfIo, NormalsAndBoundsFollowTheDeformation) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  const fs::path dir = scratch("similarity");
  const std::string in = kGltf + "BoxTextured-glTF/BoxTextured.gltf";
  MeshSource source;
  const Mesh rest = read(in, &source);
  const Eigen::Affine3d T = some_similarity();
  const Mesh edited = moved(rest, T);
  const std::string out = (dir / "box.gltf").string();
  write_mesh(out, edited, source);
  EXPECT_VALID_GLTF(out);
  const Mesh back = read(out);
  EXPECT_LT((back.V - edited.V).cwiseAbs().maxCoeff(), 1e-5);
  const tinygltf::Model a = load(in), b = load(out);
  const auto& pa = a.meshes[0].primitives[0];
  const auto& pb = b.meshes[0].primitives[0];
  EXPECT_EQ(values(a, pa.attributes.at("TEXCOORD_0")), values(b, pb.attributes.at("TEXCOORD_0")));
  // Normals live in the node's space; the box's node matrix is a rotation, so the world rotation
  // seen there is L^-1 R L.
  Eigen::Matrix3d L = Eigen::Matrix3d::Identity();
  if (!a.nodes[0].matrix.empty())
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) L(r, c) = a.nodes[0].matrix[c * 4 + r];
  const Eigen::Matrix3d R = L.inverse() * T.linear() / 1.5 * L;
  const std::vector<float> na = values(a, pa.attributes.at("NORMAL")), nb = values(b, pb.attributes.at("NORMAL"));
  ASSERT_EQ(na.size(), nb.size());
  for (std::size_t i = 0; i < na.size(); i += 3) {
    const Eigen::Vector3d expected = R * Eigen::Vector3d(na[i], na[i + 1], na[i + 2]);
    EXPECT_LT((Eigen::Vector3d(nb[i], nb[i + 1], nb[i + 2]) - expected.normalized()).norm(), 1e-5)
        << "normal " << i / 3;
  }
}

// Many meshes and nodes (2CylinderEngine): one mesh for the whole scene, and each node's
// geometry written back in its own space.
TEST(GltfIo, AManyNodeSceneDeformsAsOneMesh) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  const fs::path dir = scratch("engine");
  MeshSource source;
  const Mesh rest = read(kGltf + "2CylinderEngine-glTF-Binary/2CylinderEngine.glb", &source);
  EXPECT_GT(rest.V.rows(), 10000);
  const Mesh edited = moved(rest, some_similarity());
  for (const std::string name : {"engine.glb", "engine.gltf"}) {
    const std::string out = (dir / name).string();
    write_mesh(out, edited, source);
    EXPECT_VALID_GLTF(out);
    const Mesh back = read(out);
    ASSERT_EQ(back.V.rows(), edited.V.rows());
    EXPECT_EQ(back.F, edited.F);
    const double scale = edited.V.cwiseAbs().maxCoeff();
    EXPECT_LT((back.V - edited.V).cwiseAbs().maxCoeff(), 1e-6 * scale);
  }
}

// A mesh placed by two nodes: editing the vertices of one placement changes that one only.
TEST(GltfIo, AnInstancedMeshIsSplitSoEachPlacementKeepsItsShape) {
  const fs::path dir = scratch("instances");
  Mesh tri;
  tri.V.resize(3, 3);
  tri.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  tri.F.resize(1, 3);
  tri.F << 0, 1, 2;
  const std::string one = (dir / "one.gltf").string();
  write_mesh(one, tri);
  // Place the mesh twice: edit the JSON (tinygltf) to add a second node with a translation.
  tinygltf::Model m = load(one);
  tinygltf::Node second;
  second.mesh = 0;
  second.translation = {5, 0, 0};
  m.nodes.push_back(second);
  m.scenes[0].nodes.push_back(1);
  tinygltf::TinyGLTF w;
  const std::string two = (dir / "two.glb").string();
  ASSERT_TRUE(w.WriteGltfSceneToFile(&m, two, true, true, false, true));
  MeshSource source;
  const Mesh rest = read(two, &source);
  ASSERT_EQ(rest.V.rows(), 6);
  EXPECT_EQ(rest.V(3, 0), 5.0);
  Mesh edited = rest;
  edited.V(4, 1) += 2.0;  // the second placement's second vertex
  const std::string out = (dir / "out.gltf").string();
  write_mesh(out, edited, source);
  EXPECT_VALID_GLTF(out);
  EXPECT_EQ(read(out).V, edited.V);
}

// Morph target export (AnimatedMorphCube: two targets, animated weights): the rest asset plus one
// target, weight 1, whose displacement is the edit; the animation's weights grow to match.
TEST(GltfIo, TheEditCanBeSavedAsAMorphTarget) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  const fs::path dir = scratch("morph");
  const std::string in = kGltf + "glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf";
  MeshSource source;
  const Mesh rest = read(in, &source);
  const Mesh edited = moved(rest, some_similarity());
  const std::string out = (dir / "cube.glb").string();
  MeshWriteOptions options;
  options.gltf_export = GltfExport::MorphTarget;
  write_mesh(out, edited, source, options);
  EXPECT_VALID_GLTF(out);
  EXPECT_EQ(read(out).V, rest.V) << "the rest positions stay";
  const tinygltf::Model a = load(in), b = load(out);
  const auto& pa = a.meshes[0].primitives[0];
  const auto& pb = b.meshes[0].primitives[0];
  ASSERT_EQ(pb.targets.size(), pa.targets.size() + 1);
  EXPECT_EQ(b.meshes[0].weights.back(), 1.0);
  const std::vector<float> x = values(b, pb.attributes.at("POSITION")), d = values(b, pb.targets.back().at("POSITION"));
  // rest + displacement, placed by the cube's node (rotation and scale), is the edited mesh.
  const auto& node = b.nodes[0];
  ASSERT_EQ(node.rotation.size(), 4u);
  ASSERT_EQ(node.scale.size(), 3u);
  const Eigen::Quaterniond q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
  const Eigen::Matrix3d placement =
      q.normalized().toRotationMatrix() * Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]).asDiagonal();
  ASSERT_EQ(x.size(), static_cast<std::size_t>(edited.V.size()));
  for (Eigen::Index i = 0; i < edited.V.rows(); ++i) {
    const Eigen::Vector3d p =
        placement * Eigen::Vector3d(x[3 * i] + d[3 * i], x[3 * i + 1] + d[3 * i + 1], x[3 * i + 2] + d[3 * i + 2]);
    EXPECT_LT((p - edited.V.row(i).transpose()).norm(), 1e-4) << "vertex " << i;
  }
  // The animation drives as many weights per key as there are targets.
  for (const auto& an : b.animations)
    for (const auto& sampler : an.samplers) {
      if (b.accessors[static_cast<std::size_t>(sampler.output)].count ==
          b.accessors[static_cast<std::size_t>(sampler.input)].count)
        continue;  // a node's translation, rotation or scale
      EXPECT_EQ(b.accessors[static_cast<std::size_t>(sampler.output)].count,
                b.accessors[static_cast<std::size_t>(sampler.input)].count * pb.targets.size());
    }
}

TEST(GltfIo, PartsAreStoredInTheExtrasAndReadBack) {
  const fs::path dir = scratch("parts");
  const Mesh box = test::box();
  AnnotationFile parts;
  Annotation whole, side;
  whole.id = 0;
  whole.father = -1;
  whole.tag = "Box";
  for (int f = 0; f < box.F.rows(); ++f) whole.triangles.push_back(f);
  side.id = 1;
  side.father = 0;
  side.tag = "C\xC3\xB4t\xC3\xA9";  // UTF-8 tags stay
  side.color = Rgb{10, 200, 30};
  side.triangles = {5, 2, 3};
  parts.annotations = {whole, side};
  MeshWriteOptions options;
  options.parts = &parts;
  options.cage = &box;
  const std::string out = (dir / "box.gltf").string();
  write_mesh(out, box, MeshSource{}, options);
  EXPECT_VALID_GLTF(out);
  MeshSource source;
  const Mesh back = read(out, &source);
  EXPECT_EQ(back.F.rows(), box.F.rows()) << "the cage node (named semcage_cage) is part of the scene";
  ASSERT_TRUE(source.parts);
  ASSERT_EQ(source.parts->annotations.size(), 2u);
  EXPECT_EQ(source.parts->annotations[1].tag, side.tag);
  EXPECT_EQ(source.parts->annotations[1].triangles, (std::vector<int>{2, 3, 5}));
  EXPECT_EQ(source.parts->annotations[1].father, 0);
  EXPECT_EQ(source.parts->annotations[1].color, side.color);
  EXPECT_EQ(source.parts->annotations[0].triangles, whole.triangles);
}

// Saving beside the input never overwrites a file the input still uses (its .bin, its images).
TEST(GltfIo, WritingBesideTheInputKeepsTheInputWhole) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  const fs::path dir = scratch("beside");
  for (const auto& e : fs::directory_iterator(kGltf + "BoxTextured-glTF"))
    fs::copy(e.path(), dir / e.path().filename());
  const std::string in = (dir / "BoxTextured.gltf").string();
  std::string bin;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".bin") bin = e.path().stem().string();
  ASSERT_FALSE(bin.empty());
  MeshSource source;
  const Mesh rest = read(in, &source);
  const Mesh edited = moved(rest, some_similarity());
  const std::string out = (dir / (bin + ".gltf")).string();  // its default .bin name is the input's
  write_mesh(out, edited, source);
  EXPECT_VALID_GLTF(in);
  EXPECT_EQ(read(in).V, rest.V);
  EXPECT_VALID_GLTF(out);
  EXPECT_LT((read(out).V - edited.V).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(GltfIo, ImagesGoWithTheAssetToAnotherFolder) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  const fs::path dir = scratch("elsewhere");
  MeshSource source;
  const Mesh rest = read(kGltf + "BoxTextured-glTF/BoxTextured.gltf", &source);
  const std::string out = (dir / "sub" / "box.gltf").string();
  fs::create_directories(dir / "sub");
  write_mesh(out, rest, source);
  EXPECT_VALID_GLTF(out);  // it finds the image beside it
  const tinygltf::Model b = load(out);
  ASSERT_EQ(b.images.size(), 1u);
  EXPECT_TRUE(fs::exists(dir / "sub" / b.images[0].uri));
}

// Other formats come in through Assimp and go out as glTF with what they carry: spider.fbx's
// texture coordinates, normals and the materials its OBJ twin's spider.mtl names. (Its textures are
// named by paths of the authoring machine and are not beside it: left out, noted.)
TEST(GltfIo, AnFbxSceneIsSavedAsGltfWithItsAttributes) {
  SEMCAGE_REQUIRE_ASSIMP_MODELS();
  const fs::path dir = scratch("fbx");
  MeshSource source;
  const Mesh rest = read(test::kAssimpModels + "/FBX/spider.fbx", &source);
  ASSERT_EQ(source.format, MeshFormat::Assimp);
  EXPECT_EQ(rest.F.rows(), read(test::kAssimpModels + "/OBJ/spider.obj").F.rows()) << "the same spider";
  const Mesh edited = moved(rest, some_similarity());
  for (const std::string name : {"spider.glb", "spider.gltf"}) {
    const std::string out = (dir / name).string();
    write_mesh(out, edited, source);
    EXPECT_VALID_GLTF(out);
    EXPECT_LT((read(out).V - edited.V).cwiseAbs().maxCoeff(), 1e-6 * edited.V.cwiseAbs().maxCoeff());
    const tinygltf::Model b = load(out);
    std::set<std::string> materials;
    for (const auto& mat : b.materials) materials.insert(mat.name);
    for (const std::string mtl :
         {"Skin", "HLeibTex", "BeinTex", "Augentex"})  // spider.mtl's, but Brusttex: not in the FBX
      EXPECT_TRUE(materials.count(mtl)) << mtl << " of spider.mtl";
    std::size_t with_uv = 0;
    for (const auto& mesh : b.meshes)
      for (const auto& p : mesh.primitives) with_uv += p.attributes.count("TEXCOORD_0") && p.attributes.count("NORMAL");
    EXPECT_GT(with_uv, 0u);
  }
  EXPECT_THROW(write_mesh((dir / "spider.fbx").string(), edited, source), InputError) << "Assimp is read only";
}

}  // namespace
}  // namespace semcage::io
