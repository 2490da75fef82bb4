// Closed-form IK: every branch reproduces its target, wrapping/limits/nearest choice, singularities,
// unreachable and invalid targets.
#include "kinematics/ik_closed_form.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "base/heap_guard.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "tests/kinematics/arm_forms.hpp"
#include "tests/kinematics/test_models.hpp"

namespace {

using namespace arkin;
using namespace arkin::kinematics;
using arkin::kinematics::testing::Random;
using arkin::kinematics::testing::seed_arm_with_skewed_wrist;
using arkin::kinematics::testing::seed_arm_with_wrist;
using arkin::kinematics::testing::shipped;
namespace forms = arkin::kinematics::testing;

constexpr double kPi = 3.141592653589793;

bool within_limits(const RobotModel& m, const JointVector& q) {
  for (int i = 0; i < m.dof; ++i) {
    const DofLimits& l = m.dof_limits[static_cast<std::size_t>(i)];
    if (!(q[i] >= l.lower && q[i] <= l.upper)) return false;
  }
  return true;
}

double joint_distance_mod_2pi(const JointVector& a, const JointVector& b) {
  double worst = 0.0;
  for (int i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(std::remainder(a[i] - b[i], 2 * kPi)));
  return worst;
}

// The shipped arms, and the seed arm with a ZYX wrist (the spherical-wrist solver's Tait-Bryan case, where the
// shipped ZYZ wrists are proper Euler) and with a skewed one (its Paden-Kahan path).
RobotModel closed_form_arm(const std::string& name) {
  if (name == "seed_arm_zyx") return seed_arm_with_wrist("ZYX");
  if (name == "seed_arm_skewed") return seed_arm_with_skewed_wrist();
  return shipped(name);
}

TEST(ClosedForm, EachKindOfWristIsDetected) {
  EXPECT_EQ(shipped("seed_arm").wrist.wrist_axes, WristAxes::kProperEuler);
  EXPECT_EQ(shipped("puma560").wrist.wrist_axes, WristAxes::kProperEuler);
  for (const char* name : {"seed_arm_zyx", "seed_arm_skewed"}) {
    const RobotModel m = closed_form_arm(name);
    EXPECT_EQ(m.closed_form, ClosedFormKind::kSphericalWrist) << name;
  }
  EXPECT_EQ(closed_form_arm("seed_arm_zyx").wrist.wrist_axes, WristAxes::kTaitBryan);
  EXPECT_EQ(closed_form_arm("seed_arm_skewed").wrist.wrist_axes, WristAxes::kSkewed);
  // Every Euler sequence of a spherical joint is one of the two orthogonal kinds.
  for (const char* euler : {"XYX", "XZX", "YXY", "YZY", "ZXZ", "XYZ", "XZY", "YXZ", "YZX", "ZXY"}) {
    const RobotModel m = seed_arm_with_wrist(euler);
    EXPECT_EQ(m.closed_form, ClosedFormKind::kSphericalWrist) << euler;
    EXPECT_EQ(m.wrist.wrist_axes, euler[0] == euler[2] ? WristAxes::kProperEuler : WristAxes::kTaitBryan) << euler;
  }
}

class ClosedFormAllBranches : public ::testing::TestWithParam<const char*> {};

TEST_P(ClosedFormAllBranches, EveryExactBranchReproducesItsTargetAndOneIsTheOriginal) {
  const RobotModel m = closed_form_arm(GetParam());
  ASSERT_NE(m.closed_form, ClosedFormKind::kNone);
  IkWorkspace ws;
  KinData check;
  Random random(11);
  int exact_branches = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const JointVector q = random.within_limits(m);
    const Pose3 target = tool_pose(m, check, q);
    std::uint8_t singular = 0;
    ASSERT_TRUE(closed_form_branches(m, ws, target, q, singular));
    EXPECT_EQ(ws.branches.size(), 8u);
    bool original_found = false;
    std::uint8_t labels_seen = 0;
    for (const IkBranch& b : ws.branches) {
      labels_seen = static_cast<std::uint8_t>(labels_seen | (1u << b.label));
      if (!b.exact) continue;
      ++exact_branches;
      const Pose3 reached = tool_pose(m, check, b.q);
      EXPECT_LT(translation_distance(reached, target), 1e-9) << branch_name(b.label);
      EXPECT_LT(rotation_error_rad(reached.R, target.R), 1e-9) << branch_name(b.label);
      original_found = original_found || joint_distance_mod_2pi(b.q, q) < 1e-7;
    }
    EXPECT_EQ(labels_seen, 0xFF);  // eight distinct labels
    EXPECT_TRUE(original_found) << "trial " << trial;
    // The solver picks the original when it is the previous solution.
    const IkResult r = solve_closed_form(m, ws, target, q);
    ASSERT_EQ(r.status, IkStatus::kOk);
    EXPECT_LT((r.q - q).cwiseAbs().maxCoeff(), 1e-7);
  }
  EXPECT_GT(exact_branches, 300 * 4);
}

