#include "hal/camera/camera_frame.hpp"

#include <gtest/gtest.h>

#include "base/heap_guard.hpp"

namespace {

TEST(CameraFrame, GrayIsBt601LumaWithoutHeap) {
  static arkin::hal::CameraFrame frame;
  ASSERT_TRUE(frame.rgb.reshape(4, 2));
  auto rgb = frame.rgb.view();
  rgb.at(0, 0) = {255, 255, 255};
  rgb.at(1, 0) = {255, 0, 0};
  rgb.at(2, 0) = {0, 255, 0};
  rgb.at(3, 0) = {0, 0, 255};
  rgb.at(0, 1) = {10, 20, 30};
  arkin::heap_guard::Scope guard;
  arkin::hal::update_gray(frame);
  EXPECT_EQ(guard.allocations(), 0u);
  auto gray = static_cast<const arkin::hal::CameraFrame&>(frame).gray.view();
  ASSERT_EQ(gray.width(), 4);
  ASSERT_EQ(gray.height(), 2);
  EXPECT_EQ(gray.at(0, 0), 255);
  EXPECT_EQ(gray.at(1, 0), 76);   // 0.299 * 255
  EXPECT_EQ(gray.at(2, 0), 150);  // 0.587 * 255
  EXPECT_EQ(gray.at(3, 0), 29);   // 0.114 * 255
  EXPECT_EQ(gray.at(0, 1), 18);   // 2.99 + 11.74 + 3.42
  EXPECT_EQ(gray.at(1, 1), 0);
}

}  // namespace
