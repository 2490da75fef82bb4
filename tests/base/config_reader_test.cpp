#include <gtest/gtest.h>

#include "base/config/reader.hpp"

namespace {

using arkin::config::load_string;

arkin::config::Reader load(const char* text) {
  auto loaded = load_string(text, "scene.toml");
  EXPECT_TRUE(loaded.reader.has_value()) << loaded.error;
  return *loaded.reader;
}

TEST(ConfigReader, ReadsValidValues) {
  auto r = load(
      "[camera]\nfx = 600\nfy = 600.5\nname = \"front\"\nfps = 30\nmode = \"v4l2\"\nlive = true\n"
      "k = [0.1, -0.2, 0, 0, 0]\n");
  auto camera = r.table("camera");
  EXPECT_DOUBLE_EQ(camera.positive_number("fx"), 600.0);
  EXPECT_DOUBLE_EQ(camera.positive_number("fy"), 600.5);
  EXPECT_EQ(camera.string("name"), "front");
  EXPECT_EQ(camera.integer_in("fps", 1, 240), 30);
  EXPECT_EQ(camera.one_of("mode", {"synthetic", "v4l2", "file"}), "v4l2");
  EXPECT_TRUE(camera.boolean("live"));
  EXPECT_EQ(camera.numbers("k", 5).size(), 5u);
  EXPECT_DOUBLE_EQ(camera.number_or("cx", 320.0), 320.0);
  EXPECT_TRUE(r.ok()) << r.errors().text();
}

TEST(ConfigReader, WrongTypeNamesFileLineKeyAndValue) {
  auto r = load("# comment\n\n[camera]\nfy = 600\nfx = \"abc\"\n");
  (void)r.table("camera").positive_number("fx");
  ASSERT_EQ(r.errors().messages().size(), 1u);
  EXPECT_EQ(r.errors().messages()[0], "scene.toml:5: camera.fx: expected a positive number, got \"abc\"");
}

TEST(ConfigReader, NegativeZeroAndNonFinite) {
  auto r = load("a = -3\nb = 0\nc = nan\nd = inf\n");
  (void)r.positive_number("a");
  (void)r.positive_number("b");
  (void)r.number("c");
  (void)r.non_negative_number("d");
  const auto& m = r.errors().messages();
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(m[0], "scene.toml:1: a: expected a positive number, got -3");
  EXPECT_EQ(m[1], "scene.toml:2: b: expected a positive number, got 0");
  EXPECT_EQ(m[2], "scene.toml:3: c: expected a finite number, got nan");
  EXPECT_EQ(m[3], "scene.toml:4: d: expected a number >= 0, got inf");
}

TEST(ConfigReader, MissingKeyAndMissingTable) {
  auto r = load("[camera]\nfx = 1\n");
  (void)r.table("camera").positive_number("fy");
  (void)r.table("can").string("interface");
  const auto& m = r.errors().messages();
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0], "scene.toml:1: camera.fy: missing, expected a positive number");
  EXPECT_EQ(m[1], "scene.toml: can: missing, expected a table");
}

TEST(ConfigReader, RangesChoicesArraysAndUnknownKeys) {
  auto r = load("[can]\nnode = 200\nmode = \"fast\"\nk = [1, \"x\"]\nj = [1, 2]\nbitrat = 5\n");
  auto can = r.table("can");
  (void)can.integer_in("node", 1, 127);
  (void)can.one_of("mode", {"csp", "pp"});
  (void)can.numbers("k", 2);
  (void)can.numbers("j", 3);
  can.reject_unknown_keys({"node", "mode", "k", "j", "bitrate"});
  const auto& m = r.errors().messages();
  ASSERT_EQ(m.size(), 5u);
  EXPECT_EQ(m[0], "scene.toml:2: can.node: expected an integer in [1, 127], got 200");
  EXPECT_EQ(m[1], "scene.toml:3: can.mode: expected one of \"csp\" or \"pp\", got \"fast\"");
  EXPECT_EQ(m[2], "scene.toml:4: can.k: expected an array of 2 numbers, element 1 is \"x\"");
  EXPECT_EQ(m[3], "scene.toml:5: can.j: expected an array of 3 numbers, got 2");
  EXPECT_EQ(m[4],
            "scene.toml:6: can.bitrat: unknown key (expected one of \"node\", \"mode\", \"k\", \"j\" or \"bitrate\")");
}

TEST(ConfigReader, ArraysOfStrings) {
  auto r = load("a = [\"x\", \"y\"]\nb = [\"x\", 3]\nc = 4\n");
  EXPECT_EQ(r.strings("a"), (std::vector<std::string>{"x", "y"}));
  EXPECT_TRUE(r.strings("b").empty());
  EXPECT_TRUE(r.strings("c").empty());
  const auto& m = r.errors().messages();
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0], "scene.toml:2: b: expected an array of strings, element 1 is 3");
  EXPECT_EQ(m[1], "scene.toml:3: c: expected an array of strings, got 4");
}

TEST(ConfigReader, ArraysOfTablesCarryIndexInPath) {
  auto r = load("[[markers]]\nid = 0\n[[markers]]\nid = -1\n");
  auto markers = r.tables("markers");
  ASSERT_EQ(markers.size(), 2u);
  (void)markers[0].integer_in("id", 0, 586);
  (void)markers[1].integer_in("id", 0, 586);
  ASSERT_EQ(r.errors().messages().size(), 1u);
  EXPECT_EQ(r.errors().messages()[0], "scene.toml:4: markers[1].id: expected an integer in [0, 586], got -1");
}

TEST(ConfigReader, SyntaxErrorHasLineAndColumn) {
  auto loaded = load_string("[camera]\nfx = = 3\n", "scene.toml");
  EXPECT_FALSE(loaded.reader.has_value());
  EXPECT_EQ(loaded.error.rfind("scene.toml:2:", 0), 0u) << loaded.error;
}

TEST(ConfigReader, MissingFile) {
  auto loaded = arkin::config::load_file("/nonexistent/scene.toml");
  EXPECT_FALSE(loaded.reader.has_value());
  EXPECT_EQ(loaded.error, "/nonexistent/scene.toml: cannot open file");
}

}  // namespace