INSTANTIATE_TEST_SUITE_P(Arms, ClosedFormAllBranches,
                         ::testing::Values("seed_arm", "puma560", "ur5", "seed_arm_zyx", "seed_arm_skewed"));

TEST(ClosedForm, WrapsByTwoPiIntoTheLimitsNearestThePrevious) {
  const RobotModel m = shipped("ur5");  // limits +-2 pi: two representatives of every angle
  IkWorkspace ws;
  KinData check;
  JointVector q(6);
  q << 0.5, -1.0, 1.2, -0.4, 0.8, 0.3;
  const Pose3 target = tool_pose(m, check, q);
  JointVector prev = q;
  prev[0] -= 2 * kPi;  // the same pose, other turn
  prev[5] -= 2 * kPi;
  const IkResult r = solve_closed_form(m, ws, target, prev);
  ASSERT_EQ(r.status, IkStatus::kOk);
  EXPECT_LT((r.q - prev).cwiseAbs().maxCoeff(), 1e-7);
  double wrapped = 7.0;
  EXPECT_FALSE(wrap_into_limits(wrapped, -0.5, 0.5, 0.0));  // 7 - 2 pi = 0.717 is outside too
  wrapped = 7.0;
  EXPECT_TRUE(wrap_into_limits(wrapped, -1.0, 1.0, 0.0));
  EXPECT_NEAR(wrapped, 7.0 - 2 * kPi, 1e-12);
}

// Against brute force over the turn count: negative angles, several turns, limits narrower than a turn.
TEST(ClosedForm, WrapPicksTheRepresentativeNearestThePreviousInsideTheLimits) {
  std::uint64_t state = 7;
  const auto uniform = [&state](double lo, double hi) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * static_cast<double>(state >> 11) * (1.0 / 9007199254740992.0);
  };
  int wrapped_count = 0, rejected = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const double q = uniform(-20.0, 20.0), near = uniform(-15.0, 15.0);
    const double lower = uniform(-12.0, 8.0), upper = lower + uniform(0.1, 9.0);
    double best = 0.0;
    bool found = false;
    for (int k = -10; k <= 10; ++k) {
      const double v = q + k * 2 * kPi;
      if (v < lower || v > upper) continue;
      if (!found || std::abs(v - near) < std::abs(best - near)) best = v;
      found = true;
    }
    double w = q;
    ASSERT_EQ(wrap_into_limits(w, lower, upper, near), found) << q << " in [" << lower << ", " << upper << "]";
    if (!found) {
      ++rejected;
      continue;
    }
    ++wrapped_count;
    EXPECT_NEAR(w, best, 1e-12) << q << " in [" << lower << ", " << upper << "] near " << near;
  }
  EXPECT_GT(wrapped_count, 10000);
  EXPECT_GT(rejected, 1000);
}

