// glTF 2.0 in and out, through tinygltf (libtinygltf-dev), whose header only this file and
// assimp_import.cpp include (through io/gltf_asset.h).
//
// Reading flattens the default scene into one world-space Mesh (the order is documented in
// mesh_io.h) and keeps the whole parsed file. Writing starts from that file and changes only what
// the edit changed: the POSITION, NORMAL and TANGENT accessors of the deformed primitives (or, as
// a morph target, one more target per primitive), their min/max, and the parts in the top-level
// extras. Images are never decoded or re-encoded: their bytes stay where they were (a buffer, a
// data URI or a file beside the asset).

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <sys/stat.h>

#include "io/deformation_gradient.h"
#include "io/gltf_asset.h"
#include "io/gltf_io.h"
#include "io/text_reader.h"
#include "semcage/core/memory.h"
#include "semcage/io/atomic_file.h"

namespace semcage::io {

namespace {

namespace fs = std::filesystem;
using tinygltf::Accessor;
using tinygltf::Model;

constexpr const char* kPartsKey = "semcage";

// ---------------------------------------------------------------------------------------------
// Accessors

int component_count(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    case TINYGLTF_TYPE_MAT2:
      return 4;
    case TINYGLTF_TYPE_MAT3:
      return 9;
    case TINYGLTF_TYPE_MAT4:
      return 16;
    default:
      return 0;
  }
}

int component_size(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

// One component at `p` as a double; normalized integers map to [0, 1] or [-1, 1] as the spec says.
double read_component(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const auto v = static_cast<std::int8_t>(*p);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? *p / 255.0 : *p;
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    default: {  // UNSIGNED_INT
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// Where `count` elements of `element` bytes, `stride` apart, lie in a buffer view: checked against
// the view and its buffer, so a file whose accessors overrun its data is refused, never read past.
const unsigned char* view_data(const Model& m, int view_index, std::size_t offset, std::size_t count,
                               std::size_t element, std::size_t* stride, const std::string& what,
                               const std::string& name) {
  if (view_index < 0 || view_index >= static_cast<int>(m.bufferViews.size()))
    throw InputError(name, what + ": buffer view " + std::to_string(view_index) + " does not exist");
  const tinygltf::BufferView& view = m.bufferViews[static_cast<std::size_t>(view_index)];
  if (view.buffer < 0 || view.buffer >= static_cast<int>(m.buffers.size()))
    throw InputError(name, what + ": buffer " + std::to_string(view.buffer) + " does not exist");
  const std::vector<unsigned char>& data = m.buffers[static_cast<std::size_t>(view.buffer)].data;
  if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset)
    throw InputError(name, what + ": buffer view " + std::to_string(view_index) + " (bytes " +
                               std::to_string(view.byteOffset) + " + " + std::to_string(view.byteLength) +
                               ") overruns its buffer of " + std::to_string(data.size()) + " bytes");
  *stride = view.byteStride ? view.byteStride : element;
  if (*stride < element)
    throw InputError(name, what + ": byteStride " + std::to_string(view.byteStride) + " is smaller than an element");
  const std::size_t needed = count == 0 ? 0 : (count - 1) * *stride + element;
  if (offset > view.byteLength || needed > view.byteLength - offset)
    throw InputError(name, what + ": " + std::to_string(count) + " elements from byte " + std::to_string(offset) +
                               " overrun buffer view " + std::to_string(view_index) + " of " +
                               std::to_string(view.byteLength) + " bytes");
  return data.data() + view.byteOffset + offset;
}

}  // namespace

// Accessor `index` as count x components doubles (row major), sparse substitutions applied.
std::vector<double> read_accessor(const Model& m, int index, const std::string& name) {
  const std::string what = "accessor " + std::to_string(index);
  if (index < 0 || index >= static_cast<int>(m.accessors.size())) throw InputError(name, what + " does not exist");
  const Accessor& a = m.accessors[static_cast<std::size_t>(index)];
  const int nc = component_count(a.type), cs = component_size(a.componentType);
  if (nc == 0 || cs == 0) throw InputError(name, what + ": unknown type or component type");
  const std::size_t element = static_cast<std::size_t>(nc * cs);
  // Without a buffer view the elements are zeros: the file's size does not bound them.
  require_memory(static_cast<double>(a.count) * nc * 8.0, what + " (" + std::to_string(a.count) + " elements)", name);
  std::vector<double> out(a.count * static_cast<std::size_t>(nc), 0.0);
  if (a.bufferView >= 0) {
    std::size_t stride = 0;
    const unsigned char* p = view_data(m, a.bufferView, a.byteOffset, a.count, element, &stride, what, name);
    for (std::size_t i = 0; i < a.count; ++i)
      for (int k = 0; k < nc; ++k)
        out[i * nc + k] =
            read_component(p + i * stride + static_cast<std::size_t>(k * cs), a.componentType, a.normalized);
  }
  if (!a.sparse.isSparse) return out;
  const auto n = static_cast<std::size_t>(std::max(a.sparse.count, 0));
  const int ics = component_size(a.sparse.indices.componentType);
  if (ics == 0 || a.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
      a.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
      a.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_SHORT)
    throw InputError(name, what + ": sparse indices must be unsigned integers");
  std::size_t istride = 0, vstride = 0;
  const unsigned char* ip =
      view_data(m, a.sparse.indices.bufferView, static_cast<std::size_t>(a.sparse.indices.byteOffset), n,
                static_cast<std::size_t>(ics), &istride, what + " sparse indices", name);
  const unsigned char* vp =
      view_data(m, a.sparse.values.bufferView, static_cast<std::size_t>(a.sparse.values.byteOffset), n, element,
                &vstride, what + " sparse values", name);
  for (std::size_t s = 0; s < n; ++s) {
    const auto i = static_cast<std::size_t>(read_component(ip + s * istride, a.sparse.indices.componentType, false));
    if (i >= a.count)
      throw InputError(
          name, what + ": sparse index " + std::to_string(i) + " past its " + std::to_string(a.count) + " elements");
    for (int k = 0; k < nc; ++k)
      out[i * nc + k] =
          read_component(vp + s * vstride + static_cast<std::size_t>(k * cs), a.componentType, a.normalized);
  }
  return out;
}

namespace {

// ---------------------------------------------------------------------------------------------
// Reading: nodes, primitives, the flattened mesh

Eigen::Matrix4d local_matrix(const tinygltf::Node& n) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  if (n.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) M(r, c) = n.matrix[static_cast<std::size_t>(c * 4 + r)];  // column major
    return M;
  }
  Eigen::Affine3d T = Eigen::Affine3d::Identity();
  if (n.translation.size() == 3) T.translate(Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4)
    T.rotate(Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]).normalized());
  if (n.scale.size() == 3) T.scale(Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]));
  return T.matrix();
}

