// The callgrind dump parser and the instruction-bound check: a broken bracket (zero count, missing dump,
// unbalanced toggles), an exceeded bound or ratio and an unbounded case each fail with the case, the measured
// value and the bound.
#include "tests/firmware_like/stage_work/work_bounds.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace arkin::stage_work {
namespace {

const char* kBounds = R"(
[[stage]]
name = "detect"
typical = "detect.typical"
max_ratio = 3.0

[[case]]
name = "detect.typical"
max_instructions = 1_000

[[case]]
name = "detect.marker_cap"
max_instructions = 5_000
)";

WorkBounds bounds() {
  BoundsLoad load = load_work_bounds_string(kBounds, "bounds.toml");
  EXPECT_TRUE(load.bounds.has_value()) << load.error;
  return load.bounds.value_or(WorkBounds{});
}

std::string dump_text(const std::string& trigger, long instructions) {
  return "# callgrind format\nversion: 1\ncreator: callgrind-3.19.0\npid: 7\ncmd: stage_work\npart: 1\n\n"
         "desc: I1 cache: \ndesc: Timerange: Basic block 0 - 106\ndesc: Trigger: " +
         trigger + "\n\npositions: line\nevents: Ir\nsummary: " + std::to_string(instructions) +
         "\n\nfl=(1) x.cpp\nfn=(1) f\n3 " + std::to_string(instructions) +
         "\n\ntotals: " + std::to_string(instructions) + "\n";
}

CallgrindDump dump(const std::string& name, long instructions) {
  return parse_callgrind_dump(dump_text("Client Request: " + name, instructions), name);
}

std::string all(const WorkCheck& c) {
  std::string s;
  for (const std::string& f : c.failures) s += f + "\n";
  return s;
}

TEST(CallgrindDump, ReadsTriggerAndTotals) {
  const CallgrindDump d = dump("detect.typical", 620);
  EXPECT_EQ(d.trigger, "detect.typical");
  EXPECT_FALSE(d.termination);
  EXPECT_EQ(d.instructions, 620);
  const CallgrindDump end = parse_callgrind_dump(dump_text("Program termination", 0), "out");
  EXPECT_TRUE(end.termination);
  EXPECT_EQ(end.instructions, 0);
  EXPECT_EQ(parse_callgrind_dump("not a dump\n", "x").instructions, -1);
}

TEST(CallgrindDump, ReadsAFolderInDumpOrderTerminationLast) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "arkin_stage_work_dump_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto write = [&](const std::string& name, const std::string& text) { std::ofstream(dir / name) << text; };
  write("callgrind.out", dump_text("Program termination", 0));
  write("callgrind.out.10", dump_text("Client Request: b", 20));
  write("callgrind.out.2", dump_text("Client Request: a", 10));
  write("other.txt", "ignored");
  std::string error;
  const std::vector<CallgrindDump> dumps = read_callgrind_dumps(dir.string(), "callgrind.out", &error);
  EXPECT_EQ(error, "");
  ASSERT_EQ(dumps.size(), 3U);
  EXPECT_EQ(dumps[0].trigger, "a");
  EXPECT_EQ(dumps[1].trigger, "b");
  EXPECT_TRUE(dumps[2].termination);
  write("callgrind.out.3", "garbage\n");
  EXPECT_TRUE(read_callgrind_dumps(dir.string(), "callgrind.out", &error).empty());
  EXPECT_NE(error.find("callgrind.out.3"), std::string::npos) << error;
  std::filesystem::remove_all(dir);
  error.clear();
  EXPECT_TRUE(read_callgrind_dumps(dir.string(), "callgrind.out", &error).empty());
  EXPECT_NE(error.find("cannot read folder"), std::string::npos) << error;
}

TEST(WorkBounds, WithinBoundsAndRatioPasses) {
  const WorkCheck c = check_work(bounds(), {dump("detect.typical", 800), dump("detect.marker_cap", 2000),
                                            parse_callgrind_dump(dump_text("Program termination", 0), "end")});
  EXPECT_TRUE(c.ok()) << all(c);
  ASSERT_EQ(c.rows.size(), 2U);
  EXPECT_TRUE(c.rows[0].typical);
  EXPECT_DOUBLE_EQ(c.rows[1].ratio, 2.5);
  const std::string table = markdown_table(c);
  EXPECT_NE(table.find("| detect.marker_cap | 2,000 | 5,000 | 2.50 | 2.50 | 3.0 |"), std::string::npos) << table;
}

