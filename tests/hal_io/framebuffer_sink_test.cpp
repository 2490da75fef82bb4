#include "hal/sink/framebuffer_sink.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

namespace {

std::vector<unsigned char> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct TestFrame {
  arkin::Rgb8 pixels[8 * 4];
  arkin::ImageView<const arkin::Rgb8> view() const { return {pixels, 8, 4}; }
  TestFrame() {
    for (int i = 0; i < 32; ++i) {
      pixels[i] = {static_cast<std::uint8_t>(i * 8), static_cast<std::uint8_t>(255 - i), 0x40};
    }
  }
};

TEST(FramebufferSink, Xrgb8888CentredFrame) {
  const std::string path = testing::TempDir() + "fb32.raw";
  std::remove(path.c_str());
  arkin::hal::FramebufferGeometry g;
  g.width = 10;
  g.height = 6;
  g.bits_per_pixel = 32;
  g.line_bytes = 40;
  auto opened = arkin::hal::FramebufferSink::open_file(path, g);
  ASSERT_TRUE(opened.sink) << opened.error;
  TestFrame frame;
  ASSERT_TRUE(opened.sink->write(frame.view(), 1).is_ok());
  opened.sink->close();
  const auto bytes = read_all(path);
  ASSERT_EQ(bytes.size(), 240u);
  // 8x4 frame centred in 10x6: pixel (0,0) lands at (1,1); XRGB little-endian = B, G, R, X.
  const unsigned char* p = bytes.data() + 1 * 40 + 1 * 4;
  EXPECT_EQ(p[0], 0x40);
  EXPECT_EQ(p[1], 255);
  EXPECT_EQ(p[2], 0);
  const unsigned char* last = bytes.data() + 4 * 40 + 8 * 4;  // frame (7,3) at (8,4)
  EXPECT_EQ(last[2], 31 * 8);
  EXPECT_EQ(last[1], 255 - 31);
  EXPECT_EQ(bytes[0], 0);  // border untouched
}

TEST(FramebufferSink, Rgb565AndShrinkToFit) {
  const std::string path = testing::TempDir() + "fb16.raw";
  std::remove(path.c_str());
  arkin::hal::FramebufferGeometry g;
  g.width = 4;
  g.height = 2;
  g.bits_per_pixel = 16;
  g.line_bytes = 8;
  g.red_offset = 11;
  g.green_offset = 5;
  g.blue_offset = 0;
  auto opened = arkin::hal::FramebufferSink::open_file(path, g);
  ASSERT_TRUE(opened.sink) << opened.error;
  TestFrame frame;
  ASSERT_TRUE(opened.sink->write(frame.view(), 1).is_ok());
  EXPECT_EQ(opened.sink->frames_written(), 1u);
  opened.sink->close();
  const auto bytes = read_all(path);
  ASSERT_EQ(bytes.size(), 16u);
  // Shrunk by 2: screen (1,1) shows frame (2,2) = index 18.
  std::uint16_t v = 0;
  std::memcpy(&v, bytes.data() + 1 * 8 + 1 * 2, 2);
  EXPECT_EQ(v >> 11, (18 * 8) >> 3);
  EXPECT_EQ((v >> 5) & 0x3F, (255 - 18) >> 2);
  EXPECT_EQ(v & 0x1F, 0x40 >> 3);
}

TEST(FramebufferSink, ClearErrors) {
  arkin::hal::FramebufferGeometry bad;
  bad.width = 10;
  bad.height = 10;
  bad.bits_per_pixel = 12;
  bad.line_bytes = 20;
  auto opened = arkin::hal::FramebufferSink::open_file(testing::TempDir() + "fbbad.raw", bad);
  EXPECT_FALSE(opened.sink);
  EXPECT_NE(opened.error.find("unsupported framebuffer geometry 10x10 at 12 bpp"), std::string::npos) << opened.error;
  auto not_fb = arkin::hal::FramebufferSink::open_device("/dev/null");
  EXPECT_FALSE(not_fb.sink);
  EXPECT_NE(not_fb.error.find("/dev/null: not a framebuffer device"), std::string::npos) << not_fb.error;
  auto missing = arkin::hal::FramebufferSink::open_device("/nonexistent/fb0");
  EXPECT_NE(missing.error.find("cannot open framebuffer"), std::string::npos);
}

}  // namespace