TEST(ClosedForm, WeightsDecideBetweenBranches) {
  const RobotModel m = shipped("seed_arm");
  IkWorkspace ws;
  KinData check;
  JointVector q(6);
  q << 0.2, 0.5, 0.9, 0.6, 0.7, -0.4;
  const Pose3 target = tool_pose(m, check, q);
  // The wrist-flipped twin of q: q4 + pi, -q5, q6 + pi (ZYZ). A previous solution between them whose
  // wrist is nearer the twin but whose q5 sign follows q: the weights pick.
  JointVector prev = q;
  prev[3] = q[3] + 2.2;
  prev[5] = q[5] + 2.2;
  JointVector wrist_heavy = JointVector::Ones(6), q5_heavy = JointVector::Ones(6);
  wrist_heavy[3] = wrist_heavy[5] = 100.0;
  q5_heavy[4] = 100.0;
  const IkResult a = solve_closed_form(m, ws, target, prev, wrist_heavy);
  const IkResult b = solve_closed_form(m, ws, target, prev, q5_heavy);
  ASSERT_EQ(a.status, IkStatus::kOk);
  ASSERT_EQ(b.status, IkStatus::kOk);
  EXPECT_NE(a.branch & 4, b.branch & 4);
  EXPECT_NEAR(b.q[4], q[4], 1e-7);
  EXPECT_NEAR(a.q[4], -q[4], 1e-7);
}

TEST(ClosedForm, BranchesOutsideTheLimitsAreFilteredAndAllOutsideIsAStatus) {
  BuiltModel built = load_model("models/seed_arm.toml");
  ASSERT_TRUE(built.model);
  RobotModel m = *built.model;
  IkWorkspace ws;
  KinData check;
  JointVector q(6);
  q << 0.2, 0.5, 0.9, 0.6, 0.7, -0.4;
  const Pose3 target = tool_pose(m, check, q);
  m.dof_limits[2] = {0.0, 2.5, 1, 1, 1};  // elbow only positive: the elbow- branches go
  IkResult r = solve_closed_form(m, ws, target, m.zero());
  ASSERT_EQ(r.status, IkStatus::kOk);
  EXPECT_GE(r.q[2], 0.0);
  for (const IkBranch& b : ws.branches) {
    if (b.within_limits) {
      EXPECT_GE(b.q[2], 0.0);
    }
  }
  m.dof_limits[2] = {1.5, 2.5, 1, 1, 1};  // no branch has the elbow there
  const JointVector prev = JointVector::Constant(6, 0.1);
  r = solve_closed_form(m, ws, target, prev);
  EXPECT_EQ(r.status, IkStatus::kAllOutsideLimits);
  EXPECT_EQ(r.branches_valid, 0);
  EXPECT_EQ(r.q, prev);
}

TEST(ClosedForm, UnreachableTargetGivesNearestReachablePoseFlagged) {
  for (const char* name : {"seed_arm", "ur5", "puma560"}) {
    const RobotModel m = shipped(name);
    IkWorkspace ws;
    KinData check;
    const Pose3 target = Pose3::translation(Eigen::Vector3d(3.0, 1.0, 0.5));
    const IkResult r = solve_closed_form(m, ws, target, m.zero());
    ASSERT_EQ(r.status, IkStatus::kOutOfReach) << name;
    EXPECT_TRUE(r.q.allFinite());
    EXPECT_GT(r.position_error_m, 1.0);
    // Nearest: the arm stretches towards the target, so it gets nearer than from its zero pose.
    const double from_zero = translation_distance(tool_pose(m, check, m.zero()), target);
    EXPECT_LT(r.position_error_m, from_zero) << name;
  }
}

