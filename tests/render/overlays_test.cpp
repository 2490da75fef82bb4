#include "render/overlays.hpp"

#include <gtest/gtest.h>

#include <utility>

#include "render/bitmap_font.hpp"
#include "render/line_drawing.hpp"
#include "tests/render/render_test_scenes.hpp"

namespace {

using namespace arkin::render;
using arkin::Pose3;
using arkin::Rgb8;
using test::Frame;

TEST(BitmapFont, TextPixelsFollowTheGlyphs) {
  Frame frame(64, 16);
  TextStyle style;
  style.background = false;
  style.color = {255, 255, 255};
  const int width = draw_text(frame.view(), 2, 3, "H1", style);
  EXPECT_EQ(width, 2 * kGlyphAdvance - 1);
  for (int i = 0; i < 2; ++i) {
    const Glyph& g = glyph("H1"[i]);
    for (int row = 0; row < kGlyphHeight; ++row) {
      for (int col = 0; col < kGlyphWidth; ++col) {
        const bool on = (g[static_cast<std::size_t>(row)] >> (4 - col) & 1) != 0;
        EXPECT_EQ(frame.at(2 + i * kGlyphAdvance + col, 3 + row).r == 255, on) << i << " " << row << " " << col;
      }
    }
  }
  EXPECT_EQ(&glyph('\x01'), &glyph('?'));
  EXPECT_EQ(text_width("ab\nabcd", 2), 4 * 6 * 2 - 2);
  EXPECT_EQ(text_height("ab\nabcd", 1), 9 + 7);
}

TEST(BitmapFont, EveryPrintableGlyphButSpaceHasInk) {
  for (char c = 33; c < 127; ++c) {
    int ink = 0;
    for (std::uint8_t row : glyph(c)) {
      ink += row != 0;
      EXPECT_LT(row, 32) << c;
    }
    EXPECT_GT(ink, 0) << c;
  }
}

TEST(BitmapFont, TextCutByTheFrameEdgeMatchesTheSameTextUncut) {
  // Drawn whole in a large frame, and across each edge of a smaller view into it: the same pixels where both are.
  TextStyle style;
  style.background = false;
  style.color = {255, 255, 255};
  for (const int scale : {1, 2}) {
    style.scale = scale;
    Frame whole(120, 60);
    (void)draw_text(whole.view(), 20, 20, "Wq@8\n|x", style);
    for (const auto& [x0, y0] : {std::pair{23, 0}, std::pair{0, 24}, std::pair{34, 22}, std::pair{0, 0}}) {
      Frame cut(120, 60);
      const arkin::ImageView<Rgb8> view = cut.view().sub(x0, y0, 40, 28);
      (void)draw_text(view, 20 - x0, 20 - y0, "Wq@8\n|x", style);
      for (int y = 0; y < 60; ++y) {
        for (int x = 0; x < 120; ++x) {
          const bool inside = x >= x0 && x < x0 + 40 && y >= y0 && y < y0 + 28;
          EXPECT_EQ(cut.at(x, y), inside ? whole.at(x, y) : Rgb8{}) << scale << " " << x << "," << y;
        }
      }
    }
  }
}

TEST(Overlays, TranslucentBoxesBlendEachChannelInFixedPoint) {
  // Every width from 1 to 70 px (the 16-pixel blocks and the rest), at any offset: (p (256 - a) + c a + 128) >> 8.
  const Rgb8 colour{200, 17, 99};
  for (const float opacity : {0.05f, 0.55f, 0.97f}) {
    const int a = static_cast<int>(opacity * 256.0f + 0.5f);
    for (int width = 1; width <= 70; ++width) {
      Frame frame(80, 3);
      for (int x = 0; x < 80; ++x) {
        frame.at(x, 1) = {static_cast<std::uint8_t>(x * 3), static_cast<std::uint8_t>(255 - x), 255};
      }
      const Frame before = frame;
      fill_rect(frame.view(), 80 - width - width % 7, 1, width, 1, colour, opacity);
      for (int x = 0; x < 80; ++x) {
        const Rgb8 p = before.pixels[80 + static_cast<std::size_t>(x)];
        const bool in = x >= 80 - width - width % 7 && x < 80 - width % 7;
        const auto mix = [&](int v, int c) { return static_cast<std::uint8_t>((v * (256 - a) + c * a + 128) >> 8); };
        const Rgb8 expected = in ? Rgb8{mix(p.r, colour.r), mix(p.g, colour.g), mix(p.b, colour.b)} : p;
        ASSERT_EQ(frame.at(x, 1), expected) << opacity << " " << width << " " << x;
      }
      EXPECT_EQ(frame.at(5, 0), Rgb8{}) << "outside the box's rows";
    }
  }
}

TEST(LineDrawing, AntiAliasedLineCoverageSumsToItsLength) {
  Frame frame(100, 100);
  // A shallow line from (10.0, 20.25) to (70.0, 35.0): each column's two pixels share one unit of coverage.
  draw_line_aa(frame.view(), {10.0f, 20.25f}, {70.0f, 35.0f}, {255, 255, 255});
  double total = 0;
  int partial = 0;
  for (const Rgb8& p : frame.pixels) {
    total += p.r / 255.0;
    partial += p.r > 0 && p.r < 255;
  }
  EXPECT_NEAR(total, 61.0 - 0.5 - 0.5 + 0.0, 1.5);  // columns 10..70, half-weighted ends
  EXPECT_GT(partial, 30);                           // anti-aliased, not a staircase
  // Absurd endpoints are clipped, not iterated over.
  Frame other(100, 100);
  draw_line_aa(other.view(), {-1e9f, 50.0f}, {1e9f, 50.0f}, {255, 0, 0});
  int red = 0;
  for (const Rgb8& p : other.pixels) {
    red += p.r > 200;
  }
  EXPECT_EQ(red, 100);
}

TEST(Overlays, AxesArrowsAndBarsLandWhereTheyShould) {
  const RenderCamera camera = test::vga_camera();
  Frame frame(640, 480);
  // Frame at 1 m straight ahead, axes aligned with the camera: x tip at u = 319.5 + 0.1 * 600.
  draw_axes(frame.view(), camera, Pose3::translation({0, 0, 1}), 0.1, 2.0f);
  EXPECT_GT(frame.at(350, 240).r, 150);  // on the x axis (red)
  EXPECT_LT(frame.at(350, 240).g, 100);
  EXPECT_GT(frame.at(320, 270).g, 150);  // on the y axis (green, pointing down)
  // z points away from the camera: it projects onto the origin; nothing beyond.
  EXPECT_EQ(frame.at(319, 200).r + frame.at(319, 200).g + frame.at(319, 200).b, 0);

  Frame arrows(640, 480);
  ArrowStyle style;
  style.metres_per_unit = 0.01;  // 10 N -> 0.1 m
  style.name = "F";
  style.unit = "N";
  ASSERT_TRUE(draw_arrow(arrows.view(), camera, {0, 0, 1}, {10, 0, 0}, style));
  // Head just behind the tip (u = 379.5): a filled triangle, several pixels tall.
  int head = 0;
  for (int y = 230; y < 250; ++y) {
    head += arrows.at(374, y).r > 200;
  }
  EXPECT_GE(head, 4);
  // Behind the camera: nothing drawn, false.
  Frame behind(640, 480);
  EXPECT_FALSE(draw_arrow(behind.view(), camera, {0, 0, -1}, {10, 0, 0}, style));

  Frame bars(200, 40);
  BarStyle bar;
  ASSERT_TRUE(draw_bar(bars.view(), 0, 10, 101, 10, 0.5, -1.0, 1.0, {}, bar));
  // Zero at x = 50.5, value 0.5 reaches x = 75: filled between, empty beyond.
  EXPECT_EQ(bars.at(60, 15), bar.fill);
  EXPECT_NE(bars.at(90, 15), bar.fill);
  EXPECT_NE(bars.at(30, 15), bar.fill);
  EXPECT_FALSE(draw_bar(bars.view(), 0, 0, 10, 10, 0, 1, 1));
  Frame over(200, 40);
  ASSERT_TRUE(draw_bar(over.view(), 0, 10, 101, 10, 3.0, -1.0, 1.0, {}, bar));
  EXPECT_EQ(over.at(95, 15), bar.over_limit);
}

}  // namespace