TEST(WorkBounds, ExceededBoundNamesCaseMeasuredAndBound) {
  const WorkCheck c = check_work(bounds(), {dump("detect.typical", 1001), dump("detect.marker_cap", 2000)});
  ASSERT_EQ(c.failures.size(), 1U) << all(c);
  EXPECT_NE(c.failures[0].find("case detect.typical: measured 1,001 instructions > bound 1,000 (bounds.toml:"),
            std::string::npos)
      << c.failures[0];
}

TEST(WorkBounds, ExceededRatioToTypicalFails) {
  const WorkCheck c = check_work(bounds(), {dump("detect.typical", 500), dump("detect.marker_cap", 1600)});
  ASSERT_EQ(c.failures.size(), 1U) << all(c);
  EXPECT_NE(c.failures[0].find("case detect.marker_cap: measured 1,600 = 3.20 x typical detect.typical (500) > "
                               "max_ratio 3.00"),
            std::string::npos)
      << c.failures[0];
}

TEST(WorkBounds, BrokenBracketingFails) {
  // Collection never switched on: every case reads 0.
  WorkCheck c = check_work(bounds(), {dump("detect.typical", 0), dump("detect.marker_cap", 0)});
  ASSERT_EQ(c.failures.size(), 2U) << all(c);
  EXPECT_NE(c.failures[0].find("case detect.typical: measured 0 instructions, bound 1,000"), std::string::npos);
  // A dump request lost: the bounded case has no dump.
  c = check_work(bounds(), {dump("detect.typical", 800)});
  ASSERT_EQ(c.failures.size(), 1U) << all(c);
  EXPECT_NE(c.failures[0].find("case detect.marker_cap: no dump"), std::string::npos) << c.failures[0];
  // Collection left on after the last case.
  c = check_work(bounds(), {dump("detect.typical", 800), dump("detect.marker_cap", 900),
                            parse_callgrind_dump(dump_text("Program termination", 123), "end")});
  ASSERT_EQ(c.failures.size(), 1U) << all(c);
  EXPECT_NE(c.failures[0].find("program termination dump: 123 instructions"), std::string::npos);
  // The same case dumped twice (two brackets with one name).
  c = check_work(bounds(), {dump("detect.typical", 800), dump("detect.typical", 800), dump("detect.marker_cap", 9)});
  ASSERT_EQ(c.failures.size(), 1U) << all(c);
  EXPECT_NE(c.failures[0].find("dumped twice"), std::string::npos);
}

TEST(WorkBounds, UnboundedCaseFails) {
  const WorkCheck c =
      check_work(bounds(), {dump("detect.typical", 800), dump("detect.marker_cap", 900), dump("render.new", 5)});
  ASSERT_EQ(c.failures.size(), 1U) << all(c);
  EXPECT_NE(c.failures[0].find("case render.new: measured 5 instructions but has no [[case]] bound"),
            std::string::npos);
}

TEST(WorkBounds, BoundsFileErrorsNameFileLineAndKey) {
  BoundsLoad load = load_work_bounds_string(R"(
[[stage]]
name = "detect"
typical = "pose.typical"
max_ratio = 0.5
[[case]]
name = "render.typical"
max_instructions = 0
)",
                                            "bounds.toml");
  EXPECT_FALSE(load.bounds.has_value());
  EXPECT_NE(load.error.find("bounds.toml:4: stage"), std::string::npos) << load.error;       // typical
  EXPECT_NE(load.error.find("bounds.toml:5: stage"), std::string::npos) << load.error;       // max_ratio
  EXPECT_NE(load.error.find("max_instructions"), std::string::npos) << load.error;           // 0
  EXPECT_NE(load.error.find("\"render.typical\" is not"), std::string::npos) << load.error;  // no such stage
  EXPECT_NE(load.error.find("typical case \"pose.typical\" has no"), std::string::npos) << load.error;
}

}  // namespace
}  // namespace arkin::stage_work