// Far beyond the reach no branch reaches the pose: that is out_of_reach, with how far the returned q is from the
// target, never all_outside_limits (which says that the pose is reached, but only outside the limits).
TEST(ClosedForm, FarBeyondTheReachIsOutOfReachWithItsDistanceOnArmsWithLimits) {
  const RobotModel arms[] = {shipped("puma560"), forms::from_toml(forms::kr6_like_dh_toml(), "kr6_like.toml")};
  for (const RobotModel& m : arms) {
    IkWorkspace ws;
    KinData check;
    Random random(17);
    int out_of_reach = 0, all_outside = 0;
    for (int trial = 0; trial < 200; ++trial) {
      Eigen::Vector3d direction(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1));
      const double distance = random.uniform(2.5, 10.0);
      Pose3 target;
      target.R = forms::random_rotation(random);
      target.t = distance * direction.normalized();
      const JointVector seed = random.within_limits(m);
      const IkResult r = solve_closed_form(m, ws, target, seed);
      out_of_reach += r.status == IkStatus::kOutOfReach ? 1 : 0;
      all_outside += r.status == IkStatus::kAllOutsideLimits ? 1 : 0;
      // The error is that of the q returned, which is inside the limits, and at least the distance beyond the reach
      // (both arms reach less than 1.5 m from the base origin).
      for (int i = 0; i < m.dof; ++i) {
        ASSERT_GE(r.q[i], m.dof_limits[static_cast<std::size_t>(i)].lower) << m.name;
        ASSERT_LE(r.q[i], m.dof_limits[static_cast<std::size_t>(i)].upper) << m.name;
      }
      EXPECT_NEAR(r.position_error_m, translation_distance(tool_pose(m, check, r.q), target), 1e-12) << m.name;
      EXPECT_GT(r.position_error_m, distance - 1.5) << m.name;
    }
    std::printf("[ measured ] %s, 200 targets 2.5-10 m away: %d out_of_reach, %d all_outside_limits\n", m.name.c_str(),
                out_of_reach, all_outside);
    EXPECT_EQ(all_outside, 0) << m.name;
    EXPECT_EQ(out_of_reach, 200) << m.name;
  }
}

TEST(ClosedForm, NaNAndNonRotationTargetsAreInvalidAndKeepThePrevious) {
  const RobotModel m = shipped("puma560");
  IkWorkspace ws;
  const JointVector prev = JointVector::Constant(6, 0.2);
  Pose3 target = Pose3::translation(Eigen::Vector3d(0.5, 0.1, 0.2));
  target.t.y() = std::nan("");
  IkResult r = solve_closed_form(m, ws, target, prev);
  EXPECT_EQ(r.status, IkStatus::kInvalidTarget);
  EXPECT_EQ(r.q, prev);
  target = Pose3::translation(Eigen::Vector3d(0.5, 0.1, 0.2));
  target.R(0, 0) = 2.0;
  r = solve_closed_form(m, ws, target, prev);
  EXPECT_EQ(r.status, IkStatus::kInvalidTarget);
  EXPECT_TRUE(r.q.allFinite());
  r = solve_closed_form(m, ws, Pose3::translation(Eigen::Vector3d(0.5, 0.1, 0.2)), JointVector::Zero(2));
  EXPECT_EQ(r.status, IkStatus::kInvalidTarget);
  EXPECT_TRUE(r.q.allFinite());
  const RobotModel panda = shipped("panda");
  r = solve_closed_form(panda, ws, Pose3::identity(), panda.zero());
  EXPECT_EQ(r.status, IkStatus::kNoSolver);
}

TEST(ClosedForm, WristSingularityKeepsThePreviousSplit) {
  for (const char* name : {"seed_arm", "ur5"}) {
    const RobotModel m = shipped(name);
    IkWorkspace ws;
    KinData check;
    JointVector q(6);
    q << 0.3, -0.6, 0.9, 0.4, 0.0, 0.5;  // q5 = 0: axes 4 and 6 aligned, only q4 + q6 is determined
    const Pose3 target = tool_pose(m, check, q);
    // The spherical-wrist solver keeps q4, the UR solver q6 (its wrist 1 is part of the planar chain).
    const int kept = m.closed_form == ClosedFormKind::kUrType ? 5 : 3;
    JointVector prev = q;
    prev[kept] = 0.7;  // the previous split differs from q's
    const IkResult r = solve_closed_form(m, ws, target, prev);
    ASSERT_EQ(r.status, IkStatus::kOk) << name;
    EXPECT_TRUE(r.singularity & kSingularWrist) << name;
    EXPECT_NEAR(r.q[kept], 0.7, 1e-9) << name;
    EXPECT_LT(r.position_error_m, 1e-9) << name;
    EXPECT_LT(r.rotation_error_rad, 1e-9) << name;
  }
}

