#include "semcage/render_gl/text_panel.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <utility>

#include <Eigen/Geometry>
#include <imgui.h>

#include "semcage/render_gl/gl_check.h"

namespace semcage::render {
namespace {

constexpr float kFontPixels = 32.0f;  // the atlas's glyph size: about 2 mm per line at arm's length
constexpr float kMargin = 10.0f;      // panel pixels around the text
constexpr std::array<std::uint8_t, 4> kBackground{18, 18, 24, 190};

struct Vertex {
  float x, y, u, v;
  std::array<std::uint8_t, 4> rgba;
};

const char* const kVertexShader = R"(#version 330 core
layout(location = 0) in vec2 position;
layout(location = 1) in vec2 uv;
layout(location = 2) in vec4 color;
uniform mat4 mvp;
out vec2 f_uv;
out vec4 f_color;
void main() {
  f_uv = uv;
  f_color = color;
  gl_Position = mvp * vec4(position, 0.0, 1.0);
})";

const char* const kFragmentShader = R"(#version 330 core
in vec2 f_uv;
in vec4 f_color;
uniform sampler2D atlas;
out vec4 frag;
void main() {
  float coverage = texture(atlas, f_uv).r;
  if (f_color.a * coverage <= 0.0) discard;
  frag = vec4(f_color.rgb, f_color.a * coverage);
})";

}  // namespace

struct TextPanel::Gl {
  ImFontAtlas atlas;
  ImFont* font = nullptr;
  GLuint program = 0, texture = 0, vao = 0, vbo = 0;
  GLint mvp = -1;

  Gl() {
    ImFontConfig config;
    config.SizePixels = kFontPixels;
    font = atlas.AddFontDefault(&config);
    unsigned char* pixels = nullptr;
    int w = 0, h = 0;
    atlas.GetTexDataAsAlpha8(&pixels, &w, &h);

    program = link_program({{GL_VERTEX_SHADER, kVertexShader}, {GL_FRAGMENT_SHADER, kFragmentShader}});
    mvp = glGetUniformLocation(program, "mvp");

    glGenTextures(1, &texture);
    glBindTexture(GL_TEXTURE_2D, texture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    SEMCAGE_GL(glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, w, h, 0, GL_RED, GL_UNSIGNED_BYTE, pixels));
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    // Mipmapped: a panel a metre away shows the glyphs at a quarter of their size.
    glGenerateMipmap(GL_TEXTURE_2D);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glBindTexture(GL_TEXTURE_2D, 0);
    atlas.ClearTexData();  // the glyph table stays

    glGenVertexArrays(1, &vao);
    glGenBuffers(1, &vbo);
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(offsetof(Vertex, x)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(offsetof(Vertex, u)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(Vertex),
                          reinterpret_cast<void*>(offsetof(Vertex, rgba)));
    glBindVertexArray(0);
    SEMCAGE_GL(glBindBuffer(GL_ARRAY_BUFFER, 0));
  }
  ~Gl() {
    glDeleteBuffers(1, &vbo);
    glDeleteVertexArrays(1, &vao);
    glDeleteTextures(1, &texture);
    glDeleteProgram(program);
  }
  Gl(const Gl&) = delete;
  Gl& operator=(const Gl&) = delete;
};

TextPanel::TextPanel(int columns, int rows)
    : gl_(std::make_unique<Gl>()), columns_(std::max(columns, 4)), rows_(std::max(rows, 1)) {
  const ImFontGlyph* m = gl_->font->FindGlyph('M');  // ProggyClean is monospaced
  pixel_width_ = 2.0f * kMargin + static_cast<float>(columns_) * (m ? m->AdvanceX : kFontPixels / 2);
  pixel_height_ = 2.0f * kMargin + static_cast<float>(rows_) * gl_->font->FontSize;
}

TextPanel::~TextPanel() = default;

void TextPanel::set_lines(const std::vector<TextLine>& lines) {
  const std::vector<TextLine> shown(
      lines.begin(), lines.begin() + std::min<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(lines.size()), rows_));
  if (shown == lines_ && (vertex_count_ > 0 || lines_.empty())) return;  // unchanged: no upload
  lines_ = shown;
  std::vector<Vertex> v;
  const auto quad = [&](float x0, float y0, float x1, float y1, float u0, float v0, float u1, float v1,
                        std::array<std::uint8_t, 4> c) {
    const Vertex a{x0, y0, u0, v0, c}, b{x1, y0, u1, v0, c}, d{x1, y1, u1, v1, c}, e{x0, y1, u0, v1, c};
    for (const Vertex& p : {a, b, d, a, d, e}) v.push_back(p);
  };
  if (!lines_.empty()) {
    const ImVec2 white = gl_->atlas.TexUvWhitePixel;
    quad(0, 0, pixel_width_, used_pixel_height(), white.x, white.y, white.x, white.y, kBackground);
  }
  const ImFont& font = *gl_->font;
  for (std::size_t row = 0; row < lines_.size(); ++row) {
    std::string text = lines_[row].text;
    if (static_cast<int>(text.size()) > columns_) text = text.substr(0, static_cast<std::size_t>(columns_ - 3)) + "...";
    const Rgb& c = lines_[row].color;
    const std::array<std::uint8_t, 4> rgba{c[0], c[1], c[2], 255};
    float x = kMargin;
    const float y = kMargin + static_cast<float>(row) * font.FontSize;
    for (const unsigned char ch : text) {
      const ImFontGlyph* g = font.FindGlyph(ch < 0x80 ? static_cast<ImWchar>(ch) : static_cast<ImWchar>('?'));
      if (g == nullptr) continue;
      if (g->Visible) quad(x + g->X0, y + g->Y0, x + g->X1, y + g->Y1, g->U0, g->V0, g->U1, g->V1, rgba);
      x += g->AdvanceX;
    }
  }
  vertex_count_ = v.size();
  glBindBuffer(GL_ARRAY_BUFFER, gl_->vbo);
  SEMCAGE_GL(
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(Vertex)), v.data(), GL_DYNAMIC_DRAW));
  glBindBuffer(GL_ARRAY_BUFFER, 0);
}