// The triangles of a primitive as indices into its POSITION accessor (strips and fans split).
std::vector<std::array<std::int64_t, 3>> primitive_triangles(const Model& m, const tinygltf::Primitive& p,
                                                             std::size_t vertex_count, const std::string& what,
                                                             const std::string& name) {
  std::vector<std::int64_t> idx;
  if (p.indices >= 0) {
    const Accessor& a = m.accessors.at(static_cast<std::size_t>(p.indices));
    if (a.type != TINYGLTF_TYPE_SCALAR || a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
        a.componentType == TINYGLTF_COMPONENT_TYPE_BYTE || a.componentType == TINYGLTF_COMPONENT_TYPE_SHORT)
      throw InputError(name, what + ": indices must be unsigned integer scalars");
    for (const double v : read_accessor(m, p.indices, name)) idx.push_back(static_cast<std::int64_t>(v));
  } else {
    idx.resize(vertex_count);
    for (std::size_t i = 0; i < vertex_count; ++i) idx[i] = static_cast<std::int64_t>(i);
  }
  for (const std::int64_t i : idx)
    if (i < 0 || static_cast<std::size_t>(i) >= vertex_count)
      throw InputError(
          name, what + ": index " + std::to_string(i) + " past its " + std::to_string(vertex_count) + " vertices");
  std::vector<std::array<std::int64_t, 3>> tris;
  const std::size_t n = idx.size();
  if (p.mode == TINYGLTF_MODE_TRIANGLES) {
    for (std::size_t t = 0; t + 2 < n; t += 3) tris.push_back({idx[t], idx[t + 1], idx[t + 2]});
  } else if (p.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (std::size_t t = 0; t + 2 < n; ++t)
      tris.push_back(t % 2 ? std::array<std::int64_t, 3>{idx[t + 1], idx[t], idx[t + 2]}
                           : std::array<std::int64_t, 3>{idx[t], idx[t + 1], idx[t + 2]});
  } else {  // fan
    for (std::size_t t = 1; t + 1 < n; ++t) tris.push_back({idx[0], idx[t], idx[t + 1]});
  }
  return tris;
}

bool is_triangles(int mode) {
  return mode == TINYGLTF_MODE_TRIANGLES || mode == TINYGLTF_MODE_TRIANGLE_STRIP || mode == TINYGLTF_MODE_TRIANGLE_FAN;
}

// The node write_mesh adds for MeshWriteOptions::cage: {"extras": {"semcage": "cage"}}.
bool is_cage_node(const tinygltf::Node& n) {
  return n.extras.IsObject() && n.extras.Has(kPartsKey) && n.extras.Get(kPartsKey).IsString() &&
         n.extras.Get(kPartsKey).Get<std::string>() == "cage";
}

struct Flattener {
  GltfAsset& asset;
  const std::string& name;
  MeshReadInfo* info;
  std::vector<Eigen::Vector3d> V;
  std::vector<Eigen::Vector3i> F;

  void note(const std::string& s) {
    if (info) info->notes.push_back(name + ": " + s);
  }

  void visit(int node, const Eigen::Matrix4d& parent, std::vector<bool>& on_path) {
    const Model& m = asset.model;
    if (node < 0 || node >= static_cast<int>(m.nodes.size()))
      throw InputError(name, "node " + std::to_string(node) + " does not exist");
    if (on_path[static_cast<std::size_t>(node)])
      throw InputError(name, "node " + std::to_string(node) + " is its own ancestor (the node hierarchy has a cycle)");
    on_path[static_cast<std::size_t>(node)] = true;
    const tinygltf::Node& n = m.nodes[static_cast<std::size_t>(node)];
    const Eigen::Matrix4d world = parent * local_matrix(n);
    if (is_cage_node(n)) {
      note("node " + std::to_string(node) + " is the cage semcage saved with the model: not part of the mesh");
    } else if (n.mesh >= 0) {
      add_mesh(node, n.skin >= 0 ? Eigen::Matrix4d::Identity() : world);
    }
    for (const int child : n.children) visit(child, world, on_path);
    on_path[static_cast<std::size_t>(node)] = false;
  }

  void add_mesh(int node, const Eigen::Matrix4d& world) {
    const Model& m = asset.model;
    const int mesh = m.nodes[static_cast<std::size_t>(node)].mesh;
    if (mesh >= static_cast<int>(m.meshes.size()))
      throw InputError(name, "node " + std::to_string(node) + ": mesh " + std::to_string(mesh) + " does not exist");
    const bool invertible = std::abs(world.topLeftCorner<3, 3>().determinant()) > 1e-300 && world.allFinite();
    std::map<int, std::size_t> block_of;  // POSITION accessor -> block, within this node
    const auto& prims = m.meshes[static_cast<std::size_t>(mesh)].primitives;
    for (std::size_t pi = 0; pi < prims.size(); ++pi) {
      const tinygltf::Primitive& p = prims[pi];
      const std::string what = "mesh " + std::to_string(mesh) + " primitive " + std::to_string(pi);
      const auto pos = p.attributes.find("POSITION");
      if (!is_triangles(p.mode) || pos == p.attributes.end()) {
        note(what + ": " + (pos == p.attributes.end() ? "no positions" : "points or lines") +
             ", kept but not deformed");
        continue;
      }
      if (!invertible) {
        note(what + " (node " + std::to_string(node) + "): its transform is singular, kept but not deformed");
        continue;
      }
      auto [it, fresh] = block_of.try_emplace(pos->second, asset.blocks.size());
      if (fresh) add_block(node, pos->second, world, what);
      GltfBlock& b = asset.blocks[it->second];
      b.primitives.push_back(static_cast<int>(pi));
      const int material = p.material >= 0 && p.material < static_cast<int>(m.materials.size()) ? p.material : -1;
      for (const auto& t : primitive_triangles(m, p, static_cast<std::size_t>(b.count), what, name)) {
        asset.face_material.push_back(material);
        F.emplace_back(static_cast<int>(b.first + t[0]), static_cast<int>(b.first + t[1]),
                       static_cast<int>(b.first + t[2]));
      }
    }
  }

