// Numerical IK: solves reachable targets inside its fixed budget, respects limits, deterministic.
#include "kinematics/ik_numerical.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "base/heap_guard.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "tests/kinematics/arm_forms.hpp"
#include "tests/kinematics/test_models.hpp"

namespace {

using namespace arkin;
using namespace arkin::kinematics;
using arkin::kinematics::testing::Random;
using arkin::kinematics::testing::shipped;

constexpr double kDegree = 3.141592653589793 / 180.0;

bool within(const RobotModel& m, const JointVector& q) {
  for (int i = 0; i < m.dof; ++i) {
    const DofLimits& l = m.dof_limits[static_cast<std::size_t>(i)];
    if (!(q[i] >= l.lower && q[i] <= l.upper)) return false;
  }
  return true;
}

TEST(NumericalIk, SolvesReachableTargetsFromMidLimitsWithinBudgetAndLimits) {
  for (const char* name : {"panda", "ur5", "seed_arm", "puma560"}) {
    const RobotModel m = shipped(name);
    IkWorkspace ws;
    KinData check;
    Random random(3);
    const NumericalIkOptions options;
    const int trials = 200;
    int solved = 0;
    for (int t = 0; t < trials; ++t) {
      const Pose3 target = tool_pose(m, check, random.within_limits(m));
      const IkResult r = solve_numerical(m, ws, target, m.mid_limits(), options);
      EXPECT_TRUE(within(m, r.q)) << name;
      EXPECT_LE(r.iterations, options.max_iterations);
      if (r.ok()) {
        ++solved;
        const Pose3 reached = tool_pose(m, check, r.q);
        EXPECT_LT(translation_distance(reached, target), 1e-5);
        EXPECT_LT(rotation_error_rad(reached.R, target.R), 1e-5);
      }
    }
    // Measured on 10,000 targets: UR5 99.89 %, PUMA 560 99.49 %, Panda 99.15 %, seed arm 99.43 %
    // (docs/BENCHMARKS.md).
    const int floor = std::string(name) == "ur5" ? 99 : 97;
    EXPECT_GE(solved, trials * floor / 100) << name;
  }
}

// General 6R arms: oblique twists (0.3 to 2.8 rad either way), no spherical wrist, no closed form, every joint limited
// to +-170 deg. A solution just across the 20 deg gap of a limit is reached only the long way round, and attempts
// that ran into the limit stalled there (86 % solved); an attempt that stalls with joints held at a limit now hands
// its steps to one from the same iterate with those joints at their other limit, the first steps from far off are
// damped more, and the position weight follows the arm's size (97.0 %). The restarts then began from the 32 of the
// first 1,024 restart points whose tool poses (computed at load) lie nearest the target, instead of in Halton order,
// and a stalled attempt stopped after 2-3 steps instead of 4-5. Measured on 20 such arms x 500 targets: 86.3 % ->
// 97.0 % -> 99.36 % (bench/kinematics/kinematics_bench); on these 5 x 200: 85.1 % -> 96.1 % -> 98.8 %.
TEST(NumericalIk, SolvesGeneralSixRArmsWithLimitedJoints) {
  Random arms(77);
  int solved = 0, total = 0;
  for (int arm = 0; arm < 5; ++arm) {
    const RobotModel m = arkin::kinematics::testing::from_toml(
        arkin::kinematics::testing::general_6r_toml(arms, "general_6r", 170.0 * kDegree), "general_6r.toml");
    ASSERT_EQ(m.closed_form, ClosedFormKind::kNone);
    IkWorkspace ws;
    KinData check;
    Random random(100 + static_cast<std::uint64_t>(arm));
    for (int t = 0; t < 200; ++t) {
      const Pose3 target = tool_pose(m, check, random.within_limits(m));
      const IkResult r = solve_numerical(m, ws, target, m.mid_limits());
      ASSERT_TRUE(within(m, r.q));
      ASSERT_LE(r.iterations, NumericalIkOptions{}.max_iterations);
      ASSERT_LE(r.attempts, NumericalIkOptions{}.max_attempts);
      solved += r.ok() ? 1 : 0;
      ++total;
    }
  }
  std::printf("[ measured ] general 6R arms, joints +-170 deg: %d of %d solved\n", solved, total);
  EXPECT_GE(solved, total * 980 / 1000);  // measured 988
}

// The seed table holds the tool pose of each of the first restart points (float), built when the model loads.
TEST(NumericalIk, SeedTableHoldsTheToolPosesOfTheFirstRestartPoints) {
  for (const char* name : {"panda", "ur5", "seed_arm"}) {
    const RobotModel m = shipped(name);
    ASSERT_NE(m.ik_seeds, nullptr) << name;
    ASSERT_EQ(m.ik_seeds->count, static_cast<int>(limits::kIkSeedTable));
    KinData check;
    for (int k : {0, 1, 17, static_cast<int>(limits::kIkSeedTable) - 1}) {
      const Pose3 T = tool_pose(m, check, restart_point(m, k + 1));
      const IkSeedTable::Entry& entry = m.ik_seeds->entries[static_cast<std::size_t>(k)];
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(entry.t[static_cast<std::size_t>(i)], T.t[i], 1e-6) << name;
      for (int i = 0; i < 9; ++i) EXPECT_NEAR(entry.R[static_cast<std::size_t>(i)], T.R(i / 3, i % 3), 1e-6) << name;
    }
  }
}

// The worst case of the general arms: a target out of reach spends the whole budget over bounded attempts, with the
// table's candidates and then the Halton points; without a table (a model built by hand) the restarts keep the Halton
// order and still solve reachable targets.
TEST(NumericalIk, GeneralArmWorstCaseIsBoundedWithAndWithoutSeedTable) {
  Random arms(77);
  RobotModel m = arkin::kinematics::testing::from_toml(
      arkin::kinematics::testing::general_6r_toml(arms, "general_6r", 170.0 * kDegree), "general_6r.toml");
  ASSERT_NE(m.ik_seeds, nullptr);
  IkWorkspace ws;
  const NumericalIkOptions options;
  for (int with_table = 1; with_table >= 0; --with_table) {
    if (with_table == 0) m.ik_seeds.reset();
    const IkResult far =
        solve_numerical(m, ws, Pose3::translation(Eigen::Vector3d(5.0, 0.0, 0.5)), m.mid_limits(), options);
    EXPECT_EQ(far.status, IkStatus::kNotConverged);
    EXPECT_EQ(far.iterations, options.max_iterations);
    EXPECT_GE(far.attempts, 20);
    EXPECT_LE(far.attempts, options.max_attempts);
    EXPECT_TRUE(within(m, far.q));
    KinData check;
    Random random(100);
    int solved = 0;
    for (int t = 0; t < 100; ++t) {
      const Pose3 target = tool_pose(m, check, random.within_limits(m));
      const IkResult r = solve_numerical(m, ws, target, m.mid_limits(), options);
      EXPECT_LE(r.iterations, options.max_iterations);
      EXPECT_TRUE(within(m, r.q));
      solved += r.ok() ? 1 : 0;
    }
    std::printf("[ measured ] general 6R arm %s the seed table: %d of 100 solved\n", with_table ? "with" : "without",
                solved);
    EXPECT_GE(solved, 88);  // measured 98 with the table, 97 without
  }
}

// UR5 joints span two full turns: a step across a limit is the same pose a turn back inside, so the
// solver wraps instead of stopping at the limit (which left attempts stuck a few mm from the target).
TEST(NumericalIk, FullTurnJointCrossesItsLimitByWrapping) {
  const RobotModel m = shipped("ur5");
  IkWorkspace ws;
  KinData check;
  JointVector seed(6);
  seed << 0.4, -1.2, 1.1, -0.8, 1.3, m.dof_limits[5].lower + 0.05;
  JointVector solution = seed;
  solution[5] = seed[5] - 0.3 + 2.0 * 3.141592653589793;  // = seed - 0.3 less one turn, beyond the lower limit
  const Pose3 target = tool_pose(m, check, solution);
  const IkResult r = solve_numerical(m, ws, target, seed);
  ASSERT_EQ(r.status, IkStatus::kOk);
  EXPECT_EQ(r.attempts, 1);  // found from the seed, not by a restart
  EXPECT_LE(r.iterations, 12);
  EXPECT_TRUE(within(m, r.q));
  EXPECT_NEAR(r.q[5], solution[5], 1e-4);
}

TEST(NumericalIk, SeedPastAFullTurnLimitIsWrappedNotClamped) {
  // A seed one turn beyond a full-turn joint's limit is the same pose as the seed a turn back: it starts there,
  // and a target at that seed is solved without a step.
  const RobotModel m = shipped("ur5");
  IkWorkspace ws;
  KinData check;
  JointVector inside(6);
  inside << 0.4, -1.2, 1.1, -0.8, 1.3, -5.0;
  const Pose3 target = tool_pose(m, check, inside);
  JointVector seed = inside;
  seed[5] += 2.0 * 2.0 * 3.141592653589793;  // -5 + 4 pi = 7.57 > 2 pi: outside the limits
  const IkResult r = solve_numerical(m, ws, target, seed);
  ASSERT_EQ(r.status, IkStatus::kOk);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_TRUE(within(m, r.q));
}

TEST(NumericalIk, BitIdenticalRunToRun) {
  const RobotModel m = shipped("panda");
  IkWorkspace ws1, ws2;
  KinData check;
  Random random(5);
  for (int t = 0; t < 30; ++t) {
    const Pose3 target = tool_pose(m, check, random.within_limits(m));
    const IkResult a = solve_numerical(m, ws1, target, m.mid_limits());
    const IkResult b = solve_numerical(m, ws2, target, m.mid_limits());
    // The bits, not the values: run to run the results must be identical.
    // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison)
    EXPECT_EQ(std::memcmp(a.q.data(), b.q.data(), sizeof(double) * 7), 0);
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.status, b.status);
  }
}

