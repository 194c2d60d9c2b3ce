#include "semcage/render_gl/renderer.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <numeric>
#include <string>

#include "semcage/render_gl/gl_check.h"

namespace semcage::render {

const char* gl_error_name(GLenum e) {
  switch (e) {
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    default:
      return "an unknown GL error";
  }
}

namespace {

constexpr const char* kMeshVs = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 color;
layout(location = 3) in vec2 uv;
layout(location = 4) in vec4 tint;
uniform mat4 view;
uniform mat4 projection;
out vec3 v_normal;
out vec3 v_color;
out vec2 v_uv;
out vec4 v_tint;
void main() {
  v_normal = mat3(view) * normal;
  v_color = color;
  v_uv = uv;
  v_tint = tint;
  gl_Position = projection * view * vec4(position, 1.0);
})";

// The asset's look: per face its material's base colour (texel 2f) and where its texture lies in
// the atlas (texel 2f + 1: offset, size; size 0 for none), the texture repeated as glTF's default
// sampler does, times the vertex colour.
constexpr const char* kMeshFs = R"(#version 330 core
in vec3 v_normal;
in vec3 v_color;
in vec2 v_uv;
in vec4 v_tint;
uniform samplerBuffer face_colors;
uniform samplerBuffer face_looks;
uniform sampler2D atlas;
uniform bool heat_map;
uniform bool asset_look;
out vec4 frag;
vec3 asset_color() {
  vec4 c = texelFetch(face_looks, 2 * gl_PrimitiveID) * v_tint;
  vec4 rect = texelFetch(face_looks, 2 * gl_PrimitiveID + 1);
  if (rect.z > 0.0) c *= textureLod(atlas, rect.xy + fract(v_uv) * rect.zw, 0.0);
  return c.rgb;
}
void main() {
  vec3 base = heat_map ? v_color : asset_look ? asset_color() : texelFetch(face_colors, gl_PrimitiveID).rgb;
  vec3 n = normalize(v_normal);
  float diffuse = abs(n.z);  // a headlight, two-sided
  frag = vec4(base * (0.28 + 0.72 * diffuse), 1.0);
})";

constexpr const char* kLineVs = R"(#version 330 core
layout(location = 0) in vec3 position;
uniform mat4 view;
uniform mat4 projection;
void main() { gl_Position = projection * view * vec4(position, 1.0); })";

// Core profiles draw 1-pixel lines only; the geometry shader widens each edge into a quad.
constexpr const char* kLineGs = R"(#version 330 core
layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;
uniform vec2 viewport;
uniform float width;
void main() {
  vec4 a = gl_in[0].gl_Position, b = gl_in[1].gl_Position;
  if (a.w <= 0.0 || b.w <= 0.0) return;  // behind the eye: skip rather than clip
  vec2 sa = a.xy / a.w * viewport, sb = b.xy / b.w * viewport;
  vec2 dir = sb - sa;
  if (dot(dir, dir) < 1e-12) return;
  vec2 off = normalize(vec2(-dir.y, dir.x)) * width / viewport;
  gl_Position = vec4(a.xy + off * a.w, a.zw); EmitVertex();
  gl_Position = vec4(a.xy - off * a.w, a.zw); EmitVertex();
  gl_Position = vec4(b.xy + off * b.w, b.zw); EmitVertex();
  gl_Position = vec4(b.xy - off * b.w, b.zw); EmitVertex();
  EndPrimitive();
})";

constexpr const char* kFlatFs = R"(#version 330 core
uniform vec4 color;
out vec4 frag;
void main() { frag = color; })";

// Control points are ray-cast sphere impostors: one point per control point, widened by the
// geometry shader into a billboard facing the eye, and the fragment shader intersects the view
// ray with the sphere and writes its true depth. Exact spheres at any size for 4 vertices each:
// instanced triangle spheres were ten times the cost of the whole model under llvmpipe.
constexpr const char* kPointVs = R"(#version 330 core
layout(location = 1) in vec3 centre;
layout(location = 2) in vec3 color;
uniform mat4 view;
out vec3 g_centre;
out vec3 g_color;
void main() {
  g_centre = (view * vec4(centre, 1.0)).xyz;
  g_color = color;
})";