float TextPanel::used_pixel_height() const {
  return lines_.empty() ? 0.0f : 2.0f * kMargin + static_cast<float>(lines_.size()) * gl_->font->FontSize;
}

Eigen::Matrix4f TextPanel::placement(const Eigen::Vector3f& top, const Eigen::Vector3f& right,
                                     const Eigen::Vector3f& up, float width) const {
  // Panel pixels (x right, y down, origin at the top left) to world units.
  const float s = width / pixel_width_;
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.block<3, 1>(0, 0) = s * right;
  m.block<3, 1>(0, 1) = -s * up;
  m.block<3, 1>(0, 2) = right.cross(up);
  m.block<3, 1>(0, 3) = top - 0.5f * s * pixel_width_ * right;
  return m;
}

std::vector<std::string> wrap_text(const std::string& text, int columns) {
  const std::size_t n = static_cast<std::size_t>(std::max(columns, 1));
  std::vector<std::string> lines;
  std::string line;
  std::size_t i = 0;
  while (i < text.size()) {
    if (text[i] == ' ') {
      ++i;
      continue;
    }
    std::size_t j = text.find(' ', i);
    if (j == std::string::npos) j = text.size();
    std::string word = text.substr(i, j - i);
    i = j;
    while (word.size() > n) {  // a word longer than a line: cut it
      if (!line.empty()) lines.push_back(std::move(line)), line.clear();
      lines.push_back(word.substr(0, n));
      word.erase(0, n);
    }
    if (line.empty())
      line = std::move(word);
    else if (line.size() + 1 + word.size() <= n)
      line += " " + word;
    else
      lines.push_back(std::exchange(line, std::move(word)));
  }
  if (!line.empty()) lines.push_back(std::move(line));
  return lines;
}

void TextPanel::draw(const FrameTarget& target, const Eigen::Matrix4f& model, const Eigen::Matrix4f& view,
                     const Eigen::Matrix4f& projection) const {
  if (vertex_count_ == 0) return;
  SEMCAGE_GL(glBindFramebuffer(GL_FRAMEBUFFER, target.framebuffer));
  glViewport(target.x, target.y, target.width, target.height);
  glEnable(GL_DEPTH_TEST);
  glDepthMask(GL_FALSE);  // over the scene, not into its depth
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glDisable(GL_CULL_FACE);
  glUseProgram(gl_->program);
  const Eigen::Matrix4f mvp = projection * view * model;
  glUniformMatrix4fv(gl_->mvp, 1, GL_FALSE, mvp.data());
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, gl_->texture);
  glUniform1i(glGetUniformLocation(gl_->program, "atlas"), 0);
  glBindVertexArray(gl_->vao);
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(vertex_count_));
  glBindVertexArray(0);
  glBindTexture(GL_TEXTURE_2D, 0);
  glDisable(GL_BLEND);
  SEMCAGE_GL(glDepthMask(GL_TRUE));
}

}  // namespace semcage::render
