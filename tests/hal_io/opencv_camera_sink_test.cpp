#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "hal/camera/opencv_camera.hpp"
#include "hal/sink/frame_sink.hpp"

namespace {

namespace fs = std::filesystem;
using arkin::StatusCode;

std::string fresh_dir(const char* name) {
  const fs::path dir = fs::path(testing::TempDir()) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

// A 64x48 BGR image whose colour encodes its index.
cv::Mat test_image(int index) {
  cv::Mat image(48, 64, CV_8UC3, cv::Scalar(10 * index, 100, 200));  // B, G, R
  image.at<cv::Vec3b>(5, 7) = cv::Vec3b(0, 0, 0);
  return image;
}

TEST(OpenCvCamera, ImageListInOrderThenEnd) {
  const std::string dir = fresh_dir("camera_list");
  std::vector<std::string> files;
  for (int i = 0; i < 3; ++i) {
    files.push_back(dir + "/f" + std::to_string(i) + ".png");
    ASSERT_TRUE(cv::imwrite(files.back(), test_image(i)));
  }
  arkin::hal::OpenCvCamera camera;
  const auto opened = camera.open_images(files);
  ASSERT_TRUE(opened.ok) << opened.error;
  EXPECT_EQ(opened.width, 64);
  static arkin::hal::CameraFrame frame;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(camera.read(frame).is_ok());
    EXPECT_EQ(frame.sequence, static_cast<std::uint64_t>(i + 1));
    const auto rgb = static_cast<const arkin::hal::CameraFrame&>(frame).rgb.view();
    EXPECT_EQ(rgb.at(0, 0), (arkin::Rgb8{200, 100, static_cast<std::uint8_t>(10 * i)}));
    EXPECT_EQ(rgb.at(7, 5), (arkin::Rgb8{0, 0, 0}));
    EXPECT_EQ(static_cast<const arkin::hal::CameraFrame&>(frame).gray.view().width(), 64);
    EXPECT_GT(frame.capture_ns, 0);
  }
  EXPECT_EQ(camera.read(frame).code(), StatusCode::kNotFound);
}

TEST(OpenCvCamera, PrintfPatternSequence) {
  const std::string dir = fresh_dir("camera_pattern");
  for (int i = 0; i < 4; ++i) {
    char name[64];
    std::snprintf(name, sizeof(name), "/img_%03d.png", i);
    ASSERT_TRUE(cv::imwrite(dir + name, test_image(i)));
  }
  arkin::hal::OpenCvCamera camera;
  const auto opened = camera.open(dir + "/img_%03d.png");
  ASSERT_TRUE(opened.ok) << opened.error;
  static arkin::hal::CameraFrame frame;
  int frames = 0;
  while (camera.read(frame).is_ok() && frames < 10) {
    ++frames;
  }
  EXPECT_EQ(frames, 4);
}

TEST(OpenCvCamera, ClearErrors) {
  arkin::hal::OpenCvCamera camera;
  auto missing = camera.open("/nonexistent/video.mp4");
  EXPECT_FALSE(missing.ok);
  EXPECT_EQ(missing.error, "/nonexistent/video.mp4: no such file");
  auto no_device = camera.open("/dev/video99");
  EXPECT_FALSE(no_device.ok);
  EXPECT_EQ(no_device.error, "/dev/video99: cannot open the V4L2 device");
  const std::string dir = fresh_dir("camera_big");
  // 1080p either way fits (a portrait 1080x1920 too); wider than 1920 does not.
  ASSERT_TRUE(cv::imwrite(dir + "/portrait.png", cv::Mat(1920, 1080, CV_8UC3, cv::Scalar(1, 2, 3))));
  EXPECT_TRUE(camera.open_images({dir + "/portrait.png"}).ok);
  ASSERT_TRUE(cv::imwrite(dir + "/big.png", cv::Mat(1200, 2000, CV_8UC3, cv::Scalar(1, 2, 3))));
  auto big = camera.open_images({dir + "/big.png"});
  EXPECT_FALSE(big.ok);
  EXPECT_EQ(big.error, dir + "/big.png: 2000x1200 exceeds the frame capacity 1920x1080 (either orientation)");
  EXPECT_EQ(camera.read(*std::make_unique<arkin::hal::CameraFrame>()).code(), StatusCode::kUnavailable);
}

TEST(FrameSinks, Mp4RoundTripThroughTheCamera) {
  const std::string dir = fresh_dir("sink_mp4");
  auto opened = arkin::hal::open_sink("mp4:" + dir + "/out/clip.mp4:25", 64, 48);
  ASSERT_TRUE(opened.sink) << opened.error;
  std::vector<arkin::Rgb8> pixels(64 * 48, arkin::Rgb8{0, 0, 0});
  for (int i = 1; i <= 12; ++i) {
    for (auto& p : pixels) {
      p = {static_cast<std::uint8_t>(20 * i), 128, 60};
    }
    ASSERT_TRUE(opened.sink->write({pixels.data(), 64, 48}, static_cast<std::uint64_t>(i)).is_ok());
  }
  EXPECT_FALSE(opened.sink->write({pixels.data(), 32, 48}, 13).is_ok());  // wrong size refused
  opened.sink->close();
  EXPECT_EQ(opened.sink->frames_written(), 12u);

  arkin::hal::OpenCvCamera camera;
  const auto video = camera.open(dir + "/out/clip.mp4");
  ASSERT_TRUE(video.ok) << video.error;
  EXPECT_EQ(video.width, 64);
  static arkin::hal::CameraFrame frame;
  int frames = 0;
  int last_red = 0;
  while (camera.read(frame).is_ok() && frames < 100) {
    ++frames;
    last_red = static_cast<const arkin::hal::CameraFrame&>(frame).rgb.view().at(32, 24).r;
  }
  EXPECT_EQ(frames, 12);
  EXPECT_NEAR(last_red, 240, 12);  // lossy codec: within a few levels
}

TEST(FrameSinks, PngEveryNthFrame) {
  const std::string dir = fresh_dir("sink_png");
  auto opened = arkin::hal::open_sink("png:" + dir + "/f_%03d.png:3", 8, 8);
  ASSERT_TRUE(opened.sink) << opened.error;
  std::vector<arkin::Rgb8> pixels(64, arkin::Rgb8{9, 8, 7});
  for (std::uint64_t i = 1; i <= 7; ++i) {
    ASSERT_TRUE(opened.sink->write({pixels.data(), 8, 8}, i).is_ok());
  }
  EXPECT_EQ(opened.sink->frames_written(), 3u);
  EXPECT_TRUE(fs::exists(dir + "/f_001.png"));
  EXPECT_TRUE(fs::exists(dir + "/f_004.png"));
  EXPECT_TRUE(fs::exists(dir + "/f_007.png"));
  EXPECT_FALSE(fs::exists(dir + "/f_002.png"));
  const cv::Mat back = cv::imread(dir + "/f_004.png");
  EXPECT_EQ(back.at<cv::Vec3b>(0, 0), cv::Vec3b(7, 8, 9));
}

TEST(FrameSinks, NoneAndClearErrors) {
  auto none = arkin::hal::open_sink("none", 8, 8);
  ASSERT_TRUE(none.sink);
  EXPECT_EQ(none.sink->describe(), "none");
  auto unknown = arkin::hal::open_sink("gif:x.gif", 8, 8);
  EXPECT_EQ(unknown.error, "sink \"gif:x.gif\": unknown kind \"gif\" (expected none, mp4, png, window, fb or hash)");
  auto bad_png = arkin::hal::open_sink("png:out/frame.png", 8, 8);
  EXPECT_NE(bad_png.error.find("expected png:PATTERN[:EVERY]"), std::string::npos);
  auto bad_fps = arkin::hal::open_sink("mp4:x.mp4:0", 8, 8);
  EXPECT_NE(bad_fps.error.find("expected mp4:PATH[:FPS]"), std::string::npos);
  unsetenv("DISPLAY");
  unsetenv("WAYLAND_DISPLAY");
  auto window = arkin::hal::open_sink("window", 8, 8);
  EXPECT_EQ(window.error, "sink \"window\": no display (DISPLAY is not set); use mp4:, png:, fb: or none");
  auto fb = arkin::hal::open_sink("fb:/dev/null", 8, 8);
  EXPECT_NE(fb.error.find("not a framebuffer device"), std::string::npos);
}

}  // namespace