TEST(NumericalIk, UnreachableTargetRunsOutOfBudgetWithFiniteJointsInLimits) {
  const RobotModel m = shipped("panda");
  IkWorkspace ws;
  const NumericalIkOptions options;
  const IkResult r =
      solve_numerical(m, ws, Pose3::translation(Eigen::Vector3d(2.0, 0.0, 0.5)), m.mid_limits(), options);
  EXPECT_EQ(r.status, IkStatus::kNotConverged);
  EXPECT_TRUE(r.q.allFinite());
  EXPECT_TRUE(within(m, r.q));
  EXPECT_EQ(r.iterations, options.max_iterations);  // the whole budget, spread over many stalled restarts
  EXPECT_GE(r.attempts, 20);  // measured 29: each far-off attempt stops once its cost stops halving
  EXPECT_LE(r.attempts, options.max_attempts);
  EXPECT_GT(r.position_error_m, 1.0);
}

TEST(NumericalIk, NaNTargetOrSeedIsInvalid) {
  const RobotModel m = shipped("panda");
  IkWorkspace ws;
  Pose3 target = Pose3::translation(Eigen::Vector3d(0.4, 0.0, 0.5));
  target.t.x() = std::nan("");
  IkResult r = solve_numerical(m, ws, target, m.mid_limits());
  EXPECT_EQ(r.status, IkStatus::kInvalidTarget);
  EXPECT_TRUE(r.q.allFinite());
  JointVector seed = m.mid_limits();
  seed[3] = INFINITY;
  r = solve_numerical(m, ws, Pose3::translation(Eigen::Vector3d(0.4, 0.0, 0.5)), seed);
  EXPECT_EQ(r.status, IkStatus::kInvalidTarget);
  EXPECT_TRUE(r.q.allFinite());
}

TEST(NumericalIk, RestartScheduleIsFixedAndInsideTheLimits) {
  const RobotModel m = shipped("panda");
  for (int k = 1; k < 20; ++k) {
    const JointVector a = restart_point(m, k);
    EXPECT_TRUE(within(m, a));
    EXPECT_EQ(a, restart_point(m, k));
    EXPECT_NE(a, restart_point(m, k + 1));
  }
}

TEST(NumericalIk, SolveDoesNotAllocate) {
  ASSERT_TRUE(heap_guard::active());
  const RobotModel m = shipped("panda");
  IkWorkspace ws;
  KinData check;
  Random random(9);
  const Pose3 target = tool_pose(m, check, random.within_limits(m));
  int iterations = 0;
  {
    heap_guard::Scope guard;
    for (int i = 0; i < 5; ++i) iterations += solve_numerical(m, ws, target, m.mid_limits()).iterations;
    // Out of reach: every restart, the seed table ranked.
    iterations += solve_numerical(m, ws, Pose3::translation(Eigen::Vector3d(2.0, 0.0, 0.5)), m.mid_limits()).iterations;
    EXPECT_EQ(guard.allocations(), 0u);
  }
  EXPECT_GT(iterations, 0);
}

}  // namespace
