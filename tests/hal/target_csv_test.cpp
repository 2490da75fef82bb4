#include "hal/stream/target_csv.hpp"

#include <gtest/gtest.h>

namespace {

using namespace arkin::hal;

TEST(TargetCsv, ReadsSimulateOutputIgnoringExtraColumns) {
  TargetTrajectory tr;
  const std::string e = parse_target_csv(
      "t,q1,q2,qd1,qd2,tau1,tau2\n0,0.1,0.2,0,0,1,1\n0.5,0.3,-0.2,0,0,1,1\n1.0,0.5,-0.6,0,0,2,2\n", "traj.csv", 2, tr);
  ASSERT_EQ(e, "");
  ASSERT_EQ(tr.t_s.size(), 3u);
  EXPECT_DOUBLE_EQ(tr.q[2][1], -0.6);
  JointArray q{};
  TrajectoryCursor cursor;
  sample_trajectory(tr, cursor, 0.25, q);
  EXPECT_DOUBLE_EQ(q[0], 0.2);
  EXPECT_DOUBLE_EQ(q[1], 0.0);
  sample_trajectory(tr, cursor, 0.75, q);
  EXPECT_DOUBLE_EQ(q[0], 0.4);
  sample_trajectory(tr, cursor, 7.0, q);  // clamped to the last row
  EXPECT_DOUBLE_EQ(q[1], -0.6);
  sample_trajectory(tr, cursor, -1.0, q);
  EXPECT_DOUBLE_EQ(q[0], 0.1);
}

TEST(TargetCsv, ErrorsNameFileLineAndProblem) {
  TargetTrajectory tr;
  EXPECT_EQ(parse_target_csv("time,q1\n0,1\n", "a.csv", 1, tr),
            "a.csv:1: expected a header row starting with t (t,q1,...), got 'time'");
  EXPECT_EQ(parse_target_csv("t,q1\n0,1\n", "a.csv", 2, tr), "a.csv:1: expected column 3 to be q2 (header t,q1..q2)");
  EXPECT_EQ(parse_target_csv("t,q1\n0,1\n0.1,abc\n", "a.csv", 1, tr),
            "a.csv:3: column 2 (q1): expected a finite number, got 'abc'");
  EXPECT_EQ(parse_target_csv("t,q1\n0,1\n0,2\n", "a.csv", 1, tr),
            "a.csv:3: column 1 (t): 0 after 0; time must increase from row to row");
  // Every column is checked, not only the q's the reader keeps (a NaN torque is a broken file too).
  EXPECT_EQ(parse_target_csv("t,q1,tau1\n0,1,inf\n", "a.csv", 1, tr),
            "a.csv:2: column 3 (tau1): expected a finite number, got 'inf'");
  EXPECT_EQ(parse_target_csv("t,q1\n0,1,2\n", "a.csv", 1, tr), "a.csv:2: expected 2 values (as the header), got 3");
  EXPECT_EQ(parse_target_csv("t,q1\n0,nan\n", "a.csv", 1, tr),
            "a.csv:2: column 2 (q1): expected a finite number, got 'nan'");
  EXPECT_EQ(parse_target_csv("t,q1\n", "a.csv", 1, tr), "a.csv: no data rows after the header");
  EXPECT_NE(load_target_csv("/nonexistent/x.csv", 1, tr).find("/nonexistent/x.csv: cannot open"), std::string::npos);
}

TEST(TrajectoryTable, PositionsOutsideTheLimitsAreRefusedOrClampedWhenAsked) {
  arkin::TrajectoryTable table;
  ASSERT_EQ(arkin::parse_trajectory_table("t,q1\n0,0.5\n# a comment\n0.1,2.5\r\n0.2,-3\n", "a.csv", table), "");
  std::size_t clamped = 0;
  EXPECT_EQ(arkin::check_positions(table, 1, -2.0, 2.0, false, clamped),
            "a.csv:4: column 2 (q1): 2.5 is outside the joint's limits [-2, 2] (--clamp to clamp)");
  EXPECT_EQ(clamped, 0u);
  EXPECT_EQ(arkin::check_positions(table, 1, -2.0, 2.0, true, clamped), "");
  EXPECT_EQ(clamped, 2u);
  EXPECT_EQ(table.at(1, 1), 2.0);
  EXPECT_EQ(table.at(2, 1), -2.0);
  EXPECT_EQ(table.at(0, 1), 0.5);
}

}  // namespace