constexpr const char* kPointGs = R"(#version 330 core
layout(points) in;
layout(triangle_strip, max_vertices = 4) out;
in vec3 g_centre[];
in vec3 g_color[];
uniform mat4 projection;
uniform float radius;
out vec3 f_position;  // view space, on the billboard
flat out vec3 f_centre;
flat out vec3 f_color;
void main() {
  vec3 c = g_centre[0];
  float d = length(c);
  if (d <= radius * 1.001 || c.z >= 0.0) return;  // the eye is inside or behind: skip
  vec3 w = c / d;
  vec3 u = normalize(abs(w.y) < 0.99 ? cross(w, vec3(0, 1, 0)) : cross(w, vec3(1, 0, 0)));
  vec3 v = cross(u, w);
  float half_size = radius * d / sqrt(d * d - radius * radius);  // covers the silhouette
  for (int k = 0; k < 4; ++k) {
    vec2 corner = vec2((k & 1) == 0 ? -1.0 : 1.0, (k & 2) == 0 ? -1.0 : 1.0);
    f_position = c + half_size * (corner.x * u + corner.y * v);
    f_centre = c;
    f_color = g_color[0];
    gl_Position = projection * vec4(f_position, 1.0);
    EmitVertex();
  }
  EndPrimitive();
})";

constexpr const char* kPointFs = R"(#version 330 core
in vec3 f_position;
flat in vec3 f_centre;
flat in vec3 f_color;
uniform mat4 projection;
uniform float radius;
uniform bool flat_color;
uniform vec4 override_color;
out vec4 frag;
void main() {
  vec3 dir = normalize(f_position);
  float b = dot(dir, f_centre);
  float disc = b * b - (dot(f_centre, f_centre) - radius * radius);
  if (disc < 0.0) discard;
  vec3 hit = (b - sqrt(disc)) * dir;
  vec4 clip = projection * vec4(hit, 1.0);
  gl_FragDepth = 0.5 * (clip.z / clip.w) + 0.5;
  if (flat_color) { frag = override_color; return; }
  vec3 n = (hit - f_centre) / radius;
  float light = max(dot(n, -dir), 0.0);
  frag = vec4(f_color * (0.35 + 0.65 * light), 1.0);
})";

// Tracked hands are capsules (a sphere per joint is a capsule with a == b): one point per capsule,
// widened by the geometry shader into the capsule's bounding box in view space, and the fragment
// shader intersects the view ray with the capsule (cylinder, then the two end spheres) and writes
// its true depth, as the control points do.
constexpr const char* kCapsuleVs = R"(#version 330 core
layout(location = 0) in vec3 a;
layout(location = 1) in vec3 b;
layout(location = 2) in float radius;
layout(location = 3) in vec3 color;
uniform mat4 view;
out vec3 g_a;
out vec3 g_b;
out float g_radius;
out vec3 g_color;
void main() {
  g_a = (view * vec4(a, 1.0)).xyz;
  g_b = (view * vec4(b, 1.0)).xyz;
  g_radius = radius;
  g_color = color;
})";

constexpr const char* kCapsuleGs = R"(#version 330 core
layout(points) in;
layout(triangle_strip, max_vertices = 24) out;
in vec3 g_a[];
in vec3 g_b[];
in float g_radius[];
in vec3 g_color[];
uniform mat4 projection;
out vec3 f_position;
flat out vec3 f_a;
flat out vec3 f_b;
flat out float f_radius;
flat out vec3 f_color;
void corner(vec3 p) {
  f_position = p;
  f_a = g_a[0];
  f_b = g_b[0];
  f_radius = g_radius[0];
  f_color = g_color[0];
  gl_Position = projection * vec4(p, 1.0);
  EmitVertex();
}
void main() {
  vec3 a = g_a[0], b = g_b[0];
  float r = g_radius[0];
  if (r <= 0.0) return;
  vec3 d = b - a;
  float len = length(d);
  vec3 u = len > 1e-7 ? d / len : vec3(1, 0, 0);
  vec3 v = normalize(abs(u.y) < 0.9 ? cross(u, vec3(0, 1, 0)) : cross(u, vec3(1, 0, 0)));
  vec3 w = cross(u, v);
  vec3 lo = a - r * u, hi = b + r * u;
  // The box's 8 corners: k bit 0 picks the end, bit 1 the sign along v, bit 2 along w.
  vec3 c[8];
  for (int k = 0; k < 8; ++k)
    c[k] = ((k & 1) == 0 ? lo : hi) + r * (((k & 2) == 0 ? -1.0 : 1.0) * v + ((k & 4) == 0 ? -1.0 : 1.0) * w);
  // Six faces as strips.
  corner(c[0]); corner(c[2]); corner(c[4]); corner(c[6]); EndPrimitive();
  corner(c[1]); corner(c[3]); corner(c[5]); corner(c[7]); EndPrimitive();
  corner(c[0]); corner(c[1]); corner(c[4]); corner(c[5]); EndPrimitive();
  corner(c[2]); corner(c[3]); corner(c[6]); corner(c[7]); EndPrimitive();
  corner(c[0]); corner(c[1]); corner(c[2]); corner(c[3]); EndPrimitive();
  corner(c[4]); corner(c[5]); corner(c[6]); corner(c[7]); EndPrimitive();
})";

