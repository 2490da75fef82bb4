#include "render/label_layout.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace arkin::render {
namespace {

void expect_apart_and_inside(const LabelLayout& layout, int width, int height, const std::vector<LabelBox>& blocked) {
  for (std::size_t i = 0; i < layout.placed(); ++i) {
    const LabelBox& a = layout.label(i);
    EXPECT_GE(a.x, 0);
    EXPECT_GE(a.y, 0);
    EXPECT_LE(a.x + a.width, width);
    EXPECT_LE(a.y + a.height, height);
    for (std::size_t j = i + 1; j < layout.placed(); ++j) EXPECT_FALSE(a.overlaps(layout.label(j))) << i << " " << j;
    for (const LabelBox& b : blocked) EXPECT_FALSE(a.overlaps(b)) << i;
  }
}

TEST(LabelLayout, LabelsAtOneAnchorNeverOverlapAndOnlyTheFirstStaysBesideIt) {
  LabelLayout layout;
  layout.reset(640, 480);
  const Eigen::Vector2f tool(320, 240);  // "v 0.283 m/s", "target" and "m1 sensor" all at the tool
  const PlacedLabel first = layout.place(tool, 66, 7);
  const PlacedLabel second = layout.place(tool, 36, 7);
  const PlacedLabel third = layout.place(tool, 54, 7);
  ASSERT_TRUE(first.placed && second.placed && third.placed);
  EXPECT_FALSE(first.moved);
  EXPECT_EQ(layout.placed(), 3u);
  EXPECT_EQ(layout.dropped(), 0u);
  expect_apart_and_inside(layout, 640, 480, {});
  // The first sits right of the anchor, touching it within a few pixels.
  EXPECT_GT(first.box.x, 320);
  EXPECT_LT(first.box.x, 330);
}

TEST(LabelLayout, BlockedPanelsAreNeverCovered) {
  LabelLayout layout;
  layout.reset(640, 480);
  const std::vector<LabelBox> panels = {{0, 0, 330, 60}, {444, 0, 196, 80}, {0, 400, 260, 80}};
  for (const LabelBox& p : panels) ASSERT_TRUE(layout.block(p));
  // Anchors inside the panels themselves: the labels must go elsewhere.
  for (int i = 0; i < 12; ++i) layout.place(Eigen::Vector2f(20.0f + 25.0f * i, 30.0f), 48, 7);
  EXPECT_GT(layout.placed(), 0u);
  expect_apart_and_inside(layout, 640, 480, panels);
}

TEST(LabelLayout, PastItsRoomOrCapALabelIsDroppedAndCountedNeverDrawnOver) {
  LabelLayout layout;
  layout.reset(120, 40);  // room for a handful of labels only
  for (int i = 0; i < 50; ++i) layout.place(Eigen::Vector2f(60, 20), 40, 7);
  EXPECT_EQ(layout.placed() + layout.dropped(), 50u);
  EXPECT_GT(layout.dropped(), 0u);
  expect_apart_and_inside(layout, 120, 40, {});

  LabelLayout big;
  big.reset(1920, 1080);
  for (std::size_t i = 0; i < kMaxLabels + 10; ++i) {
    big.place(Eigen::Vector2f(20.0f + 19.0f * static_cast<float>(i % 96), 20.0f + 90.0f * static_cast<float>(i / 96)),
              10, 7);
  }
  EXPECT_EQ(big.placed(), kMaxLabels);
  EXPECT_EQ(big.dropped(), 10u);
}

TEST(LabelLayout, NonFiniteOrFarAnchorsAreDropped) {
  LabelLayout layout;
  layout.reset(640, 480);
  EXPECT_FALSE(layout.place(Eigen::Vector2f(NAN, 10), 20, 7).placed);
  EXPECT_FALSE(layout.place(Eigen::Vector2f(1e9f, 10), 20, 7).placed);
  EXPECT_FALSE(layout.place(Eigen::Vector2f(10, 10), 0, 7).placed);
  EXPECT_EQ(layout.dropped(), 3u);
}

TEST(LabelLayout, RandomCrowdsNeverOverlapAndPlaceTheSameWayEveryTime) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> x(0, 640), y(0, 480);
  std::uniform_int_distribution<int> w(10, 90);
  struct Offer {
    Eigen::Vector2f anchor;
    int width;
  };
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Offer> offers;
    // Clustered, as labels at the tool and the joints are.
    const Eigen::Vector2f centre(x(rng), y(rng));
    for (int i = 0; i < 40; ++i)
      offers.push_back({centre + Eigen::Vector2f(x(rng) - 320, y(rng) - 240) * 0.1f, w(rng)});
    LabelLayout a, b;
    a.reset(640, 480);
    b.reset(640, 480);
    for (const Offer& o : offers) a.place(o.anchor, o.width, 7);
    for (const Offer& o : offers) b.place(o.anchor, o.width, 7);
    expect_apart_and_inside(a, 640, 480, {});
    ASSERT_EQ(a.placed(), b.placed());
    for (std::size_t i = 0; i < a.placed(); ++i) {
      EXPECT_EQ(a.label(i).x, b.label(i).x);
      EXPECT_EQ(a.label(i).y, b.label(i).y);
    }
    EXPECT_GE(a.placed(), 30u) << "a crowd of 40 small labels in a 640x480 frame mostly finds room";
  }
}

TEST(LabelLayout, DrawsTheTextInItsBoxAndALeaderLineWhenMoved) {
  std::vector<Rgb8> pixels(200 * 100, Rgb8{0, 0, 0});
  const ImageView<Rgb8> frame(pixels.data(), 200, 100, 200);
  LabelLayout layout;
  layout.reset(200, 100);
  TextStyle style;
  style.color = Rgb8{255, 255, 255};
  style.background = false;
  const Eigen::Vector2f anchor(100, 50);
  const PlacedLabel first = layout.draw(frame, anchor, "AAAA", style);
  const PlacedLabel second = layout.draw(frame, anchor, "BBBB", style);
  ASSERT_TRUE(first.placed && second.placed);
  auto lit_in = [&](const LabelBox& box) {
    int lit = 0;
    for (int yy = box.y; yy < box.y + box.height; ++yy) {
      for (int xx = box.x; xx < box.x + box.width; ++xx) lit += frame.at(xx, yy).r > 0 ? 1 : 0;
    }
    return lit;
  };
  EXPECT_GT(lit_in(first.box), 10);
  EXPECT_GT(lit_in(second.box), 10);
  if (second.moved) {
    // The leader line leaves the anchor: a lit pixel right next to it.
    int near_anchor = 0;
    for (int yy = 48; yy <= 52; ++yy) {
      for (int xx = 98; xx <= 102; ++xx) near_anchor += frame.at(xx, yy).r > 0 ? 1 : 0;
    }
    EXPECT_GT(near_anchor, 0);
  }
}

}  // namespace
}  // namespace arkin::render
