#include "firmware_like/loop/latency_plot.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

namespace {

TEST(LatencyPlot, DrawsOneRowPerStageWithBudgetLine) {
  arkin::StageCounter detect{"detect", 1'000'000, {}, 0};
  arkin::StageCounter render{"render", 500'000, {}, 0};
  for (int i = 0; i < 500; ++i) {
    detect.record(400'000 + i * 100);
    render.record(200'000);
  }
  detect.record(3'000'000);
  const std::string path = testing::TempDir() + "latency_plot_test/latency.png";
  std::string error;
  ASSERT_TRUE(arkin::telemetry::write_latency_plot(path, {&detect, &render}, error)) << error;
  const cv::Mat image = cv::imread(path);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 900);
  EXPECT_EQ(image.rows, 40 + 2 * 110);
  // Red budget pixels and blue bar pixels exist in each row.
  for (int row = 0; row < 2; ++row) {
    int red = 0, blue = 0;
    for (int y = 15 + row * 110; y < 15 + (row + 1) * 110 - 25; ++y) {
      for (int x = 130; x < 880; ++x) {
        const cv::Vec3b& p = image.at<cv::Vec3b>(y, x);
        red += (p[2] > 180 && p[0] < 80) ? 1 : 0;
        blue += (p[0] > 180 && p[2] < 80) ? 1 : 0;
      }
    }
    EXPECT_GT(red, 20) << "row " << row;
    EXPECT_GT(blue, 20) << "row " << row;
  }
  EXPECT_FALSE(arkin::telemetry::write_latency_plot("/proc/nope/latency.png", {&detect}, error));
  EXPECT_EQ(error, "cannot create folder /proc/nope (the latency plot): No such file or directory");
}

}  // namespace