constexpr const char* kCapsuleFs = R"(#version 330 core
in vec3 f_position;
flat in vec3 f_a;
flat in vec3 f_b;
flat in float f_radius;
flat in vec3 f_color;
uniform mat4 projection;
out vec4 frag;
// The nearest t > 0 where the ray t * rd meets the sphere about c of radius r, or -1.
float sphere(vec3 rd, vec3 c, float r) {
  float b = dot(rd, c);
  float h = b * b - (dot(c, c) - r * r);
  if (h < 0.0) return -1.0;
  float t = b - sqrt(h);
  return t > 0.0 ? t : -1.0;
}
void main() {
  vec3 rd = normalize(f_position);  // the eye is the origin of view space
  vec3 ba = f_b - f_a, oa = -f_a;
  float baba = dot(ba, ba), bard = dot(ba, rd), baoa = dot(ba, oa), rdoa = dot(rd, oa), oaoa = dot(oa, oa);
  float r = f_radius, t = -1.0;
  if (baba > 1e-14) {
    // The infinite cylinder; its first hit counts when it falls between the ends (the end
    // spheres lie inside the cylinder, so nothing of them can be nearer).
    float A = baba - bard * bard, B = baba * rdoa - baoa * bard, C = baba * oaoa - baoa * baoa - r * r * baba;
    float h = B * B - A * C;
    if (h >= 0.0 && A > 1e-14) {
      float tc = (-B - sqrt(h)) / A;
      float y = baoa + tc * bard;
      if (tc > 0.0 && y > 0.0 && y < baba) t = tc;
    }
  }
  if (t < 0.0) {
    float ta = sphere(rd, f_a, r), tb = sphere(rd, f_b, r);
    t = ta < 0.0 ? tb : (tb < 0.0 ? ta : min(ta, tb));
  }
  if (t < 0.0) discard;
  vec3 hit = t * rd;
  float s = baba > 1e-14 ? clamp(dot(hit - f_a, ba) / baba, 0.0, 1.0) : 0.0;
  vec3 n = normalize(hit - (f_a + s * ba));
  vec4 clip = projection * vec4(hit, 1.0);
  gl_FragDepth = 0.5 * (clip.z / clip.w) + 0.5;
  float light = max(dot(n, -rd), 0.0);
  frag = vec4(f_color * (0.3 + 0.7 * light), 1.0);
})";

GLuint compile(GLenum type, const char* source) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw GlError(std::string("shader compilation failed: ") + log);
  }
  return s;
}

void set_matrices(GLuint program, const Eigen::Matrix4f& view, const Eigen::Matrix4f& projection) {
  glUniformMatrix4fv(glGetUniformLocation(program, "view"), 1, GL_FALSE, view.data());
  glUniformMatrix4fv(glGetUniformLocation(program, "projection"), 1, GL_FALSE, projection.data());
}

void set_color(GLuint program, const char* name, const Rgb& c, float alpha) {
  glUniform4f(glGetUniformLocation(program, name), c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f, alpha);
}

}  // namespace

GLuint link_program(std::initializer_list<std::pair<GLenum, const char*>> stages) {
  const GLuint p = glCreateProgram();
  std::vector<GLuint> shaders;
  for (const auto& [type, src] : stages) {
    shaders.push_back(compile(type, src));
    glAttachShader(p, shaders.back());
  }
  glLinkProgram(p);
  for (const GLuint s : shaders) glDeleteShader(s);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    throw GlError(std::string("shader link failed: ") + log);
  }
  return p;
}

Eigen::Matrix4f to_float(const Eigen::Matrix4d& m) { return m.cast<float>(); }

