// The V4L2 source's pixel conversions on hand-made buffers (no device needed).
#include "hal/camera/pixel_formats.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "base/heap_guard.hpp"

namespace {

using arkin::hal::CameraFrame;
using arkin::hal::PixelFormat;

TEST(PixelFormats, YuvToRgbBt601LimitedRange) {
  const arkin::Rgb8 black = arkin::hal::yuv_to_rgb(16, 128, 128);
  const arkin::Rgb8 white = arkin::hal::yuv_to_rgb(235, 128, 128);
  EXPECT_EQ(black, (arkin::Rgb8{0, 0, 0}));
  EXPECT_EQ(white, (arkin::Rgb8{255, 255, 255}));
  // BT.601 red (R'G'B' 255,0,0) is Y 81, Cb 90, Cr 240.
  const arkin::Rgb8 red = arkin::hal::yuv_to_rgb(81, 90, 240);
  EXPECT_GE(red.r, 253);
  EXPECT_LE(red.g, 2);
  EXPECT_LE(red.b, 2);
  // Out-of-gamut values clamp instead of wrapping.
  EXPECT_EQ(arkin::hal::yuv_to_rgb(255, 255, 255).r, 255);
  EXPECT_EQ(arkin::hal::yuv_to_rgb(0, 0, 0).b, 0);
}

TEST(PixelFormats, YuyvGivesLumaAsGrayAndSharedChromaWithoutHeap) {
  static CameraFrame frame;
  // 4 x 2, stride 12 (4 bytes of row padding): Y0 U Y1 V per pixel pair.
  const std::vector<std::uint8_t> buffer = {16,  128, 235, 128, 81,  90,  81,  240, 0xEE, 0xEE, 0xEE, 0xEE,  //
                                            100, 128, 101, 128, 102, 128, 103, 128, 0xEE, 0xEE, 0xEE, 0xEE};
  arkin::heap_guard::Scope guard;
  const arkin::Status s =
      arkin::hal::convert_to_frame(PixelFormat::kYuyv, buffer.data(), buffer.size(), 4, 2, 12, frame);
  EXPECT_EQ(guard.allocations(), 0u);
  ASSERT_TRUE(s.is_ok()) << s.message();
  const auto gray = static_cast<const CameraFrame&>(frame).gray.view();
  const auto rgb = static_cast<const CameraFrame&>(frame).rgb.view();
  ASSERT_EQ(gray.width(), 4);
  ASSERT_EQ(rgb.height(), 2);
  EXPECT_EQ(gray.at(0, 0), 16);
  EXPECT_EQ(gray.at(1, 0), 235);
  EXPECT_EQ(gray.at(2, 0), 81);
  EXPECT_EQ(gray.at(3, 1), 103);
  EXPECT_EQ(rgb.at(0, 0), (arkin::Rgb8{0, 0, 0}));
  EXPECT_EQ(rgb.at(1, 0), (arkin::Rgb8{255, 255, 255}));
  EXPECT_EQ(rgb.at(2, 0), arkin::hal::yuv_to_rgb(81, 90, 240));
  EXPECT_EQ(rgb.at(3, 0), arkin::hal::yuv_to_rgb(81, 90, 240));
  EXPECT_EQ(rgb.at(0, 1), arkin::hal::yuv_to_rgb(100, 128, 128));
}

TEST(PixelFormats, GreyIsCopiedIntoBothImages) {
  static CameraFrame frame;
  const std::vector<std::uint8_t> buffer = {1, 2, 3, 0, 4, 5, 6, 0};  // 3 x 2, stride 4
  ASSERT_TRUE(arkin::hal::convert_to_frame(PixelFormat::kGrey, buffer.data(), buffer.size(), 3, 2, 4, frame).is_ok());
  const auto gray = static_cast<const CameraFrame&>(frame).gray.view();
  const auto rgb = static_cast<const CameraFrame&>(frame).rgb.view();
  EXPECT_EQ(gray.at(2, 0), 3);
  EXPECT_EQ(gray.at(0, 1), 4);
  EXPECT_EQ(rgb.at(2, 1), (arkin::Rgb8{6, 6, 6}));
}

TEST(PixelFormats, BadBuffersAreRefusedAndTheFrameKept) {
  static CameraFrame frame;
  const std::vector<std::uint8_t> ok = {9, 9, 9, 9};
  ASSERT_TRUE(arkin::hal::convert_to_frame(PixelFormat::kGrey, ok.data(), ok.size(), 2, 2, 2, frame).is_ok());
  const std::vector<std::uint8_t> buffer(16, 0);
  using arkin::StatusCode;
  // Odd YUYV width, short stride, short buffer, empty, larger than the frame capacity.
  EXPECT_EQ(arkin::hal::convert_to_frame(PixelFormat::kYuyv, buffer.data(), buffer.size(), 3, 1, 6, frame).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(arkin::hal::convert_to_frame(PixelFormat::kYuyv, buffer.data(), buffer.size(), 4, 1, 6, frame).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(arkin::hal::convert_to_frame(PixelFormat::kGrey, buffer.data(), buffer.size(), 4, 5, 4, frame).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(arkin::hal::convert_to_frame(PixelFormat::kGrey, nullptr, 0, 4, 1, 4, frame).code(),
            StatusCode::kInvalidArgument);
  const std::vector<std::uint8_t> wide(4000, 0);
  EXPECT_EQ(arkin::hal::convert_to_frame(PixelFormat::kGrey, wide.data(), wide.size(), 4000, 1, 4000, frame).code(),
            StatusCode::kCapacityExceeded);
  const auto gray = static_cast<const CameraFrame&>(frame).gray.view();
  EXPECT_EQ(gray.width(), 2);
  EXPECT_EQ(gray.at(1, 1), 9);
}

}  // namespace
