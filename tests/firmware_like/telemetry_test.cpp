#include "firmware_like/loop/telemetry.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

using arkin::telemetry::Section;

TEST(Telemetry, SummaryHasTheDocumentedFields) {
  arkin::StageCounter detect{"detect", 1'000'000, {}, 0};
  arkin::StageCounter render{"render", 1'000'000, {}, 0};
  for (int i = 1; i <= 1000; ++i) {
    detect.record(i * 1000);  // 1 us .. 1 ms
  }
  detect.record(2'000'000);  // one overrun
  render.record(500'000);
  arkin::telemetry::Summary summary;
  summary.frames = 1001;
  summary.deadline_misses = 1;
  summary.stages = {&detect, &render};
  summary.detection.integer("markers_seen", 2002);
  summary.detection.number("recall", 0.995);
  summary.can.text("state", "operational \"all\"");
  summary.config.raw("nodes", "[1, 2, 3]");
  const std::string json = arkin::telemetry::to_json(summary);
  EXPECT_NE(json.find("\"frames\": 1001,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"deadline_misses\": 1,"), std::string::npos);
  EXPECT_NE(json.find("\"allocations_after_freeze\": 0,"), std::string::npos);
  EXPECT_NE(json.find("\"detect\": {\"p50_us\": "), std::string::npos);
  EXPECT_NE(json.find("\"max_us\": 2000, "), std::string::npos) << json;
  EXPECT_NE(json.find("\"budget_us\": 1000, \"overruns\": 1, \"count\": 1001}"), std::string::npos) << json;
  EXPECT_NE(json.find("\"render\": {\"p50_us\": 500, \"p99_us\": 500, \"p999_us\": 500, \"max_us\": 500"),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("\"markers_seen\": 2002"), std::string::npos);
  EXPECT_NE(json.find("\"recall\": 0.995"), std::string::npos);
  EXPECT_NE(json.find("\"state\": \"operational \\\"all\\\"\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"nodes\": [1, 2, 3]"), std::string::npos);
  EXPECT_NE(json.find("\"ik\": {},"), std::string::npos);
}

TEST(Telemetry, NumbersAreValidJson) {
  EXPECT_EQ(Section::format_number(std::numeric_limits<double>::quiet_NaN()), "null");
  EXPECT_EQ(Section::format_number(std::numeric_limits<double>::infinity()), "null");
  EXPECT_EQ(Section::format_number(0.25), "0.25");
  EXPECT_EQ(Section::quote("a\nb\x01"), "\"a\\nb\\u0001\"");
}

TEST(Telemetry, WritesTheFileOrSaysWhy) {
  // The missing last folder is created; a deeper invented tree is refused.
  const std::string path = testing::TempDir() + "telemetry_test/summary.json";
  std::filesystem::remove_all(testing::TempDir() + "telemetry_test");
  arkin::telemetry::Summary summary;
  summary.frames = 3;
  std::string error;
  ASSERT_TRUE(arkin::telemetry::write_summary(path, summary, error)) << error;
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), arkin::telemetry::to_json(summary));
  EXPECT_FALSE(arkin::telemetry::write_summary(testing::TempDir() + "telemetry_test/a/b/summary.json", summary, error));
  EXPECT_EQ(error, "folder " + testing::TempDir() +
                       "telemetry_test/a does not exist (the telemetry summary; only the last folder of an output path "
                       "is created)");
  EXPECT_FALSE(std::filesystem::exists(testing::TempDir() + "telemetry_test/a"));
}

}  // namespace