  void add_block(int node, int accessor, const Eigen::Matrix4d& world, const std::string& what) {
    const Model& m = asset.model;
    if (accessor < 0 || accessor >= static_cast<int>(m.accessors.size()) ||
        m.accessors[static_cast<std::size_t>(accessor)].type != TINYGLTF_TYPE_VEC3)
      throw InputError(name, what + ": POSITION must be an accessor of VEC3");
    const std::vector<double> x = read_accessor(m, accessor, name);
    GltfBlock b;
    b.node = node;
    b.accessor = accessor;
    b.world = world;
    b.first = static_cast<Eigen::Index>(V.size());
    b.count = static_cast<Eigen::Index>(x.size() / 3);
    if (V.size() + x.size() / 3 > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw InputError(name, "more than 2^31 vertices");
    for (std::size_t i = 0; i + 2 < x.size(); i += 3) {
      const Eigen::Vector3d p = (world * Eigen::Vector4d(x[i], x[i + 1], x[i + 2], 1)).head<3>();
      if (!p.allFinite())
        throw InputError(name, what + ": vertex " + std::to_string(i / 3) + " of accessor " + std::to_string(accessor) +
                                   " is not finite");
      V.push_back(p);
    }
    asset.blocks.push_back(b);
  }
};

// The roots the mesh is made of: the default scene's (scene 0 without one); every node that is
// nobody's child when the file has no scenes.
std::vector<int> scene_roots(const Model& m, const std::string& name) {
  if (!m.scenes.empty()) {
    const int s = m.defaultScene >= 0 ? m.defaultScene : 0;
    if (s >= static_cast<int>(m.scenes.size()))
      throw InputError(name, "default scene " + std::to_string(s) + " does not exist");
    return m.scenes[static_cast<std::size_t>(s)].nodes;
  }
  std::vector<bool> child(m.nodes.size(), false);
  for (const auto& n : m.nodes)
    for (const int c : n.children)
      if (c >= 0 && c < static_cast<int>(child.size())) child[static_cast<std::size_t>(c)] = true;
  std::vector<int> roots;
  for (std::size_t i = 0; i < child.size(); ++i)
    if (!child[i]) roots.push_back(static_cast<int>(i));
  return roots;
}

// The parts in the top-level extras: {"semcage": {"parts": [{"id", "father", "tag", "color",
// "triangles": [[first, count], ...]}]}}, triangles in mesh order.
std::optional<AnnotationFile> read_parts(const Model& m, Eigen::Index num_faces, const std::string& name) {
  if (!m.extras.IsObject() || !m.extras.Has(kPartsKey)) return std::nullopt;
  const tinygltf::Value& root = m.extras.Get(kPartsKey);
  if (!root.IsObject() || !root.Has("parts") || !root.Get("parts").IsArray())
    throw InputError(name, "extras.semcage: expected an object with a \"parts\" array");
  const tinygltf::Value& parts = root.Get("parts");
  AnnotationFile file;
  for (int i = 0; i < static_cast<int>(parts.ArrayLen()); ++i) {
    const tinygltf::Value& p = parts.Get(i);
    const std::string where = "extras.semcage.parts[" + std::to_string(i) + "]";
    if (!p.IsObject() || !p.Has("tag") || !p.Get("tag").IsString())
      throw InputError(name, where + ": expected an object with a string \"tag\"");
    Annotation a;
    a.tag = p.Get("tag").Get<std::string>();
    if (p.Has("id") && p.Get("id").IsInt()) a.id = p.Get("id").Get<int>();
    if (p.Has("father") && p.Get("father").IsInt()) a.father = p.Get("father").Get<int>();
    if (p.Has("color")) {
      const tinygltf::Value& c = p.Get("color");
      Rgb rgb{};
      for (int k = 0; k < 3; ++k) {
        if (!c.IsArray() || c.ArrayLen() != 3 || !c.Get(k).IsInt() || c.Get(k).Get<int>() < 0 ||
            c.Get(k).Get<int>() > 255)
          throw InputError(name, where + ".color: expected three integers 0-255");
        rgb[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(c.Get(k).Get<int>());
      }
      a.color = rgb;
    }
    // No triangles may be written as [] or (tinygltf writes an empty array so) null, or left out.
    const tinygltf::Value& ranges = p.Get("triangles");
    if (ranges.Type() != tinygltf::NULL_TYPE && !ranges.IsArray())
      throw InputError(name, where + ".triangles: expected an array of [first, count]");
    for (int r = 0; r < static_cast<int>(ranges.ArrayLen()); ++r) {
      const tinygltf::Value& fc = ranges.Get(r);
      const bool ok = fc.IsArray() && fc.ArrayLen() == 2 && fc.Get(0).IsInt() && fc.Get(1).IsInt();
      const std::int64_t first = ok ? fc.Get(0).Get<int>() : -1, count = ok ? fc.Get(1).Get<int>() : -1;
      if (!ok || first < 0 || count < 0 || first + count > num_faces)
        throw InputError(name, where + ".triangles[" + std::to_string(r) + "]: expected [first, count] within the " +
                                   std::to_string(num_faces) + " triangles");
      for (std::int64_t t = first; t < first + count; ++t) a.triangles.push_back(static_cast<int>(t));
    }
    file.annotations.push_back(std::move(a));
  }
  return file;
}

// ---------------------------------------------------------------------------------------------
// Loading through tinygltf: external files read only from regular files the memory can hold, and
// none at all for a file read from memory; images kept as their bytes.

bool keep_image_bytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
  image->as_is = true;
  image->image.assign(bytes, bytes + std::max(size, 0));
  return true;
}

std::string base64(const std::vector<unsigned char>& bytes) {
  static constexpr char digits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t n = (std::uint32_t{bytes[i]} << 16) |
                            (i + 1 < bytes.size() ? std::uint32_t{bytes[i + 1]} << 8 : 0) |
                            (i + 2 < bytes.size() ? std::uint32_t{bytes[i + 2]} : 0);
    out += digits[(n >> 18) & 63];
    out += digits[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? digits[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? digits[n & 63] : '=';
  }
  return out;
}

// External images keep their uri, images in a buffer view their view; an image read from a data
// URI (tinygltf keeps only its bytes) goes back as the same data URI.
bool keep_image_uri(const std::string*, const std::string*, const tinygltf::Image* image, bool, std::string* uri,
                    void*) {
  if (!image->uri.empty() || image->bufferView >= 0 || !image->as_is) return false;
  *uri = "data:" + (image->mimeType.empty() ? std::string("application/octet-stream") : image->mimeType) + ";base64," +
         base64(image->image);
  return true;
}

bool read_regular_file(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  if (!user) {
    if (err) *err += "external file '" + path + "' (a glTF read from memory has no folder)\n";
    return false;
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) {
    if (err) *err += "cannot read '" + path + "' (missing, or not a regular file)\n";
    return false;
  }
  try {
    require_memory(static_cast<double>(st.st_size), "external file", path);
  } catch (const InputError& e) {
    if (err) *err += std::string(e.what()) + "\n";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  out->assign(static_cast<std::size_t>(st.st_size), 0);
  in.read(reinterpret_cast<char*>(out->data()), st.st_size);
  return static_cast<bool>(in) || st.st_size == 0;
}

bool file_exists(const std::string& path, void* user) { return user && fs::exists(path); }
std::string expand_path(const std::string& path, void*) { return path; }
bool refuse_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err = "not written by the loader";
  return false;
}

std::string first_lines(const std::string& s) {
  std::string out;
  std::istringstream in(s);
  int n = 0;
  for (std::string line; std::getline(in, line) && n < 3; ++n) out += (out.empty() ? "" : "; ") + line;
  return out;
}

void refuse_unsupported(const Model& m, const std::string& name) {
  for (const std::string& e : m.extensionsRequired)
    if (e == "KHR_draco_mesh_compression" || e == "EXT_meshopt_compression")
      throw InputError(name, "requires " + e + ", which this build cannot decode (export without compression)");
}

}  // namespace

Mesh read_gltf(std::string_view bytes, bool binary, const std::string& base_dir, const std::string& name,
               MeshReadInfo* info, MeshSource* source) {
  if (info) *info = MeshReadInfo{};
  if (bytes.size() >= std::numeric_limits<unsigned int>::max()) throw InputError(name, "larger than 4 GiB");
  auto asset = std::make_shared<GltfAsset>();
  asset->dir = base_dir;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keep_image_bytes, nullptr);
  static int has_folder = 1;
  loader.SetFsCallbacks(
      {file_exists, expand_path, read_regular_file, refuse_write, base_dir.empty() ? nullptr : &has_folder});
  std::string err, warn;
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const auto size = static_cast<unsigned int>(bytes.size());
  if (!binary) require_text(bytes, name, false);
  const bool ok = binary ? loader.LoadBinaryFromMemory(&asset->model, &err, &warn, data, size, base_dir)
                         : loader.LoadASCIIFromString(&asset->model, &err, &warn, bytes.data(), size, base_dir);
  if (!ok) {
    const bool draco = bytes.find("KHR_draco_mesh_compression") != std::string_view::npos;
    throw InputError(name, "not a valid glTF: " + first_lines(err.empty() ? warn : err) +
                               (draco ? " (it uses KHR_draco_mesh_compression, which this build cannot decode)" : ""));
  }
  refuse_unsupported(asset->model, name);
  return adopt_gltf(std::move(asset), binary ? MeshFormat::Glb : MeshFormat::Gltf, name, info, source);
}