Renderer::Renderer() {
  mesh_program_ = link_program({{GL_VERTEX_SHADER, kMeshVs}, {GL_FRAGMENT_SHADER, kMeshFs}});
  line_program_ =
      link_program({{GL_VERTEX_SHADER, kLineVs}, {GL_GEOMETRY_SHADER, kLineGs}, {GL_FRAGMENT_SHADER, kFlatFs}});
  point_program_ =
      link_program({{GL_VERTEX_SHADER, kPointVs}, {GL_GEOMETRY_SHADER, kPointGs}, {GL_FRAGMENT_SHADER, kPointFs}});
  capsule_program_ = link_program(
      {{GL_VERTEX_SHADER, kCapsuleVs}, {GL_GEOMETRY_SHADER, kCapsuleGs}, {GL_FRAGMENT_SHADER, kCapsuleFs}});

  SEMCAGE_GL(glGenVertexArrays(1, &mesh_vao_));
  glGenBuffers(1, &mesh_positions_);
  glGenBuffers(1, &mesh_normals_);
  glGenBuffers(1, &mesh_colors_);
  glGenBuffers(1, &mesh_indices_);
  glGenBuffers(1, &face_color_buffer_);
  glGenTextures(1, &face_color_texture_);
  glBindVertexArray(mesh_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, mesh_positions_);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, mesh_normals_);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(1);
  glBindBuffer(GL_ARRAY_BUFFER, mesh_colors_);
  glVertexAttribPointer(2, 3, GL_UNSIGNED_BYTE, GL_TRUE, 0, nullptr);
  glEnableVertexAttribArray(2);
  glGenBuffers(1, &mesh_uv_);
  glGenBuffers(1, &mesh_tint_);
  glGenBuffers(1, &face_look_buffer_);
  glGenTextures(1, &face_look_texture_);
  glGenTextures(1, &atlas_);
  glBindBuffer(GL_ARRAY_BUFFER, mesh_uv_);
  glVertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  glBindBuffer(GL_ARRAY_BUFFER, mesh_tint_);
  glVertexAttribPointer(4, 4, GL_UNSIGNED_BYTE, GL_TRUE, 0, nullptr);
  glVertexAttrib2f(3, 0.0f, 0.0f);  // without an asset look: constants, no arrays to read past
  glVertexAttrib4f(4, 1.0f, 1.0f, 1.0f, 1.0f);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh_indices_);

  SEMCAGE_GL(glGenVertexArrays(1, &cage_vao_));
  glGenBuffers(1, &cage_positions_);
  glGenBuffers(1, &cage_edges_);
  glBindVertexArray(cage_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, cage_positions_);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, cage_edges_);

  SEMCAGE_GL(glGenVertexArrays(1, &sphere_vao_));
  glGenBuffers(1, &instances_);
  glBindVertexArray(sphere_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, instances_);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
  glEnableVertexAttribArray(1);
  glEnableVertexAttribArray(2);

  SEMCAGE_GL(glGenVertexArrays(1, &capsule_vao_));
  glGenBuffers(1, &capsules_);
  glBindVertexArray(capsule_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, capsules_);
  constexpr GLsizei stride = 10 * sizeof(float);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(3 * sizeof(float)));
  glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(6 * sizeof(float)));
  glVertexAttribPointer(3, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(7 * sizeof(float)));
  for (GLuint k = 0; k < 4; ++k) glEnableVertexAttribArray(k);
  SEMCAGE_GL(glBindVertexArray(0));
}

Renderer::~Renderer() {
  const GLuint buffers[] = {mesh_positions_,    mesh_normals_,   mesh_colors_, mesh_indices_,
                            face_color_buffer_, cage_positions_, cage_edges_,  instances_,
                            capsules_,          mesh_uv_,        mesh_tint_,   face_look_buffer_};
  glDeleteBuffers(static_cast<GLsizei>(std::size(buffers)), buffers);
  const GLuint textures[] = {face_color_texture_, face_look_texture_, atlas_};
  glDeleteTextures(static_cast<GLsizei>(std::size(textures)), textures);
  const GLuint vaos[] = {mesh_vao_, cage_vao_, sphere_vao_, capsule_vao_};
  glDeleteVertexArrays(static_cast<GLsizei>(std::size(vaos)), vaos);
  glDeleteProgram(mesh_program_);
  glDeleteProgram(line_program_);
  glDeleteProgram(point_program_);
  glDeleteProgram(capsule_program_);
}

