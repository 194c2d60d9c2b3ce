// Other formats through Assimp (libassimp-dev), read only: FBX, COLLADA, 3DS, STL, X3D, ... The
// scene Assimp makes is converted into a glTF model (positions, normals, texture coordinates,
// vertex colours, material names and colours, base colour textures, the node hierarchy with its
// transforms), so that everything after reading -- the flattened mesh and its order, saving as
// glTF with every attribute -- is the glTF path's. The one translation unit that includes
// Assimp's headers.

#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

#include "io/gltf_asset.h"
#include "io/gltf_io.h"

namespace semcage::io {
namespace {

int add_indices(tinygltf::Model& m, const std::vector<std::uint32_t>& idx) {
  tinygltf::Accessor a;
  a.bufferView = append_view(m, idx.data(), idx.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  a.type = TINYGLTF_TYPE_SCALAR;
  a.count = idx.size();
  m.accessors.push_back(a);
  return static_cast<int>(m.accessors.size()) - 1;
}

// One Assimp mesh as a glTF primitive; nullopt for one without triangles.
std::optional<tinygltf::Primitive> primitive_of(tinygltf::Model& m, const aiMesh& mesh) {
  std::vector<std::uint32_t> idx;
  for (unsigned f = 0; f < mesh.mNumFaces; ++f)
    if (mesh.mFaces[f].mNumIndices == 3)
      for (int k = 0; k < 3; ++k) idx.push_back(mesh.mFaces[f].mIndices[k]);
  if (idx.empty() || mesh.mNumVertices == 0) return std::nullopt;
  tinygltf::Primitive p;
  p.mode = TINYGLTF_MODE_TRIANGLES;
  p.material = static_cast<int>(mesh.mMaterialIndex);
  std::vector<float> x;
  for (unsigned i = 0; i < mesh.mNumVertices; ++i)
    for (int k = 0; k < 3; ++k) x.push_back(mesh.mVertices[i][k]);
  p.attributes["POSITION"] = append_accessor(m, x, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
  if (mesh.mNormals) {
    x.clear();
    for (unsigned i = 0; i < mesh.mNumVertices; ++i) {
      aiVector3D n = mesh.mNormals[i];
      const float len = n.Length();
      if (len > 0) n /= len;  // glTF normals are unit vectors
      for (int k = 0; k < 3; ++k) x.push_back(n[k]);
    }
    p.attributes["NORMAL"] = append_accessor(m, x, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
  }
  for (unsigned t = 0; t < AI_MAX_NUMBER_OF_TEXTURECOORDS && mesh.mTextureCoords[t]; ++t) {
    x.clear();
    for (unsigned i = 0; i < mesh.mNumVertices; ++i) {
      x.push_back(mesh.mTextureCoords[t][i].x);
      x.push_back(mesh.mTextureCoords[t][i].y);
    }
    p.attributes["TEXCOORD_" + std::to_string(t)] =
        append_accessor(m, x, TINYGLTF_TYPE_VEC2, TINYGLTF_TARGET_ARRAY_BUFFER, false);
  }
  if (mesh.mColors[0]) {
    x.clear();
    for (unsigned i = 0; i < mesh.mNumVertices; ++i)
      for (const float c : {mesh.mColors[0][i].r, mesh.mColors[0][i].g, mesh.mColors[0][i].b, mesh.mColors[0][i].a})
        x.push_back(std::clamp(c, 0.0f, 1.0f));
    p.attributes["COLOR_0"] = append_accessor(m, x, TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER, false);
  }
  p.indices = add_indices(m, idx);
  return p;
}

// A material's name, diffuse colour and diffuse texture (an external file, by its path).
tinygltf::Material material_of(tinygltf::Model& m, const aiMaterial& mat) {
  tinygltf::Material out;
  aiString name;
  if (mat.Get(AI_MATKEY_NAME, name) == AI_SUCCESS) out.name = name.C_Str();
  aiColor4D diffuse;
  if (mat.Get(AI_MATKEY_COLOR_DIFFUSE, diffuse) == AI_SUCCESS)
    out.pbrMetallicRoughness.baseColorFactor = {std::clamp(diffuse.r, 0.0f, 1.0f), std::clamp(diffuse.g, 0.0f, 1.0f),
                                                std::clamp(diffuse.b, 0.0f, 1.0f), std::clamp(diffuse.a, 0.0f, 1.0f)};
  out.pbrMetallicRoughness.metallicFactor = 0.0;
  aiString texture;
  if (mat.GetTexture(aiTextureType_DIFFUSE, 0, &texture) == AI_SUCCESS && texture.length > 0 &&
      texture.C_Str()[0] != '*') {  // "*N": embedded, not carried over
    tinygltf::Image image;
    image.uri = texture.C_Str();
    std::replace(image.uri.begin(), image.uri.end(), '\\', '/');
    m.images.push_back(image);
    tinygltf::Texture t;
    t.source = static_cast<int>(m.images.size()) - 1;
    m.textures.push_back(t);
    out.pbrMetallicRoughness.baseColorTexture.index = static_cast<int>(m.textures.size()) - 1;
  }
  return out;
}

struct SceneConverter {
  const aiScene& scene;
  tinygltf::Model& m;
  std::vector<std::optional<tinygltf::Primitive>> primitives;  ///< per Assimp mesh
  std::map<std::vector<unsigned>, int> mesh_of;                ///< a node's mesh list -> the glTF mesh

  int node(const aiNode& n, int depth) {
    if (depth > 1000) throw InputError("", "the node hierarchy is deeper than 1000");
    tinygltf::Node out;
    out.name = n.mName.C_Str();
    const aiMatrix4x4& t = n.mTransformation;  // row major; glTF's matrix is column major
    if (!t.IsIdentity())
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) out.matrix.push_back(t[r][c]);
    const std::vector<unsigned> meshes(n.mMeshes, n.mMeshes + n.mNumMeshes);
    if (!meshes.empty()) {
      auto [it, fresh] = mesh_of.try_emplace(meshes, static_cast<int>(m.meshes.size()));
      if (fresh) {
        tinygltf::Mesh mesh;
        for (const unsigned k : meshes)
          if (k < primitives.size() && primitives[k]) mesh.primitives.push_back(*primitives[k]);
        if (mesh.primitives.empty()) {
          mesh_of.erase(it);
        } else {
          mesh.name = meshes.size() == 1 ? scene.mMeshes[meshes[0]]->mName.C_Str() : out.name;
          m.meshes.push_back(mesh);
        }
      }
      const auto found = mesh_of.find(meshes);
      if (found != mesh_of.end()) out.mesh = found->second;
    }
    const int index = static_cast<int>(m.nodes.size());
    m.nodes.push_back(out);
    for (unsigned c = 0; c < n.mNumChildren; ++c) {
      const int child = node(*n.mChildren[c], depth + 1);
      m.nodes[static_cast<std::size_t>(index)].children.push_back(child);
    }
    return index;
  }
};

// Texture files are read now (never decoded), so a .glb written from the scene holds them. A path
// from the authoring machine ("D:/projects/.../wood.jpg") is looked for beside the model by its
// file name, as viewers do; a texture found nowhere is dropped from its material (noted), since a
// glTF naming a missing file is invalid.
void read_textures(tinygltf::Model& m, const std::string& dir, const std::string& path, MeshReadInfo* info) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::vector<bool> found(m.images.size(), false);
  for (std::size_t i = 0; i < m.images.size(); ++i) {
    tinygltf::Image& image = m.images[i];
    const fs::path given = image.uri, beside = fs::path(dir) / given, by_name = fs::path(dir) / given.filename();
    const fs::path file = !given.is_absolute() && fs::is_regular_file(beside, ec) ? beside : by_name;
    const std::string ext = file.extension().string();
    image.mimeType = ext == ".png" || ext == ".PNG"                     ? "image/png"
                     : ext == ".jpg" || ext == ".jpeg" || ext == ".JPG" ? "image/jpeg"
                                                                        : "";
    if (fs::is_regular_file(file, ec) && fs::file_size(file, ec) < (std::uintmax_t{1} << 28)) {
      std::ifstream in(file, std::ios::binary);
      image.image.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      image.as_is = !image.image.empty();
      image.uri = fs::relative(file, dir, ec).generic_string();
      found[i] = !image.image.empty() && !image.mimeType.empty();
    }
    if (!found[i] && info) info->notes.push_back(path + ": texture " + quote(given.string()) + " not found, left out");
  }
  // Each texture has its own image (material_of): keep the found ones, renumbered.
  std::vector<int> renumbered(m.textures.size(), -1);
  std::vector<tinygltf::Image> images;
  std::vector<tinygltf::Texture> textures;
  for (std::size_t t = 0; t < m.textures.size(); ++t) {
    const auto source = static_cast<std::size_t>(m.textures[t].source);
    if (!found[source]) continue;
    renumbered[t] = static_cast<int>(textures.size());
    images.push_back(std::move(m.images[source]));
    textures.push_back(m.textures[t]);
    textures.back().source = static_cast<int>(images.size()) - 1;
  }
  m.images = std::move(images);
  m.textures = std::move(textures);
  for (auto& mat : m.materials) {
    int& t = mat.pbrMetallicRoughness.baseColorTexture.index;
    if (t >= 0) t = renumbered[static_cast<std::size_t>(t)];
  }
}

}  // namespace

Mesh read_with_assimp(const std::string& path, MeshReadInfo* info, MeshSource* source) {
  if (info) *info = MeshReadInfo{};
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, "cannot open file");
  Assimp::Importer importer;
  // Triangles only (points and lines dropped), in glTF's texture convention; identical vertices
  // joined (an STL is a soup of triangles), which is deterministic: the same file, the same order.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const unsigned flags = aiProcess_Triangulate | aiProcess_SortByPType | aiProcess_JoinIdenticalVertices |
                         aiProcess_FlipUVs | aiProcess_ValidateDataStructure;
  const aiScene* scene = importer.ReadFile(path, flags);
  if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE))
    throw InputError(path, std::string("Assimp cannot read it: ") +
                               (importer.GetErrorString()[0] ? importer.GetErrorString() : "incomplete scene"));
  auto asset = std::make_shared<GltfAsset>();
  std::string dir = std::filesystem::path(path).parent_path().string();
  asset->dir = dir.empty() ? "." : dir;
  tinygltf::Model& m = asset->model;
  m.asset.version = "2.0";
  m.asset.generator = "semcage (from " + std::filesystem::path(path).filename().string() + " through Assimp)";
  m.buffers.emplace_back();
  for (unsigned i = 0; i < scene->mNumMaterials; ++i) m.materials.push_back(material_of(m, *scene->mMaterials[i]));
  SceneConverter converter{*scene, m, {}, {}};
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) converter.primitives.push_back(primitive_of(m, *scene->mMeshes[i]));
  for (auto& p : converter.primitives)
    if (p && (p->material < 0 || p->material >= static_cast<int>(m.materials.size()))) p->material = -1;
  try {
    m.scenes.emplace_back().nodes.push_back(converter.node(*scene->mRootNode, 0));
  } catch (const InputError& e) {
    throw InputError(path, e.detail());
  }
  m.defaultScene = 0;
  read_textures(m, asset->dir, path, info);
  return adopt_gltf(std::move(asset), MeshFormat::Assimp, path, info, source);
}

}  // namespace semcage::io