Mesh adopt_gltf(std::shared_ptr<GltfAsset> asset, MeshFormat format, const std::string& name, MeshReadInfo* info,
                MeshSource* source) {
  Flattener flat{*asset, name, info, {}, {}};
  std::vector<bool> on_path(asset->model.nodes.size(), false);
  for (const int root : scene_roots(asset->model, name)) flat.visit(root, Eigen::Matrix4d::Identity(), on_path);
  Mesh mesh;
  mesh.V.resize(static_cast<Eigen::Index>(flat.V.size()), 3);
  for (std::size_t i = 0; i < flat.V.size(); ++i) mesh.V.row(static_cast<Eigen::Index>(i)) = flat.V[i].transpose();
  mesh.F.resize(static_cast<Eigen::Index>(flat.F.size()), 3);
  for (std::size_t f = 0; f < flat.F.size(); ++f) mesh.F.row(static_cast<Eigen::Index>(f)) = flat.F[f].transpose();
  asset->rest = mesh;
  source->format = format;
  source->text.clear();
  source->parts = read_parts(asset->model, mesh.num_faces(), name);
  source->gltf = std::move(asset);
  return mesh;
}

Mesh read_gltf_file(const std::string& path, MeshReadInfo* info, MeshSource* source) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file");
  const std::string bytes = read_all(in, path);
  const bool binary = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  std::string dir = fs::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  return read_gltf(bytes, binary, dir, path, info, source);
}

// Appends `size` bytes to buffer 0 as a new buffer view; returns its index.
int append_view(Model& m, const void* bytes, std::size_t size, int target) {
  if (m.buffers.empty()) m.buffers.emplace_back();
  std::vector<unsigned char>& data = m.buffers[0].data;
  while (data.size() % 4) data.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = data.size();
  view.byteLength = size;
  view.target = target;
  if (size)
    data.insert(data.end(), static_cast<const unsigned char*>(bytes), static_cast<const unsigned char*>(bytes) + size);
  m.bufferViews.push_back(view);
  return static_cast<int>(m.bufferViews.size()) - 1;
}

// Appends `values` (count x type's components floats) to buffer 0 as a new accessor; min and max
// are filled when `bounds` (POSITION accessors must have them).
int append_accessor(Model& m, const std::vector<float>& values, int type, int target, bool bounds) {
  Accessor a;
  a.bufferView = append_view(m, values.data(), values.size() * sizeof(float), target);
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.type = type;
  const auto nc = static_cast<std::size_t>(component_count(type));
  a.count = values.size() / nc;
  if (bounds && a.count > 0) {
    a.minValues.assign(nc, std::numeric_limits<double>::infinity());
    a.maxValues.assign(nc, -std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < values.size(); ++i) {
      a.minValues[i % nc] = std::min(a.minValues[i % nc], static_cast<double>(values[i]));
      a.maxValues[i % nc] = std::max(a.maxValues[i % nc], static_cast<double>(values[i]));
    }
  }
  m.accessors.push_back(a);
  return static_cast<int>(m.accessors.size()) - 1;
}

std::string mime_type_of(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png" ? "image/png" : ext == ".jpg" || ext == ".jpeg" ? "image/jpeg" : "";
}