void Renderer::update_capsules(const std::vector<view::Capsule>& capsules) {
  std::vector<float> data;
  data.reserve(10 * capsules.size());
  for (const view::Capsule& c : capsules)
    data.insert(data.end(), {c.a.x(), c.a.y(), c.a.z(), c.b.x(), c.b.y(), c.b.z(), c.radius, c.color[0] / 255.0f,
                             c.color[1] / 255.0f, c.color[2] / 255.0f});
  capsule_count_ = static_cast<GLsizei>(capsules.size());
  glBindBuffer(GL_ARRAY_BUFFER, capsules_);
  SEMCAGE_GL(
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(), GL_STREAM_DRAW));
  glBindBuffer(GL_ARRAY_BUFFER, 0);
}

void Renderer::set_topology(const MatrixX3i& mesh_faces, const MatrixX3i& cage_faces) {
  faces_ = mesh_faces;
  const Eigen::Matrix<GLuint, Eigen::Dynamic, 3, Eigen::RowMajor> idx = mesh_faces.cast<GLuint>();
  mesh_index_count_ = static_cast<GLsizei>(idx.size());
  glBindVertexArray(mesh_vao_);
  SEMCAGE_GL(glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * sizeof(GLuint)), idx.data(),
                          GL_STATIC_DRAW));
  // Unique cage edges, drawn once each.
  std::vector<GLuint> edges;
  std::vector<std::pair<int, int>> seen;
  for (Eigen::Index f = 0; f < cage_faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) seen.push_back(std::minmax(cage_faces(f, k), cage_faces(f, (k + 1) % 3)));
  std::sort(seen.begin(), seen.end());
  seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
  for (const auto& [a, b] : seen) edges.insert(edges.end(), {GLuint(a), GLuint(b)});
  cage_edge_count_ = static_cast<GLsizei>(edges.size());
  glBindVertexArray(cage_vao_);
  SEMCAGE_GL(glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(edges.size() * sizeof(GLuint)), edges.data(),
                          GL_STATIC_DRAW));
  glBindVertexArray(0);
}

void Renderer::update_mesh(const MatrixX3d& V) {
  const auto nv = static_cast<std::size_t>(V.rows());
  scratch_positions_.resize(3 * nv);
  scratch_normals_.assign(3 * nv, 0.0f);
  for (std::size_t i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) scratch_positions_[3 * i + k] = static_cast<float>(V(static_cast<Eigen::Index>(i), k));
  // Area-weighted vertex normals: the unnormalised face normal carries twice the area.
  for (Eigen::Index f = 0; f < faces_.rows(); ++f) {
    const Eigen::Vector3d a = V.row(faces_(f, 0)), b = V.row(faces_(f, 1)), c = V.row(faces_(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d)
        scratch_normals_[3 * static_cast<std::size_t>(faces_(f, k)) + d] += static_cast<float>(n(d));
  }
  // Same size as before (every edit): overwrite in place rather than reallocate.
  const auto bytes = static_cast<GLsizeiptr>(scratch_positions_.size() * sizeof(float));
  const bool reuse = bytes == mesh_buffer_bytes_;
  for (const auto& [buffer, data] :
       {std::pair{mesh_positions_, scratch_positions_.data()}, std::pair{mesh_normals_, scratch_normals_.data()}}) {
    glBindBuffer(GL_ARRAY_BUFFER, buffer);
    if (reuse)
      SEMCAGE_GL(glBufferSubData(GL_ARRAY_BUFFER, 0, bytes, data));
    else
      SEMCAGE_GL(glBufferData(GL_ARRAY_BUFFER, bytes, data, GL_DYNAMIC_DRAW));
  }
  mesh_buffer_bytes_ = bytes;
  // Keep a colour array of the right size so the attribute never reads past its buffer.
  GLint colour_bytes = 0;
  glBindBuffer(GL_ARRAY_BUFFER, mesh_colors_);
  glGetBufferParameteriv(GL_ARRAY_BUFFER, GL_BUFFER_SIZE, &colour_bytes);
  if (static_cast<std::size_t>(colour_bytes) != 3 * nv) {
    const std::vector<std::uint8_t> grey(3 * nv, 200);
    SEMCAGE_GL(glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(grey.size()), grey.data(), GL_DYNAMIC_DRAW));
  }
  glBindBuffer(GL_ARRAY_BUFFER, 0);
}

