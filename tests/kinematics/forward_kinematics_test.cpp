// Forward kinematics, the geometric Jacobian and manipulability.
#include "kinematics/forward_kinematics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "base/heap_guard.hpp"
#include "kinematics/jacobian.hpp"
#include "kinematics/sin_cos.hpp"
#include "tests/kinematics/test_models.hpp"

namespace {

using namespace arkin;
using namespace arkin::kinematics;
using arkin::kinematics::testing::Random;
using arkin::kinematics::testing::shipped;

// Distance in units in the last place of `reference`.
double ulps(double value, double reference) {
  if (value == reference) return 0.0;
  return std::abs(value - reference) / std::abs(std::nextafter(reference, INFINITY) - reference);
}

TEST(SinCos, WithinOneUlpOfTheCLibraryOverTheJointRange) {
  Random random(3);
  double worst = 0.0;
  int differing = 0;
  const int n = 300000;
  for (int i = 0; i < n; ++i) {
    const double span = i % 3 == 0 ? 1e5 : (i % 3 == 1 ? 20.0 : 0.8);
    const double x = random.uniform(-span, span);
    const SinCos sc = sin_cos(x);
    const double e = std::max(ulps(sc.sin, std::sin(x)), ulps(sc.cos, std::cos(x)));
    worst = std::max(worst, e);
    differing += e > 0.0;
  }
  // Measured: at most 1 ulp from glibc, which itself rounds within 1 ulp; about 3 % of values differ.
  EXPECT_LE(worst, 1.0);
  EXPECT_LT(differing, n / 10);
}

TEST(SinCos, ExactAtZeroAndLibmBeyondTheReducedRange) {
  EXPECT_EQ(sin_cos(0.0).sin, 0.0);
  EXPECT_EQ(sin_cos(0.0).cos, 1.0);
  EXPECT_EQ(sin_cos(-1e-300).sin, -1e-300);
  for (double x : {2e5, -7.5e8, 1e300}) {
    EXPECT_EQ(sin_cos(x).sin, std::sin(x)) << x;
    EXPECT_EQ(sin_cos(x).cos, std::cos(x)) << x;
  }
  EXPECT_TRUE(std::isnan(sin_cos(std::nan("")).sin));
  EXPECT_TRUE(std::isnan(sin_cos(INFINITY).cos));
}

TEST(SinCos, WithinOneUlpAtEveryQuadrantBoundary) {
  // Reduction rounds x * 2/pi to the nearest quadrant: either side of a half-way point must stay accurate.
  double worst = 0.0;
  for (int k = -400; k <= 400; ++k) {
    double x = k * (M_PI / 4.0);
    for (int step = 0; step < 4; ++step) x = std::nextafter(x, -INFINITY);
    for (int step = 0; step < 9; ++step, x = std::nextafter(x, INFINITY)) {
      const SinCos sc = sin_cos(x);
      worst = std::max({worst, ulps(sc.sin, std::sin(x)), ulps(sc.cos, std::cos(x))});
    }
  }
  EXPECT_LE(worst, 1.0);
}

TEST(SinCos, APairGivesEachAngleTheBitsOfOneAlone) {
  // FK, IK and the dynamics take their angles in pairs: a joint's transform must not depend on its partner.
  Random random(4);
  const double odd_ones[] = {0.0, -0.0, 1e-300, 3e5, -7.5e8, INFINITY, std::nan("")};
  const auto same = [](double a, double b) {
    return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
  };
  for (int i = 0; i < 20000; ++i) {
    const double x0 = i % 50 == 0 ? odd_ones[i / 50 % 7] : random.uniform(-30.0, 30.0);
    const double x1 = i % 70 == 0 ? odd_ones[i / 70 % 7] : random.uniform(-30.0, 30.0);
    const SinCosPair pair = sin_cos_pair(x0, x1);
    const SinCos one0 = sin_cos(x0), one1 = sin_cos(x1);
    ASSERT_TRUE(same(pair[0].sin, one0.sin) && same(pair[0].cos, one0.cos)) << x0 << " with " << x1;
    ASSERT_TRUE(same(pair[1].sin, one1.sin) && same(pair[1].cos, one1.cos)) << x1 << " with " << x0;
  }
  SinCos each[5];
  const double angles[5] = {0.1, -2.0, 7.0, 1e6, 0.25};
  sin_cos_each(angles, 5, each);
  for (int k = 0; k < 5; ++k) {
    EXPECT_TRUE(same(each[k].sin, sin_cos(angles[k]).sin) && same(each[k].cos, sin_cos(angles[k]).cos)) << k;
  }
}

TEST(ArcTangent, WithinThreeUlpOfTheCLibraryInEveryQuadrant) {
  Random random(5);
  double worst = 0.0;
  const int n = 400000;
  for (int i = 0; i < n; ++i) {
    // Magnitudes from 1e-8 to 1e8 apart, both signs, and the octant boundaries (|x| = |y|, ratios near k / 16).
    double y = random.uniform(-1.0, 1.0) * std::pow(10.0, random.uniform(-8.0, 8.0));
    double x = random.uniform(-1.0, 1.0) * std::pow(10.0, random.uniform(-8.0, 8.0));
    if (i % 4 == 1) x = std::copysign(std::abs(y), x);
    if (i % 4 == 2) x = y * (1.0 + 2.0 * static_cast<double>(i % 17) / 16.0 + 1e-15 * random.uniform(-1.0, 1.0));
    const double a = arc_tangent(y, x), reference = std::atan2(y, x);
    worst = std::max(worst, ulps(a, reference));
  }
  // Measured: at most 2 ulp over 4e6 samples (a third differ from glibc, which rounds correctly almost always).
  EXPECT_LE(worst, 3.0);
}

TEST(ArcTangent, APairGivesEachAngleTheBitsOfOneAlone) {
  Random random(6);
  const double odd_ones[] = {0.0, -0.0, 1e-310, -1e300, INFINITY, -INFINITY, std::nan("")};
  const auto same = [](double a, double b) {
    return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
  };
  for (int i = 0; i < 40000; ++i) {
    double v[4];
    for (int k = 0; k < 4; ++k) v[k] = (i + k) % 37 == 0 ? odd_ones[(i / 37 + k) % 7] : random.uniform(-5.0, 5.0);
    const AnglePair pair = arc_tangent_pair(v[0], v[1], v[2], v[3]);
    ASSERT_TRUE(same(pair[0], arc_tangent(v[0], v[1]))) << v[0] << ", " << v[1];
    ASSERT_TRUE(same(pair[1], arc_tangent(v[2], v[3]))) << v[2] << ", " << v[3];
  }
}

TEST(ArcTangent, ZerosInfinitiesAndNanAreTheLibrarys) {
  const double cases[][2] = {{0.0, 1.0},           {-0.0, 1.0},   {0.0, -1.0},  {-0.0, -1.0},    {0.0, 0.0},
                             {-0.0, -0.0},         {1.0, 0.0},    {-1.0, -0.0}, {INFINITY, 1.0}, {1.0, -INFINITY},
                             {INFINITY, INFINITY}, {1e-310, 1.0}, {1.0, 1e300}, {1e308, -1e-308}};
  for (const auto& c : cases) {
    const double a = arc_tangent(c[0], c[1]), reference = std::atan2(c[0], c[1]);
    EXPECT_EQ(a, reference) << c[0] << ", " << c[1];
    EXPECT_EQ(std::signbit(a), std::signbit(reference)) << c[0] << ", " << c[1];
  }
  EXPECT_TRUE(std::isnan(arc_tangent(std::nan(""), 1.0)));
  EXPECT_TRUE(std::isnan(arc_tangent(1.0, std::nan(""))));
}

TEST(ForwardKinematics, SeedArmZeroPoseStandsStraightUp) {
  const RobotModel m = shipped("seed_arm");
  KinData data;
  ASSERT_TRUE(forward_kinematics(m, data, m.zero()).is_ok());
  EXPECT_NEAR((data.T_world_tool.t - Eigen::Vector3d(0, 0, 0.68)).norm(), 0.0, 1e-12);
  // Wrist centre P is the forearm tip: 0.05 + 0.10 + 0.25 + 0.22 above the flange.
  EXPECT_NEAR(body_pose(m, data, 3).t.z(), 0.62, 1e-12);
  EXPECT_NEAR(body_pose(m, data, 1).t.z(), 0.15, 1e-12);
}

TEST(ForwardKinematics, SeedArmShoulderQuarterTurnTipsTheArmForward) {
  const RobotModel m = shipped("seed_arm");
  KinData data;
  JointVector q = m.zero();
  q[1] = 3.141592653589793 / 2;  // +90 deg about y takes +z to +x
  ASSERT_TRUE(forward_kinematics(m, data, q).is_ok());
  EXPECT_NEAR((data.T_world_tool.t - Eigen::Vector3d(0.53, 0, 0.15)).norm(), 0.0, 1e-12);
}

TEST(ForwardKinematics, Ur5ZeroPoseMatchesTheDhTable) {
  const RobotModel m = shipped("ur5");
  KinData data;
  ASSERT_TRUE(forward_kinematics(m, data, m.zero()).is_ok());
  // At zero the UR5 lies along -x: x = a2 + a3, y = -(d4 + d6), z = d1 - d5.
  EXPECT_NEAR((data.T_world_tool.t - Eigen::Vector3d(-0.81725, -0.19145, -0.005491)).norm(), 0.0, 1e-12);
}

TEST(ForwardKinematics, WrongSizeOrNaNIsAStatus) {
  const RobotModel m = shipped("seed_arm");
  KinData data;
  EXPECT_EQ(forward_kinematics(m, data, JointVector::Zero(3)).code(), StatusCode::kInvalidArgument);
  JointVector q = m.zero();
  q[2] = std::nan("");
  EXPECT_EQ(forward_kinematics(m, data, q).code(), StatusCode::kInvalidArgument);
}

TEST(Jacobian, MatchesFiniteDifferencesOfForwardKinematics) {
  Random random(7);
  for (const char* name : {"seed_arm", "ur5", "puma560", "panda"}) {
    const RobotModel m = shipped(name);
    KinData data, probe;
    for (int trial = 0; trial < 20; ++trial) {
      const JointVector q = random.within_limits(m);
      ASSERT_TRUE(forward_kinematics(m, data, q).is_ok());
      tool_jacobian(m, data);
      const double h = 1e-6;
      for (int k = 0; k < m.dof; ++k) {
        JointVector qp = q, qm = q;
        qp[k] += h;
        qm[k] -= h;
        const Pose3 Tp = tool_pose(m, probe, qp);
        const Pose3 Tm = tool_pose(m, probe, qm);
        const Eigen::Vector3d v = (Tp.t - Tm.t) / (2 * h);
        const Eigen::AngleAxisd d(Eigen::Matrix3d(Tp.R * Tm.R.transpose()));
        const Eigen::Vector3d w = d.axis() * d.angle() / (2 * h);
        EXPECT_NEAR((data.J.col(k).head<3>() - v).norm(), 0.0, 1e-7) << name << " dof " << k;
        EXPECT_NEAR((data.J.col(k).tail<3>() - w).norm(), 0.0, 1e-7) << name << " dof " << k;
      }
    }
  }
}

TEST(Jacobian, ManipulabilityVanishesAtTheStretchedSingularity) {
  const RobotModel m = shipped("seed_arm");
  KinData data;
  ASSERT_TRUE(forward_kinematics(m, data, m.zero()).is_ok());
  tool_jacobian(m, data);
  EXPECT_NEAR(manipulability(m, data), 0.0, 1e-12);
  JointVector q(6);
  q << 0.3, 0.4, 1.0, 0.2, 0.8, -0.3;
  ASSERT_TRUE(forward_kinematics(m, data, q).is_ok());
  tool_jacobian(m, data);
  EXPECT_GT(manipulability(m, data), 1e-4);
}

TEST(ForwardKinematics, PerCallFunctionsDoNotAllocate) {
  ASSERT_TRUE(heap_guard::active());
  const RobotModel m = shipped("panda");
  KinData data;
  JointVector q = m.mid_limits();
  double sink = 0.0;
  {
    heap_guard::Scope guard;
    for (int i = 0; i < 10; ++i) {
      q[0] += 0.01;
      (void)forward_kinematics(m, data, q);
      tool_jacobian(m, data);
      sink += manipulability(m, data) + tool_pose(m, data, q).t.x();
    }
    EXPECT_EQ(guard.allocations(), 0u);
  }
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