namespace {

// ---------------------------------------------------------------------------------------------
// Writing

// A triangle primitive of `mesh` (positions and 32-bit indices) appended to the file.
tinygltf::Primitive append_triangles(Model& m, const Mesh& mesh) {
  std::vector<float> x;
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i)
    for (int k = 0; k < 3; ++k) x.push_back(static_cast<float>(mesh.V(i, k)));
  std::vector<std::uint32_t> idx;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) idx.push_back(static_cast<std::uint32_t>(mesh.F(f, k)));
  tinygltf::Primitive p;
  p.mode = TINYGLTF_MODE_TRIANGLES;
  p.attributes["POSITION"] = append_accessor(m, x, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
  Accessor indices;
  indices.bufferView = append_view(m, idx.data(), idx.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  indices.type = TINYGLTF_TYPE_SCALAR;
  indices.count = idx.size();
  m.accessors.push_back(indices);
  p.indices = static_cast<int>(m.accessors.size()) - 1;
  return p;
}

// Every reference to each accessor, from anything in the file.
std::vector<int> accessor_references(const Model& m) {
  std::vector<int> refs(m.accessors.size(), 0);
  const auto add = [&](int a) {
    if (a >= 0 && a < static_cast<int>(refs.size())) ++refs[static_cast<std::size_t>(a)];
  };
  for (const auto& mesh : m.meshes)
    for (const auto& p : mesh.primitives) {
      add(p.indices);
      for (const auto& [k, a] : p.attributes) add(a);
      for (const auto& t : p.targets)
        for (const auto& [k, a] : t) add(a);
    }
  for (const auto& s : m.skins) add(s.inverseBindMatrices);
  for (const auto& an : m.animations)
    for (const auto& sa : an.samplers) {
      add(sa.input);
      add(sa.output);
    }
  return refs;
}

// Whether accessor `index` can be overwritten without touching another's bytes: its view overlaps
// no other view of its buffer, and the other accessors of its view are interleaved beside it (same
// stride, other bytes of each element). A file whose views alias (the fuzzer made one: indices
// read from the positions' bytes) gets a new accessor instead.
bool owns_its_bytes(const Model& m, int index) {
  const Accessor& a = m.accessors[static_cast<std::size_t>(index)];
  const tinygltf::BufferView& v = m.bufferViews[static_cast<std::size_t>(a.bufferView)];
  for (std::size_t i = 0; i < m.bufferViews.size(); ++i) {
    const tinygltf::BufferView& w = m.bufferViews[i];
    if (static_cast<int>(i) == a.bufferView || w.buffer != v.buffer) continue;
    if (w.byteOffset < v.byteOffset + v.byteLength && v.byteOffset < w.byteOffset + w.byteLength) return false;
  }
  for (const auto& image : m.images)
    if (image.bufferView == a.bufferView) return false;
  const std::size_t element = static_cast<std::size_t>(component_count(a.type) * component_size(a.componentType));
  const std::size_t stride = v.byteStride ? v.byteStride : element;
  for (std::size_t i = 0; i < m.accessors.size(); ++i) {
    const Accessor& b = m.accessors[i];
    if (static_cast<int>(i) == index) continue;
    const bool shares = b.bufferView == a.bufferView ||
                        (b.sparse.isSparse &&
                         (b.sparse.indices.bufferView == a.bufferView || b.sparse.values.bufferView == a.bufferView));
    if (!shares) continue;
    if (b.bufferView != a.bufferView || b.sparse.isSparse || !v.byteStride) return false;
    const std::size_t other = static_cast<std::size_t>(component_count(b.type) * component_size(b.componentType));
    const std::size_t x = a.byteOffset % stride, y = b.byteOffset % stride;
    if (x + element > stride || y + other > stride || (x < y + other && y < x + element)) return false;
  }
  return true;
}

struct BlockGeometry {
  std::vector<Eigen::Vector3d> rest, deformed;  ///< local space, the accessor's elements
  std::vector<std::array<int, 3>> faces;        ///< indices into the above
  bool changed = false;
};

// The vectors of a NORMAL (covectors) or TANGENT accessor moved with the block's triangles.
std::vector<Eigen::Vector3d> moved_vectors(const BlockGeometry& g, const std::vector<Eigen::Vector3d>& vectors,
                                           bool covector) {
  return moved_vertex_vectors(g.rest, g.deformed, g.faces, vectors, covector);
}

struct GltfWriter {
  const GltfAsset& asset;
  const Mesh& deformed;
  const MeshWriteOptions& options;
  const std::string& path;
  Model m;
  std::vector<int> refs, mesh_users;
  std::map<int, int> node_mesh;      ///< traversed node -> the mesh it now owns
  std::set<int> meshes_with_target;  ///< morph export: meshes given a target

  [[noreturn]] void fail(const std::string& why) const { throw std::runtime_error(path + ": " + why); }

  // Each traversed node placing a mesh that other nodes place too gets its own copy, so that
  // every copy keeps the shape its own node gives it.
  void split_instanced_meshes() {
    mesh_users.assign(m.meshes.size(), 0);
    for (const auto& n : m.nodes)
      if (n.mesh >= 0 && n.mesh < static_cast<int>(m.meshes.size())) ++mesh_users[static_cast<std::size_t>(n.mesh)];
    for (const GltfBlock& b : asset.blocks) {
      if (node_mesh.count(b.node)) continue;
      tinygltf::Node& n = m.nodes[static_cast<std::size_t>(b.node)];
      if (mesh_users[static_cast<std::size_t>(n.mesh)] > 1) {
        m.meshes.push_back(m.meshes[static_cast<std::size_t>(n.mesh)]);
        n.mesh = static_cast<int>(m.meshes.size()) - 1;
        mesh_users.push_back(1);
      }
      node_mesh[b.node] = n.mesh;
    }
    refs = accessor_references(m);
  }

  // glTF stores positions as 32-bit floats: an edit that leaves their range cannot be saved.
  void require_float_range(const BlockGeometry& g) const {
    constexpr double kMax = std::numeric_limits<float>::max();
    for (std::size_t i = 0; i < g.deformed.size(); ++i)
      if (!(g.deformed[i].cwiseAbs().maxCoeff() <= kMax) ||
          !((g.deformed[i] - g.rest[i]).cwiseAbs().maxCoeff() <= kMax))
        fail("a vertex (" + std::to_string(i) +
             " of its accessor) moves beyond the range of 32-bit floats, which glTF stores positions in");
  }

  BlockGeometry geometry(const GltfBlock& b, const std::vector<std::vector<int>>& faces_of_block,
                         std::size_t bi) const {
    BlockGeometry g;
    const std::vector<double> x = read_accessor(asset.model, b.accessor, path);
    const Eigen::Matrix4d inverse = b.world.inverse();
    for (Eigen::Index i = 0; i < b.count; ++i) {
      const auto k = static_cast<std::size_t>(3 * i);
      g.rest.emplace_back(x[k], x[k + 1], x[k + 2]);
      const Eigen::Vector3d w = deformed.V.row(b.first + i).transpose();
      g.changed = g.changed || (w.array() != asset.rest.V.row(b.first + i).transpose().array()).any();
      g.deformed.push_back((inverse * w.homogeneous()).head<3>());
    }
    for (const int f : faces_of_block[bi])
      g.faces.push_back({static_cast<int>(asset.rest.F(f, 0) - b.first), static_cast<int>(asset.rest.F(f, 1) - b.first),
                         static_cast<int>(asset.rest.F(f, 2) - b.first)});
    return g;
  }

  // Writes `values` into accessor `old` in place when nothing else reads it, or as a new accessor
  // that the block's primitives (and only they) now use.
  void put_attribute(const GltfBlock& b, const std::string& attr, int old, const std::vector<float>& values, int type) {
    const int mesh = node_mesh.at(b.node);
    auto& prims = m.meshes[static_cast<std::size_t>(mesh)].primitives;
    int own = 0;
    for (const auto& p : prims) {
      const auto it = p.attributes.find(attr);
      own += it != p.attributes.end() && it->second == old;
    }
    Accessor& a = m.accessors[static_cast<std::size_t>(old)];
    const bool bounds = attr == "POSITION" || !a.minValues.empty();
    const bool in_place = mesh_users[static_cast<std::size_t>(mesh)] == 1 &&
                          refs[static_cast<std::size_t>(old)] == own &&
                          a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT && !a.sparse.isSparse && a.bufferView >= 0 &&
                          !a.normalized && owns_its_bytes(m, old);
    if (!in_place) {
      const int fresh = append_accessor(m, values, type, TINYGLTF_TARGET_ARRAY_BUFFER, bounds);
      for (const int pi : b.primitives) {
        auto& attributes = prims[static_cast<std::size_t>(pi)].attributes;
        if (attributes.count(attr) && attributes[attr] == old) attributes[attr] = fresh;
      }
      return;
    }
    const int nc = component_count(type);
    std::size_t stride = 0;
    const unsigned char* p = view_data(m, a.bufferView, a.byteOffset, a.count, static_cast<std::size_t>(nc) * 4,
                                       &stride, "accessor " + std::to_string(old), path);
    auto* q = const_cast<unsigned char*>(p);
    for (std::size_t i = 0; i < a.count; ++i)
      std::memcpy(q + i * stride, &values[i * nc], static_cast<std::size_t>(nc) * 4);
    if (bounds) {
      const Accessor fresh = [&] {
        Model scratch;
        append_accessor(scratch, values, type, 0, true);
        return scratch.accessors[0];
      }();
      a.minValues = fresh.minValues;
      a.maxValues = fresh.maxValues;
    }
  }

  // The first three components of each of the `count` elements of an attribute (and the fourth,
  // a tangent's handedness, into `w`); empty when the accessor cannot be read or has another count
  // than its positions -- such an attribute is left as it is, it never stops a save.
  std::vector<Eigen::Vector3d> vec3s(int accessor, std::size_t count, int components, std::vector<double>* w) const {
    std::vector<double> x;
    try {
      x = read_accessor(asset.model, accessor, path);
    } catch (const InputError&) {
      return {};
    }
    if (x.size() != count * static_cast<std::size_t>(components)) return {};
    std::vector<Eigen::Vector3d> out;
    for (std::size_t i = 0; i < count; ++i) {
      out.emplace_back(x[i * components], x[i * components + 1], x[i * components + 2]);
      if (w) w->push_back(components == 4 ? x[i * components + 3] : 1.0);
    }
    return out;
  }

  static std::vector<float> floats(const std::vector<Eigen::Vector3d>& v, const std::vector<double>* w = nullptr) {
    std::vector<float> out;
    for (std::size_t i = 0; i < v.size(); ++i) {
      for (int k = 0; k < 3; ++k) out.push_back(static_cast<float>(v[i][k]));
      if (w) out.push_back(static_cast<float>((*w)[i]));
    }
    return out;
  }

  // The accessor each of the block's primitives uses for `attr` (distinct, in order).
  std::vector<int> block_attribute(const GltfBlock& b, const std::string& attr) const {
    std::vector<int> out;
    const auto& prims =
        asset.model.meshes[static_cast<std::size_t>(asset.model.nodes[static_cast<std::size_t>(b.node)].mesh)]
            .primitives;
    for (const int pi : b.primitives) {
      const auto it = prims[static_cast<std::size_t>(pi)].attributes.find(attr);
      if (it != prims[static_cast<std::size_t>(pi)].attributes.end() &&
          std::find(out.begin(), out.end(), it->second) == out.end())
        out.push_back(it->second);
    }
    return out;
  }

  void deform_block(const GltfBlock& b, const BlockGeometry& g) {
    if (!g.changed) return;
    put_attribute(b, "POSITION", b.accessor, floats(g.deformed), TINYGLTF_TYPE_VEC3);
    for (const int n : block_attribute(b, "NORMAL")) {
      const auto normals = vec3s(n, g.rest.size(), 3, nullptr);
      if (!normals.empty()) put_attribute(b, "NORMAL", n, floats(moved_vectors(g, normals, true)), TINYGLTF_TYPE_VEC3);
    }
    for (const int t : block_attribute(b, "TANGENT")) {
      std::vector<double> w;
      const auto tangents = vec3s(t, g.rest.size(), 4, &w);
      if (!tangents.empty())
        put_attribute(b, "TANGENT", t, floats(moved_vectors(g, tangents, false), &w), TINYGLTF_TYPE_VEC4);
    }
  }

  void add_target(const GltfBlock& b, const BlockGeometry& g) {
    std::vector<Eigen::Vector3d> delta(g.rest.size());
    for (std::size_t i = 0; i < delta.size(); ++i) delta[i] = g.deformed[i] - g.rest[i];
    std::map<std::string, int> target{{"POSITION", append_accessor(m, floats(delta), TINYGLTF_TYPE_VEC3, 0, true)}};
    const std::vector<int> normals = block_attribute(b, "NORMAL");
    const auto n = normals.size() == 1 ? vec3s(normals[0], g.rest.size(), 3, nullptr) : std::vector<Eigen::Vector3d>{};
    if (!n.empty()) {
      auto moved = moved_vectors(g, n, true);
      for (std::size_t i = 0; i < moved.size(); ++i) moved[i] -= n[i];
      target["NORMAL"] = append_accessor(m, floats(moved), TINYGLTF_TYPE_VEC3, 0, false);
    }
    const int mesh = node_mesh.at(b.node);
    for (const int pi : b.primitives)
      m.meshes[static_cast<std::size_t>(mesh)].primitives[static_cast<std::size_t>(pi)].targets.push_back(target);
    meshes_with_target.insert(mesh);
  }

  // Morph export: primitives left out of the mesh (points, lines) get a zero target too, since
  // every primitive of a mesh has as many targets; the mesh's weights (and animated weights) get
  // one more, 1; the target is named in extras.targetNames, as Blender and three.js read it.
  void finish_targets() {
    for (const int mi : meshes_with_target) {
      tinygltf::Mesh& mesh = m.meshes[static_cast<std::size_t>(mi)];
      std::size_t targets = 0;
      for (const auto& p : mesh.primitives) targets = std::max(targets, p.targets.size());
      for (auto& p : mesh.primitives)
        if (p.targets.size() < targets && p.attributes.count("POSITION")) {
          Accessor zero;
          zero.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
          zero.type = TINYGLTF_TYPE_VEC3;
          zero.count = m.accessors[static_cast<std::size_t>(p.attributes.at("POSITION"))].count;
          zero.minValues = zero.maxValues = {0, 0, 0};
          m.accessors.push_back(zero);
          p.targets.push_back({{"POSITION", static_cast<int>(m.accessors.size()) - 1}});
        }
      mesh.weights.resize(targets - 1, 0.0);
      mesh.weights.push_back(1.0);
      name_target(mesh.extras, targets);
      extend_animated_weights(mi, targets - 1);
    }
    for (auto& n : m.nodes)
      if (n.mesh >= 0 && meshes_with_target.count(n.mesh) && !n.weights.empty()) n.weights.push_back(1.0);
  }

  static void name_target(tinygltf::Value& extras, std::size_t targets) {
    if (!extras.IsObject() && extras.Type() != tinygltf::NULL_TYPE) return;  // not ours to replace
    tinygltf::Value::Object o = extras.IsObject() ? extras.Get<tinygltf::Value::Object>() : tinygltf::Value::Object{};
    tinygltf::Value::Array names = o.count("targetNames") && o["targetNames"].IsArray()
                                       ? o["targetNames"].Get<tinygltf::Value::Array>()
                                       : tinygltf::Value::Array{};
    while (names.size() + 1 < targets) names.emplace_back(std::string("target ") + std::to_string(names.size()));
    names.emplace_back(std::string("semcage edit"));
    o["targetNames"] = tinygltf::Value(names);
    extras = tinygltf::Value(o);
  }

  // Animations of the weights of a node placing `mesh`: each group of `old` weights in the
  // sampler's output gets the new target's weight (1 for values, 0 for cubic spline tangents).
  void extend_animated_weights(int mesh, std::size_t old) {
    std::map<int, int> done;  // output accessor -> its extended copy
    for (auto& an : m.animations)
      for (const auto& ch : an.channels) {
        if (ch.target_path != "weights" || ch.target_node < 0 || ch.target_node >= static_cast<int>(m.nodes.size()) ||
            m.nodes[static_cast<std::size_t>(ch.target_node)].mesh != mesh || ch.sampler < 0 ||
            ch.sampler >= static_cast<int>(an.samplers.size()) || old == 0)
          continue;
        auto& sampler = an.samplers[static_cast<std::size_t>(ch.sampler)];
        if (!done.count(sampler.output)) {
          std::vector<double> w;
          try {
            w = read_accessor(m, sampler.output, path);
          } catch (const InputError&) {
            continue;  // an animation that cannot be read is left as it is
          }
          const bool cubic = sampler.interpolation == "CUBICSPLINE";
          std::vector<float> out;
          for (std::size_t g = 0; g * old < w.size(); ++g) {
            for (std::size_t k = 0; k < old && g * old + k < w.size(); ++k)
              out.push_back(static_cast<float>(w[g * old + k]));
            out.push_back(!cubic || g % 3 == 1 ? 1.0f : 0.0f);
          }
          const int fresh = append_accessor(m, out, TINYGLTF_TYPE_SCALAR, 0, false);
          done[sampler.output] = fresh;
        }
        sampler.output = done[sampler.output];
      }
  }

  void write_parts() {
    if (!options.parts) return;
    if (!m.extras.IsObject() && m.extras.Type() != tinygltf::NULL_TYPE) return;  // the user's, not an object
    tinygltf::Value::Array parts;
    for (const Annotation& a : options.parts->annotations) {
      tinygltf::Value::Object p;
      if (a.id) p["id"] = tinygltf::Value(*a.id);
      if (a.father) p["father"] = tinygltf::Value(*a.father);
      p["tag"] = tinygltf::Value(a.tag);
      if (a.color)
        p["color"] = tinygltf::Value(tinygltf::Value::Array{tinygltf::Value(int((*a.color)[0])),
                                                            tinygltf::Value(int((*a.color)[1])),
                                                            tinygltf::Value(int((*a.color)[2]))});
      std::vector<int> t = a.triangles;
      std::sort(t.begin(), t.end());
      t.erase(std::unique(t.begin(), t.end()), t.end());
      tinygltf::Value::Array ranges;
      for (std::size_t i = 0; i < t.size();) {
        std::size_t j = i + 1;
        while (j < t.size() && t[j] == t[j - 1] + 1) ++j;
        ranges.emplace_back(tinygltf::Value::Array{tinygltf::Value(t[i]), tinygltf::Value(int(j - i))});
        i = j;
      }
      p["triangles"] = tinygltf::Value(ranges);
      parts.emplace_back(p);
    }
    tinygltf::Value::Object o =
        m.extras.IsObject() ? m.extras.Get<tinygltf::Value::Object>() : tinygltf::Value::Object{};
    o[kPartsKey] =
        tinygltf::Value(tinygltf::Value::Object{{"version", tinygltf::Value(1)}, {"parts", tinygltf::Value(parts)}});
    m.extras = tinygltf::Value(o);
  }

  void write_cage() {
    if (!options.cage || options.cage->F.rows() == 0) return;
    const tinygltf::Primitive p = append_triangles(m, *options.cage);
    tinygltf::Mesh mesh;
    mesh.name = "semcage_cage";
    mesh.primitives.push_back(p);
    m.meshes.push_back(mesh);
    tinygltf::Node node;
    node.name = "semcage_cage";
    node.extras = tinygltf::Value(tinygltf::Value::Object{{kPartsKey, tinygltf::Value(std::string("cage"))}});
    node.mesh = static_cast<int>(m.meshes.size()) - 1;
    if (m.scenes.empty()) {  // the scene that was implied (every root) becomes explicit, with the cage
      m.scenes.emplace_back().nodes = scene_roots(m, path);
      m.defaultScene = 0;
    }
    m.nodes.push_back(node);
    m.scenes[static_cast<std::size_t>(std::max(m.defaultScene, 0))].nodes.push_back(static_cast<int>(m.nodes.size()) -
                                                                                    1);
  }

  void run() {
    if (deformed.V.rows() != asset.rest.V.rows())
      fail("the mesh has " + std::to_string(deformed.V.rows()) + " vertices, the glTF it was read from " +
           std::to_string(asset.rest.V.rows()));
    m = asset.model;
    split_instanced_meshes();
    std::vector<std::vector<int>> faces_of_block(asset.blocks.size());
    std::vector<Eigen::Index> firsts;
    for (const GltfBlock& b : asset.blocks) firsts.push_back(b.first);
    for (Eigen::Index f = 0; f < asset.rest.F.rows(); ++f) {
      const auto it = std::upper_bound(firsts.begin(), firsts.end(), asset.rest.F(f, 0));
      faces_of_block[static_cast<std::size_t>(it - firsts.begin() - 1)].push_back(static_cast<int>(f));
    }
    for (std::size_t bi = 0; bi < asset.blocks.size(); ++bi) {
      const BlockGeometry g = geometry(asset.blocks[bi], faces_of_block, bi);
      require_float_range(g);
      if (options.gltf_export == GltfExport::MorphTarget)
        add_target(asset.blocks[bi], g);
      else
        deform_block(asset.blocks[bi], g);
    }
    finish_targets();
    write_parts();
    write_cage();
  }
};

// A new glTF of a plain mesh: one buffer, one mesh, one node.
std::shared_ptr<GltfAsset> asset_of(const Mesh& mesh) {
  auto asset = std::make_shared<GltfAsset>();
  Model& m = asset->model;
  m.asset.version = "2.0";
  m.asset.generator = "semcage";
  asset->rest.V = mesh.V.cast<float>().cast<double>();
  asset->rest.F = mesh.F;
  asset->face_material.assign(static_cast<std::size_t>(mesh.F.rows()), -1);
  m.scenes.emplace_back();
  m.defaultScene = 0;
  if (mesh.F.rows() == 0) return asset;  // an empty scene: glTF has no empty accessors
  const tinygltf::Primitive p = append_triangles(m, mesh);
  m.meshes.emplace_back().primitives.push_back(p);
  tinygltf::Node node;
  node.mesh = 0;
  m.nodes.push_back(node);
  m.scenes[0].nodes.push_back(0);
  asset->blocks.push_back(GltfBlock{0, 0, Eigen::Matrix4d::Identity(), 0, mesh.V.rows(), {0}});
  return asset;
}

std::string percent_decoded(const std::string& uri) {
  std::string out;
  for (std::size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() && std::isxdigit(static_cast<unsigned char>(uri[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(uri[i + 2]))) {
      out += static_cast<char>(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

bool is_data_uri(const std::string& uri) { return uri.rfind("data:", 0) == 0; }

void write_bytes(const std::string& path, const std::vector<unsigned char>& data) {
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
  });
}

// External images go beside the output when it is written to another folder (never re-encoded).
void copy_images(const Model& m, const std::string& from_dir, const fs::path& to_dir) {
  if (from_dir.empty()) return;
  for (const auto& image : m.images) {
    if (image.uri.empty() || is_data_uri(image.uri)) continue;
    const fs::path rel = percent_decoded(image.uri);
    if (rel.is_absolute() || rel.lexically_normal().string().rfind("..", 0) == 0) continue;  // left where it is
    const fs::path src = fs::path(from_dir) / rel, dst = to_dir / rel;
    std::error_code ec;
    if (!fs::is_regular_file(src, ec) || (fs::exists(dst, ec) && fs::equivalent(src, dst, ec))) continue;
    fs::create_directories(dst.parent_path(), ec);
    std::ifstream in(src, std::ios::binary);
    const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    write_bytes(dst.string(), bytes);
  }
}

// All buffers as one (a .glb has one binary chunk), views moved to their new offsets.
void merge_buffers(Model& m) {
  if (m.buffers.size() <= 1 && (m.buffers.empty() || m.buffers[0].uri.empty())) return;
  std::vector<std::size_t> offset;
  tinygltf::Buffer merged;
  for (auto& b : m.buffers) {
    while (merged.data.size() % 8) merged.data.push_back(0);
    offset.push_back(merged.data.size());
    merged.data.insert(merged.data.end(), b.data.begin(), b.data.end());
  }
  for (auto& v : m.bufferViews) {
    if (v.buffer < 0 || v.buffer >= static_cast<int>(offset.size())) continue;  // already broken: left as it was
    v.byteOffset += offset[static_cast<std::size_t>(v.buffer)];
    v.buffer = 0;
  }
  m.buffers = {merged};
}

// A .glb is one file: its images (external files and data URIs, as read) go into its binary chunk.
void embed_images(Model& m) {
  for (auto& image : m.images) {
    if (image.bufferView >= 0 || !image.as_is || image.image.empty()) continue;
    if (image.mimeType.empty()) image.mimeType = mime_type_of(percent_decoded(image.uri));
    if (image.mimeType.empty()) continue;  // stays an external file
    image.uri.clear();
    image.bufferView = append_view(m, image.image.data(), image.image.size(), 0);
  }
}

// The file's JSON as tinygltf serialises it, with the buffers' bytes left out (they are written
// as .bin files or the GLB's binary chunk) and the objects it writes as null (an empty scene, say)
// written as {}.
nlohmann::json json_without_buffers(Model& m, std::vector<std::vector<unsigned char>>* data, const std::string& path) {
  for (auto& b : m.buffers) {
    data->push_back(std::move(b.data));
    b.data.clear();
  }
  tinygltf::TinyGLTF writer;
  writer.SetImageWriter(keep_image_uri, nullptr);
  std::ostringstream s(std::ios::out | std::ios::binary);
  if (!writer.WriteGltfSceneToStream(&m, s, false, false)) throw std::runtime_error(path + ": the glTF writer failed");
  nlohmann::json j = nlohmann::json::parse(s.str());
  for (auto& [key, value] : j.items())
    if (value.is_array())
      for (auto& element : value)
        if (element.is_null()) element = nlohmann::json::object();
  for (std::size_t i = 0; i < data->size(); ++i) {
    j["buffers"][i].erase("uri");
    j["buffers"][i]["byteLength"] = (*data)[i].size();
  }
  return j;
}

void write_glb(const std::string& path, const nlohmann::json& j, const std::vector<unsigned char>& bin) {
  std::string json = j.dump();
  while (json.size() % 4) json += ' ';
  const std::size_t bin_padded = (bin.size() + 3) / 4 * 4;
  const auto u32 = [](std::string& s, std::size_t v) {
    for (int k = 0; k < 4; ++k) s += static_cast<char>((v >> (8 * k)) & 0xFF);
  };
  std::string head = "glTF";
  u32(head, 2);
  u32(head, 12 + 8 + json.size() + (bin.empty() ? 0 : 8 + bin_padded));
  u32(head, json.size());
  head += "JSON";
  write_file_atomically(path, [&](std::ostream& o) {
    o << head << json;
    if (bin.empty()) return;
    std::string chunk;
    u32(chunk, bin_padded);
    chunk += std::string("BIN\0", 4);
    o << chunk;
    o.write(reinterpret_cast<const char*>(bin.data()), static_cast<std::streamsize>(bin.size()));
    o << std::string(bin_padded - bin.size(), '\0');
  });
}

void serialize(Model& m, const std::string& path, const std::string& from_dir) {
  const fs::path out = path;
  const fs::path dir = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  std::vector<std::vector<unsigned char>> data;
  if (mesh_format_from_path(path) == MeshFormat::Glb) {
    merge_buffers(m);
    embed_images(m);
    const nlohmann::json j = json_without_buffers(m, &data, path);
    write_glb(path, j, data.empty() ? std::vector<unsigned char>{} : data[0]);
    return;
  }
  copy_images(m, from_dir, dir);
  // Buffers become <stem>.bin, <stem>_1.bin, ... beside the .gltf, written first. A name that the
  // asset read still refers to (its own .bin, an image) gets a suffix: the user's input stays whole.
  std::set<fs::path> taken;
  std::error_code ec;
  if (!from_dir.empty()) {
    for (const auto& b : m.buffers)
      if (!b.uri.empty() && !is_data_uri(b.uri))
        taken.insert(fs::weakly_canonical(fs::path(from_dir) / percent_decoded(b.uri), ec));
    for (const auto& im : m.images)
      if (!im.uri.empty() && !is_data_uri(im.uri))
        taken.insert(fs::weakly_canonical(fs::path(from_dir) / percent_decoded(im.uri), ec));
  }
  nlohmann::json j = json_without_buffers(m, &data, path);
  for (std::size_t i = 0; i < data.size(); ++i) {
    std::string name = out.stem().string() + (i ? "_" + std::to_string(i) : "");
    while (taken.count(fs::weakly_canonical(dir / (name + ".bin"), ec))) name += "_semcage";
    write_bytes((dir / (name + ".bin")).string(), data[i]);
    j["buffers"][i]["uri"] = name + ".bin";
  }
  const std::string text = j.dump(2) + "\n";
  write_file_atomically(path,
                        [&](std::ostream& o) { o.write(text.data(), static_cast<std::streamsize>(text.size())); });
}

}  // namespace

void write_gltf_file(const std::string& path, const Mesh& mesh, const MeshSource& source,
                     const MeshWriteOptions& options) {
  const std::shared_ptr<const GltfAsset> asset = source.gltf ? source.gltf : asset_of(mesh);
  GltfWriter w{*asset, mesh, options, path, {}, {}, {}, {}, {}};
  try {
    w.run();
  } catch (const InputError& e) {  // the file as read cannot be written back: say so as a write error
    throw std::runtime_error(path + ": " + e.detail());
  }
  serialize(w.m, path, asset->dir);
}

}  // namespace semcage::io