void Renderer::update_face_colors(const Colors& colors) {
  const Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 4, Eigen::RowMajor> rgba =
      (Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 4>(colors.rows(), 4) << colors,
       Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1>::Constant(colors.rows(), 255))
          .finished();
  glBindBuffer(GL_TEXTURE_BUFFER, face_color_buffer_);
  SEMCAGE_GL(glBufferData(GL_TEXTURE_BUFFER, static_cast<GLsizeiptr>(rgba.size()), rgba.data(), GL_DYNAMIC_DRAW));
  glBindTexture(GL_TEXTURE_BUFFER, face_color_texture_);
  SEMCAGE_GL(glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA8, face_color_buffer_));
  glBindBuffer(GL_TEXTURE_BUFFER, 0);
}

void Renderer::update_vertex_colors(const Colors& colors) {
  const Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 3, Eigen::RowMajor> rgb = colors;
  glBindBuffer(GL_ARRAY_BUFFER, mesh_colors_);
  SEMCAGE_GL(glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(rgb.size()), rgb.data(), GL_DYNAMIC_DRAW));
  glBindBuffer(GL_ARRAY_BUFFER, 0);
}

namespace {

// A texture halved (2 x 2 box filter) until both sides are at most `side`.
Texture fit(Texture t, int side) {
  while (t.width > side || t.height > side) {
    Texture half;
    half.width = std::max(1, t.width / 2);
    half.height = std::max(1, t.height / 2);
    half.rgba.resize(static_cast<std::size_t>(half.width) * half.height * 4);
    for (int y = 0; y < half.height; ++y)
      for (int x = 0; x < half.width; ++x)
        for (int k = 0; k < 4; ++k) {
          int sum = 0;
          for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) {
              const int sx = std::min(2 * x + dx, t.width - 1), sy = std::min(2 * y + dy, t.height - 1);
              sum += t.rgba[(static_cast<std::size_t>(sy) * t.width + sx) * 4 + k];
            }
          half.rgba[(static_cast<std::size_t>(y) * half.width + x) * 4 + k] = static_cast<std::uint8_t>(sum / 4);
        }
    t = std::move(half);
  }
  return t;
}

struct Atlas {
  Texture image;
  std::vector<Eigen::Vector4f> rects;  ///< per texture: offset and size in [0, 1]
};

// The textures side by side in rows (tallest first), each at most `side` pixels a side (2048, halved
// until the atlas is at most 8192 high), in one image at most 4096 wide: one texture unit and one
// draw call for the whole asset.
Atlas pack(const std::vector<Texture>& textures, int side = 2048) {
  constexpr int kWidth = 4096, kHeight = 8192;
  std::vector<Texture> fitted;
  for (const Texture& t : textures) fitted.push_back(fit(t, side));
  std::vector<std::size_t> order(fitted.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return fitted[a].height > fitted[b].height; });
  std::vector<Eigen::Vector2i> at(fitted.size());
  int x = 0, y = 0, row = 0, width = 1;
  for (const std::size_t i : order) {
    if (x + fitted[i].width > kWidth) x = 0, y += row, row = 0;
    at[i] = {x, y};
    x += fitted[i].width;
    width = std::max(width, x);
    row = std::max(row, fitted[i].height);
  }
  if (y + row > kHeight && side > 16) return pack(textures, side / 2);
  Atlas out;
  out.image.width = width;
  out.image.height = std::max(1, y + row);
  out.image.rgba.assign(static_cast<std::size_t>(out.image.width) * out.image.height * 4, 255);
  for (std::size_t i = 0; i < fitted.size(); ++i) {
    const Texture& t = fitted[i];
    for (int r = 0; r < t.height; ++r)
      std::copy_n(
          t.rgba.begin() + static_cast<std::ptrdiff_t>(r) * t.width * 4, t.width * 4,
          out.image.rgba.begin() + (static_cast<std::ptrdiff_t>(at[i].y() + r) * out.image.width + at[i].x()) * 4);
    // Half a texel in from each edge, so bilinear filtering never reads a neighbour.
    const float w = static_cast<float>(out.image.width), h = static_cast<float>(out.image.height);
    out.rects.emplace_back((at[i].x() + 0.5f) / w, (at[i].y() + 0.5f) / h, (t.width - 1.0f) / w, (t.height - 1.0f) / h);
  }
  return out;
}

}  // namespace