// Exactly at the wrist singularity, from many arm poses: the wrist angles come from rounding-level data there,
// and must not turn the tool by the square root of the rounding (1.5e-8 rad).
TEST(ClosedForm, WristSingularTargetsAreReachedToRoundingFromEveryArmPose) {
  for (const char* name : {"seed_arm", "puma560", "ur5", "seed_arm_zyx"}) {
    const RobotModel m = closed_form_arm(name);
    // Axes 4 and 6 align at q5 = 0, or at q5 = pi/2 for the ZYX wrist.
    const double singular_q5 = std::string(name) == "seed_arm_zyx" ? kPi / 2 : 0.0;
    IkWorkspace ws;
    KinData check;
    Random random(13);
    double worst_rotation = 0.0, worst_position = 0.0;
    for (int trial = 0; trial < 300; ++trial) {
      JointVector q = random.within_limits(m);
      q[4] = singular_q5;
      const IkResult r = solve_closed_form(m, ws, tool_pose(m, check, q), q);
      ASSERT_EQ(r.status, IkStatus::kOk) << name;
      worst_rotation = std::max(worst_rotation, r.rotation_error_rad);
      worst_position = std::max(worst_position, r.position_error_m);
    }
    EXPECT_LT(worst_rotation, 1e-12) << name;
    EXPECT_LT(worst_position, 1e-12) << name;
  }
}

// q5 within 1e-10 of 0 (a common home pose) on UR arms: axes 2, 3, 4 and 6 are parallel, and keeping the seed's q6
// can leave the wrist 1 axis where the upper arm and forearm cannot put it. Every such target is solved, whatever the
// seed, and the singularity is reported.
TEST(ClosedForm, UrWristSingularTargetsAreSolvedWhateverTheSeedsQ6) {
  for (const forms::UrDimensions& u : {forms::kUr5, forms::kUr10, forms::kUr3}) {
    const RobotModel m = forms::from_toml(forms::ur_dh_toml(u), u.name);
    ASSERT_EQ(m.closed_form, ClosedFormKind::kUrType);
    IkWorkspace ws;
    KinData check;
    Random random(19);
    int solved = 0, flagged = 0;
    double worst_position = 0.0, worst_rotation = 0.0;
    for (int trial = 0; trial < 500; ++trial) {
      JointVector q = random.within_limits(m);
      q[4] = random.uniform(-1e-10, 1e-10);
      const Pose3 target = tool_pose(m, check, q);
      JointVector seed = q;
      seed[5] = random.uniform(-kPi, kPi);
      const IkResult r = solve_closed_form(m, ws, target, seed);
      solved += r.ok() ? 1 : 0;
      flagged += (r.singularity & kSingularWrist) != 0 ? 1 : 0;
      const Pose3 reached = tool_pose(m, check, r.q);
      worst_position = std::max(worst_position, translation_distance(reached, target));
      worst_rotation = std::max(worst_rotation, rotation_error_rad(reached.R, target.R));
    }
    std::printf(
        "[ measured ] %s, |q5| < 1e-10, seed q6 random: %d of 500 solved, %d flagged wrist-singular, worst "
        "residual %.1e m %.1e rad\n",
        u.name, solved, flagged, worst_position, worst_rotation);
    EXPECT_EQ(solved, 500) << u.name;
    EXPECT_EQ(flagged, 500) << u.name;
    EXPECT_LT(worst_position, 1e-9) << u.name;
    EXPECT_LT(worst_rotation, 1e-9) << u.name;
  }
}

