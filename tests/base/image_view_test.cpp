#include "base/image_view.hpp"

#include <gtest/gtest.h>

#include "base/limits.hpp"

namespace {

TEST(ImageView, RowsHonourStrideAndSubViews) {
  arkin::Gray8 pixels[6 * 4] = {};
  arkin::ImageView<arkin::Gray8> view(pixels, 5, 4, 6);
  view.at(4, 3) = 200;
  EXPECT_EQ(pixels[3 * 6 + 4], 200);
  auto sub = view.sub(2, 1, 3, 3);
  EXPECT_EQ(sub.at(2, 2), 200);
  EXPECT_TRUE(view.contains(4, 3));
  EXPECT_FALSE(view.contains(5, 0));
  EXPECT_FALSE(view.contains(-1, 0));
  arkin::ImageView<const arkin::Gray8> read_only = view;
  EXPECT_EQ(read_only.at(4, 3), 200);
  EXPECT_TRUE(arkin::ImageView<arkin::Gray8>().empty());
}

TEST(StaticImage, ReshapeWithinCapacityOnly) {
  static arkin::StaticImage<arkin::Rgb8, 64, 48> image;
  EXPECT_TRUE(image.reshape(64, 48));
  EXPECT_EQ(image.view().width(), 64);
  EXPECT_FALSE(image.reshape(65, 48));
  EXPECT_TRUE(image.view().empty());
  EXPECT_FALSE(image.reshape(0, 10));
  EXPECT_TRUE(image.reshape(10, 10));
  image.view().at(9, 9) = {1, 2, 3};
  EXPECT_EQ(image.view().at(9, 9), (arkin::Rgb8{1, 2, 3}));
}

TEST(StaticImage, HoldsPortraitFramesOfTheSameCapacity) {
  static arkin::StaticImage<arkin::Gray8, 64, 48> image;
  EXPECT_TRUE(image.reshape(48, 64));
  EXPECT_EQ(image.view().height(), 64);
  image.view().at(47, 63) = 7;
  EXPECT_EQ(image.view().at(47, 63), 7);
  EXPECT_FALSE(image.reshape(49, 64));
  EXPECT_FALSE(image.reshape(48, 65));
  EXPECT_TRUE(arkin::limits::frame_fits(1080, 1920));
  EXPECT_TRUE(arkin::limits::frame_fits(1920, 1080));
  EXPECT_FALSE(arkin::limits::frame_fits(1921, 1080));
  EXPECT_FALSE(arkin::limits::frame_fits(1200, 1200));
  EXPECT_FALSE(arkin::limits::frame_fits(0, 100));
}

}  // namespace