void Renderer::set_asset_look(const AssetLook& look) {
  const auto nv = look.uv.rows();
  glBindVertexArray(mesh_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, mesh_uv_);
  SEMCAGE_GL(glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(look.uv.size() * sizeof(float)), look.uv.data(),
                          GL_STATIC_DRAW));
  glEnableVertexAttribArray(3);
  glBindBuffer(GL_ARRAY_BUFFER, mesh_tint_);
  SEMCAGE_GL(
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(look.tint.size()), look.tint.data(), GL_STATIC_DRAW));
  glEnableVertexAttribArray(4);
  glBindVertexArray(0);
  const Atlas atlas = pack(look.textures);
  std::vector<float> faces(8 * look.face_material.size(), 1.0f);
  for (std::size_t f = 0; f < look.face_material.size(); ++f) {
    const int m = look.face_material[f];
    Eigen::Vector4f rect = Eigen::Vector4f::Zero();
    if (m >= 0 && m < static_cast<int>(look.materials.size())) {
      const AssetMaterial& mat = look.materials[static_cast<std::size_t>(m)];
      std::copy(mat.base_color.begin(), mat.base_color.end(), faces.begin() + static_cast<std::ptrdiff_t>(8 * f));
      if (mat.texture >= 0 && mat.texture < static_cast<int>(atlas.rects.size()))
        rect = atlas.rects[static_cast<std::size_t>(mat.texture)];
    }
    std::copy(rect.data(), rect.data() + 4, faces.begin() + static_cast<std::ptrdiff_t>(8 * f + 4));
  }
  glBindBuffer(GL_TEXTURE_BUFFER, face_look_buffer_);
  SEMCAGE_GL(glBufferData(GL_TEXTURE_BUFFER, static_cast<GLsizeiptr>(faces.size() * sizeof(float)), faces.data(),
                          GL_STATIC_DRAW));
  glBindTexture(GL_TEXTURE_BUFFER, face_look_texture_);
  SEMCAGE_GL(glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, face_look_buffer_));
  glBindBuffer(GL_TEXTURE_BUFFER, 0);
  glBindTexture(GL_TEXTURE_2D, atlas_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  SEMCAGE_GL(glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, atlas.image.width, atlas.image.height, 0, GL_RGBA,
                          GL_UNSIGNED_BYTE, atlas.image.rgba.data()));
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glBindTexture(GL_TEXTURE_2D, 0);
  has_asset_look_ = nv > 0 && look.face_material.size() == static_cast<std::size_t>(faces_.rows());
}

void Renderer::update_cage(const MatrixX3d& C, const std::vector<view::ControlPointLook>& looks,
                           const view::AppearanceOptions& appearance) {
  std::vector<float> positions(3 * static_cast<std::size_t>(C.rows()));
  for (Eigen::Index j = 0; j < C.rows(); ++j)
    for (int k = 0; k < 3; ++k) positions[3 * static_cast<std::size_t>(j) + k] = static_cast<float>(C(j, k));
  glBindBuffer(GL_ARRAY_BUFFER, cage_positions_);
  SEMCAGE_GL(glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(positions.size() * sizeof(float)), positions.data(),
                          GL_DYNAMIC_DRAW));
  // Instances: the ones to mark when hidden first, so that pass draws a prefix.
  std::vector<std::size_t> order(looks.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_partition(order.begin(), order.end(), [&](std::size_t j) { return looks[j].mark_occluded; });
  std::vector<float> inst;
  inst.reserve(6 * order.size());
  occluded_instance_count_ = 0;
  for (const std::size_t j : order) {
    const auto& look = looks[j];
    Rgb c = look.color;
    if (look.state == view::PointState::Selected) c = appearance.selected;
    if (look.state == view::PointState::Hovered) c = appearance.hovered;
    occluded_instance_count_ += look.mark_occluded;
    inst.insert(inst.end(), {positions[3 * j], positions[3 * j + 1], positions[3 * j + 2], c[0] / 255.0f, c[1] / 255.0f,
                             c[2] / 255.0f});
  }
  instance_count_ = static_cast<GLsizei>(order.size());
  glBindBuffer(GL_ARRAY_BUFFER, instances_);
  SEMCAGE_GL(glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(inst.size() * sizeof(float)), inst.data(),
                          GL_DYNAMIC_DRAW));
  glBindBuffer(GL_ARRAY_BUFFER, 0);
}