// At q5 = 0 a proper-Euler spherical wrist fixes only q4 + s6 q6: keeping the seed's q4 can put q6 outside its limits
// (the seed arm's last wrist DOF stops 5 deg short of a half turn either way); then the split nearest the seed's q4 and
// q6 that fits both limits is taken. Each seed here is the target's q with q4 moved so that keeping it would leave q6
// at pi (a previous solution whose wrist had turned otherwise).
TEST(ClosedForm, SphericalWristSingularTargetsAreSolvedInsideTheLimitsNearTheSeed) {
  const RobotModel arms[] = {shipped("seed_arm"), shipped("puma560"),
                             forms::from_toml(forms::kr6_like_dh_toml(), "kr6_like.toml"),
                             forms::from_toml(forms::irb120_like_dh_toml(), "irb120_like.toml")};
  for (const RobotModel& m : arms) {
    ASSERT_EQ(m.wrist.wrist_axes, WristAxes::kProperEuler) << m.name;
    IkWorkspace ws;
    KinData check;
    Random random(23);
    int tried = 0, solved = 0;
    double worst = 0.0;
    for (int trial = 0; trial < 2000; ++trial) {
      JointVector q = random.within_limits(m);
      q[4] = random.uniform(-1e-10, 1e-10);
      JointVector seed = q;
      seed[3] = q[3] + m.wrist.axis6_sign * (q[5] - kPi);
      const DofLimits& l4 = m.dof_limits[3];
      if (seed[3] < l4.lower || seed[3] > l4.upper) continue;
      ++tried;
      const Pose3 target = tool_pose(m, check, q);
      const IkResult r = solve_closed_form(m, ws, target, seed);
      if (!r.ok()) continue;
      EXPECT_TRUE(within_limits(m, r.q)) << m.name;
      // q itself is a solution inside the limits: the one returned is no farther from the seed.
      EXPECT_LE((r.q - seed).squaredNorm(), (q - seed).squaredNorm() + 1e-9) << m.name << " trial " << trial;
      EXPECT_TRUE(r.singularity & kSingularWrist) << m.name;
      ++solved;
      const Pose3 reached = tool_pose(m, check, r.q);
      worst = std::max({worst, translation_distance(reached, target), rotation_error_rad(reached.R, target.R)});
    }
    std::printf("[ measured ] %s, |q5| < 1e-10, seed q4 leaving q6 at pi: %d of %d solved, worst residual %.1e\n",
                m.name.c_str(), solved, tried, worst);
    EXPECT_GT(tried, 500) << m.name;
    EXPECT_EQ(solved, tried) << m.name;
    EXPECT_LT(worst, 1e-9) << m.name;
  }
}

TEST(ClosedForm, ShoulderSingularityKeepsThePreviousBaseAngle) {
  const RobotModel m = shipped("seed_arm");
  IkWorkspace ws;
  KinData check;
  // Wrist centre on the base axis: any q1 works; the previous one is kept.
  JointVector q(6);
  q << 0.0, 0.6, -1.2, 0.3, 0.9, 0.2;
  // shoulder 0.6, elbow -1.2 and the forearm (0.22) vs upper arm (0.25) are not symmetric: search q2 so P
  // is on the axis: x_P = 0.25 sin(q2) + 0.22 sin(q2 + q3) = 0.
  q[1] = std::atan2(0.22 * std::sin(1.2), 0.25 + 0.22 * std::cos(1.2));
  const Pose3 target = tool_pose(m, check, q);
  JointVector prev = q;
  prev[0] = 0.4;
  const IkResult r = solve_closed_form(m, ws, target, prev);
  ASSERT_EQ(r.status, IkStatus::kOk);
  EXPECT_TRUE(r.singularity & kSingularShoulder);
  EXPECT_NEAR(r.q[0], 0.4, 1e-9);
}

