#pragma once
// A few lines of text on a panel in the 3D scene: what the VR front end shows in the headset
// (the last spoken phrase, the last command's answer), where no window can hold a console.
//
// Glyphs come from Dear ImGui's font atlas (its embedded ProggyClean, rasterised large) and are
// laid out here as textured quads in the panel's own pixel units; the panel is drawn with any
// view and projection, alpha-blended over the scene, depth-tested against it so a hand in front
// of it hides it. Needs a current GL 3.3 core context whose functions glad has loaded.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "semcage/render_gl/renderer.h"

namespace semcage::render {

/// One line of the panel, and its colour.
struct TextLine {
  std::string text;
  Rgb color{235, 235, 235};
  bool operator==(const TextLine&) const = default;
};

/// `text` broken at spaces into lines of at most `columns` characters (a longer word is cut).
std::vector<std::string> wrap_text(const std::string& text, int columns);

/// The panel (see the top of this file); it needs its GL context current for its whole life.
class TextPanel {
public:
  /// `columns` characters across (at least 4; longer lines end in "..."), `rows` lines (at least 1).
  /// Throws GlError when its shader fails.
  explicit TextPanel(int columns = 48, int rows = 2);
  ~TextPanel();
  TextPanel(const TextPanel&) = delete;
  TextPanel& operator=(const TextPanel&) = delete;

  /// The lines shown (at most `rows`; more are dropped); none: nothing is drawn. The same lines
  /// again cost nothing (callable every frame).
  void set_lines(const std::vector<TextLine>& lines);
  const std::vector<TextLine>& lines() const { return lines_; }
  bool empty() const { return lines_.empty(); }

  /// The panel's size in its own pixel units (x right, y down, the origin at the top left):
  /// with all its rows, and with the lines it shows now (the background covers only those).
  float pixel_width() const { return pixel_width_; }
  float pixel_height() const { return pixel_height_; }
  float used_pixel_height() const;

  /// The panel's transform for `draw`: its top edge's middle at `top`, `width` world units across, its text
  /// running along `right` with `up` (unit, at right angles) up; it reads correctly seen from the
  /// side `right x up` points to.
  Eigen::Matrix4f placement(const Eigen::Vector3f& top, const Eigen::Vector3f& right, const Eigen::Vector3f& up,
                            float width) const;
  /// Draws the panel with `model` (from `placement`), `view` and `projection` into `target`.
  void draw(const FrameTarget& target, const Eigen::Matrix4f& model, const Eigen::Matrix4f& view,
            const Eigen::Matrix4f& projection) const;

private:
  struct Gl;
  std::unique_ptr<Gl> gl_;
  int columns_, rows_;
  float pixel_width_ = 0.0f, pixel_height_ = 0.0f;
  std::vector<TextLine> lines_;
  std::size_t vertex_count_ = 0;
};

}  // namespace semcage::render
