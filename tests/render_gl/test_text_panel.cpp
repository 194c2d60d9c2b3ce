// The in-scene text panel, drawn headless so that one panel pixel is one image pixel: where its
// glyphs land, in which colour, and that an empty panel draws nothing.
#include <cmath>

#include "semcage/render_gl/headless.h"
#include "semcage/render_gl/text_panel.h"
#include "test_support.h"

namespace semcage::render {
namespace {

HeadlessContext& context() {
  static HeadlessContext c;
  return c;
}

struct Extent {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  long count = 0;
  void add(int x, int y) {
    x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
    ++count;
  }
};

// The panel drawn filling an image of its own pixel size, over a green background.
Image draw(const TextPanel& panel) {
  const int w = static_cast<int>(std::lround(panel.pixel_width())),
            h = static_cast<int>(std::lround(panel.pixel_height()));
  OffscreenTarget target(w, h, 0);
  glBindFramebuffer(GL_FRAMEBUFFER, target.target().framebuffer);
  glClearColor(0.0f, 1.0f, 0.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  // x in [-1, 1] across the panel (width 2), y scaled so its height fills the image too.
  const Eigen::Matrix4f model =
      panel.placement({0, panel.pixel_height() / panel.pixel_width(), 0}, {1, 0, 0}, {0, 1, 0}, 2.0f);
  Eigen::Matrix4f projection = Eigen::Matrix4f::Identity();
  projection(1, 1) = panel.pixel_width() / panel.pixel_height();
  projection(2, 2) = -1.0f;  // the panel faces +z, towards an eye looking down -z
  panel.draw(target.target(), model, Eigen::Matrix4f::Identity(), projection);
  return target.read();
}

// Pixels brighter than the background in every channel (the glyphs), with `keep` for colour.
Extent glyphs(const Image& img, bool (*keep)(const std::uint8_t*)) {
  Extent e;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (keep(img.at(x, y))) e.add(x, y);
  return e;
}
bool white(const std::uint8_t* c) { return c[0] > 150 && c[1] > 150 && c[2] > 150; }
bool red(const std::uint8_t* c) { return c[0] > 150 && c[1] < 100 && c[2] < 100; }
bool green(const std::uint8_t* c) { return c[0] < 10 && c[1] > 245 && c[2] < 10; }

}  // namespace

TEST(TextPanel, AnEmptyPanelDrawsNothing) {
  context();
  TextPanel panel;
  panel.set_lines({});
  const Image img = draw(panel);
  EXPECT_EQ(glyphs(img, green).count, static_cast<long>(img.width) * img.height);
}

// Glyphs fall in their line's band and cell: one character cell is what a column more adds.
TEST(TextPanel, EachLinesGlyphsFallInItsBandAndCells) {
  context();
  TextPanel panel(40, 2), wider(41, 2);
  const float cell = wider.pixel_width() - panel.pixel_width(), margin = 0.5f * (panel.pixel_width() - 40 * cell);
  const float line = (panel.pixel_height() - 2 * margin) / 2;
  ASSERT_GT(cell, 8.0f);
  ASSERT_GT(line, 20.0f);

  panel.set_lines({{"select"}});
  const Image one = draw(panel);
  // The background covers the lines shown, no more: one line of two.
  const Extent ground = glyphs(one, green);
  EXPECT_NEAR(panel.used_pixel_height(), 2 * margin + line, 0.01);
  EXPECT_EQ(ground.count,
            static_cast<long>(one.width) * (one.height - static_cast<int>(std::lround(panel.used_pixel_height()))));
  EXPECT_NEAR(ground.y0, panel.used_pixel_height(), 1.0);
  const Extent a = glyphs(one, white);
  ASSERT_GT(a.count, 50);
  EXPECT_GE(a.x0, margin - 1);
  EXPECT_LE(a.x1, margin + 6 * cell + 1);
  EXPECT_GT(a.x1, margin + 5 * cell);  // the 't' reaches into the sixth cell
  EXPECT_GE(a.y0, margin - 1);
  EXPECT_LE(a.y1, margin + line + 1);

  panel.set_lines({{"select part snout"}, {"the control points of Snout", {230, 40, 40}}});
  const Image two = draw(panel);
  const Extent b = glyphs(two, white), r = glyphs(two, red);
  EXPECT_GT(b.x1, margin + 16 * cell);
  EXPECT_LE(b.x1, margin + 17 * cell + 1);
  EXPECT_LE(b.y1, margin + line + 1);
  ASSERT_GT(r.count, 50) << "the second line is red";
  EXPECT_GE(r.y0, margin + line - 1);
  EXPECT_LE(r.y1, margin + 2 * line + 1);
  EXPECT_LE(r.x1, margin + 27 * cell + 1);
}

TEST(TextPanel, TextIsWrappedAtSpaces) {
  using V = std::vector<std::string>;
  EXPECT_EQ(wrap_text("the ship sailed at dawn", 10), (V{"the ship", "sailed at", "dawn"}));
  EXPECT_EQ(wrap_text("  two   spaces ", 40), (V{"two spaces"}));
  EXPECT_EQ(wrap_text("abcdefghijkl mn", 5), (V{"abcde", "fghij", "kl mn"}));
  EXPECT_EQ(wrap_text("exactly ten", 11), (V{"exactly ten"}));
  EXPECT_TRUE(wrap_text("", 8).empty());
}

TEST(TextPanel, LongLinesEndInAnEllipsisAndExtraLinesAreDropped) {
  context();
  TextPanel panel(20, 1);
  panel.set_lines({{std::string(60, 'W')}, {"a second line"}});
  EXPECT_EQ(panel.lines().size(), 1u);
  const Image img = draw(panel);
  const Extent e = glyphs(img, white);
  TextPanel wider(21, 1);
  const float cell = wider.pixel_width() - panel.pixel_width(), margin = 0.5f * (panel.pixel_width() - 20 * cell);
  EXPECT_LE(e.x1, margin + 20 * cell + 1) << "nothing past the last column";
  // The last three cells hold dots: low pixels only, none in the upper half of the line.
  Extent dots;
  for (int y = 0; y < img.height; ++y)
    for (int x = static_cast<int>(margin + 17 * cell) + 1; x < img.width; ++x)
      if (white(img.at(x, y))) dots.add(x, y);
  ASSERT_GT(dots.count, 0);
  EXPECT_GT(dots.y0, margin + 0.5f * (panel.pixel_height() - 2 * margin));
}

}  // namespace semcage::render