TEST(ClosedForm, DensePathNearTheWristSingularityNeverFlipsOrJumps) {
  for (const char* name : {"seed_arm", "puma560", "ur5", "seed_arm_zyx"}) {
    const RobotModel m = closed_form_arm(name);
    const double singular_q5 = std::string(name) == "seed_arm_zyx" ? kPi / 2 : 0.0;
    IkWorkspace ws;
    KinData check;
    JointVector a(6), b(6);
    a << 0.3, 0.6, -0.8, 0.5, 0.4, -0.2;
    b << 0.6, 0.5, -0.9, -0.3, 0.4, 0.4;  // the wrist centre stays on one side of axis 1
    a[4] = b[4] = singular_q5 + 0.4;
    JointVector prev = a;
    const int steps = 2000;
    std::uint8_t first_label = 0;
    double max_jump = 0.0;
    for (int k = 0; k <= steps; ++k) {
      const double s = static_cast<double>(k) / steps;
      JointVector q = a + s * (b - a);
      q[4] = singular_q5 + 0.4 - 0.399 * std::sin(kPi * s);  // q5 dips to 1e-3 rad from the singularity mid-path
      const Pose3 target = tool_pose(m, check, q);
      const IkResult r = solve_closed_form(m, ws, target, prev);
      ASSERT_EQ(r.status, IkStatus::kOk) << name << " step " << k;
      if (k == 0) first_label = r.branch;
      EXPECT_EQ(r.branch, first_label) << name << " step " << k;
      max_jump = std::max(max_jump, (r.q - prev).cwiseAbs().maxCoeff());
      EXPECT_LT((r.q - q).cwiseAbs().maxCoeff(), 1e-6) << name << " step " << k;
      prev = r.q;
    }
    // Nominal joint step is < 2e-3 rad; near the singularity q4 and q6 speed up (1/sin q5) but stay bounded.
    EXPECT_LT(max_jump, 0.05) << name;
  }
}

TEST(ClosedForm, SolveDoesNotAllocate) {
  ASSERT_TRUE(heap_guard::active());
  const RobotModel m = shipped("puma560");
  IkWorkspace ws;
  KinData check;
  JointVector q(6);
  q << 0.1, 0.2, -0.3, 0.4, 0.5, 0.6;
  const Pose3 target = tool_pose(m, check, q);
  int ok = 0;
  {
    heap_guard::Scope guard;
    for (int i = 0; i < 20; ++i) ok += solve_closed_form(m, ws, target, q).ok() ? 1 : 0;
    EXPECT_EQ(guard.allocations(), 0u);
  }
  EXPECT_EQ(ok, 20);
}

}  // namespace

// The same for a Tait-Bryan wrist (Rz Ry Rx, singular at q5 = +-pi/2, where only q4 -+ q6 is fixed): from seeds whose
// q4 is moved off the target's, the split returned lies inside the limits, is no farther from the seed than the
// target's own q, and reaches the target.
TEST(ClosedForm, TaitBryanWristSingularTargetsAreSolvedInsideTheLimitsNearTheSeed) {
  const RobotModel m = closed_form_arm("seed_arm_zyx");
  ASSERT_EQ(m.wrist.wrist_axes, WristAxes::kTaitBryan);
  IkWorkspace ws;
  KinData check;
  Random random(29);
  int tried = 0, solved = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    JointVector q = random.within_limits(m);
    q[4] = (trial % 2 == 0 ? 1.0 : -1.0) * kPi / 2 + random.uniform(-1e-10, 1e-10);
    if (q[4] < m.dof_limits[4].lower || q[4] > m.dof_limits[4].upper) continue;
    JointVector seed = q;
    seed[3] = q[3] + random.uniform(-1.5, 1.5);
    const DofLimits& l4 = m.dof_limits[3];
    if (seed[3] < l4.lower || seed[3] > l4.upper) continue;
    ++tried;
    const Pose3 target = tool_pose(m, check, q);
    const IkResult r = solve_closed_form(m, ws, target, seed);
    if (!r.ok()) continue;
    EXPECT_TRUE(within_limits(m, r.q));
    EXPECT_LE((r.q - seed).squaredNorm(), (q - seed).squaredNorm() + 1e-9) << "trial " << trial;
    EXPECT_TRUE(r.singularity & kSingularWrist);
    ++solved;
    const Pose3 reached = tool_pose(m, check, r.q);
    worst = std::max({worst, translation_distance(reached, target), rotation_error_rad(reached.R, target.R)});
  }
  std::printf("[ measured ] seed_arm_zyx, |q5| = pi/2 +- 1e-10, seed q4 moved: %d of %d solved, worst residual %.1e\n",
              solved, tried, worst);
  EXPECT_GT(tried, 300);
  EXPECT_EQ(solved, tried);
  EXPECT_LT(worst, 1e-9);
}