void Renderer::draw(const FrameTarget& target, const Eigen::Matrix4f& view, const Eigen::Matrix4f& projection,
                    const DrawOptions& o) const {
  SEMCAGE_GL(glBindFramebuffer(GL_FRAMEBUFFER, target.framebuffer));
  glViewport(target.x, target.y, target.width, target.height);
  glEnable(GL_DEPTH_TEST);
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
  if (o.clear) {
    glClearColor(o.background[0] / 255.0f, o.background[1] / 255.0f, o.background[2] / 255.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  }

  // 1. The model (with the hands below, what hides things).
  glUseProgram(mesh_program_);
  set_matrices(mesh_program_, view, projection);
  glUniform1i(glGetUniformLocation(mesh_program_, "heat_map"), o.heat_map ? 1 : 0);
  glUniform1i(glGetUniformLocation(mesh_program_, "asset_look"), o.asset_look && has_asset_look_ ? 1 : 0);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_BUFFER, face_look_texture_);
  glUniform1i(glGetUniformLocation(mesh_program_, "face_looks"), 1);
  glActiveTexture(GL_TEXTURE2);
  glBindTexture(GL_TEXTURE_2D, atlas_);
  glUniform1i(glGetUniformLocation(mesh_program_, "atlas"), 2);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_BUFFER, face_color_texture_);
  glUniform1i(glGetUniformLocation(mesh_program_, "face_colors"), 0);
  glBindVertexArray(mesh_vao_);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(1.0f, 1.0f);  // so cage lines lying on the surface stay visible
  SEMCAGE_GL(glDrawElements(GL_TRIANGLES, mesh_index_count_, GL_UNSIGNED_INT, nullptr));
  glDisable(GL_POLYGON_OFFSET_FILL);

  // 1b. Tracked hands: solid, hiding and hidden like the model.
  if (o.show_hands && capsule_count_ > 0) {
    glUseProgram(capsule_program_);
    set_matrices(capsule_program_, view, projection);
    glBindVertexArray(capsule_vao_);
    SEMCAGE_GL(glDrawArrays(GL_POINTS, 0, capsule_count_));
  }

  glDepthMask(GL_FALSE);  // nothing else hides anything
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);

  // 2. The cage: faint where the model hides it, full where seen.
  if (o.show_cage && cage_edge_count_ > 0) {
    glUseProgram(line_program_);
    set_matrices(line_program_, view, projection);
    glUniform2f(glGetUniformLocation(line_program_, "viewport"), float(target.width), float(target.height));
    glUniform1f(glGetUniformLocation(line_program_, "width"), o.cage_line_width);
    glBindVertexArray(cage_vao_);
    glDepthFunc(GL_GREATER);
    set_color(line_program_, "color", o.cage_color, 0.18f);
    glDrawElements(GL_LINES, cage_edge_count_, GL_UNSIGNED_INT, nullptr);
    glDepthFunc(GL_LEQUAL);
    set_color(line_program_, "color", o.cage_color, 0.85f);
    SEMCAGE_GL(glDrawElements(GL_LINES, cage_edge_count_, GL_UNSIGNED_INT, nullptr));
  }
  glDisable(GL_BLEND);

  // 3. Control points: selected and hovered ones show through the model in the occluded colour,
  // then every point is drawn normally where it is visible.
  if (o.show_control_points && instance_count_ > 0) {
    glUseProgram(point_program_);
    set_matrices(point_program_, view, projection);
    glUniform1f(glGetUniformLocation(point_program_, "radius"), o.point_radius);
    glBindVertexArray(sphere_vao_);
    if (occluded_instance_count_ > 0) {
      glDepthFunc(GL_GREATER);
      glUniform1i(glGetUniformLocation(point_program_, "flat_color"), 1);
      set_color(point_program_, "override_color", o.occluded_color, 1.0f);
      glDrawArrays(GL_POINTS, 0, occluded_instance_count_);
    }
    glDepthMask(GL_TRUE);
    glDepthFunc(GL_LESS);
    glUniform1i(glGetUniformLocation(point_program_, "flat_color"), 0);
    SEMCAGE_GL(glDrawArrays(GL_POINTS, 0, instance_count_));
  }
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
  glBindVertexArray(0);
  glUseProgram(0);
}

}  // namespace semcage::render
