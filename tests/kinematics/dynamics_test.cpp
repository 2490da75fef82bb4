// Dynamics: RNEA / CRBA / ABA consistency, energy conservation, pendulum period, joint reactions.
#include "kinematics/dynamics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <string>

#include "base/heap_guard.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/integrators.hpp"
#include "kinematics/spatial.hpp"
#include "tests/kinematics/test_models.hpp"

namespace {

using namespace arkin;
using namespace arkin::kinematics;
using arkin::kinematics::testing::Random;
using arkin::kinematics::testing::shipped;

constexpr double kPi = 3.141592653589793;

RobotModel undamped(const char* name) {
  RobotModel m = shipped(name);
  m.damping.fill(0.0);
  return m;
}

JointVector random_vector(Random& random, int n, double span) {
  JointVector v(n);
  for (int i = 0; i < n; ++i) v[i] = random.uniform(-span, span);
  return v;
}

// A random state: q within the limits, |qd| <= 2, |qdd| <= 5 (drawn in that order).
struct State {
  JointVector q, qd, qdd;
};
State random_state(Random& random, const RobotModel& m) {
  State x;
  x.q = random.within_limits(m);
  x.qd = random_vector(random, m.dof, 2.0);
  x.qdd = random_vector(random, m.dof, 5.0);
  return x;
}

// ---- The written-out spatial algebra against 6 x 6 matrices. ----
using Matrix6 = Eigen::Matrix<double, 6, 6>;

Pose3 random_pose(Random& random) {
  const Eigen::Vector3d axis = Eigen::Vector3d(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1));
  Pose3 T;
  T.R = Eigen::AngleAxisd(random.uniform(-3, 3), axis.normalized()).toRotationMatrix();
  T.t = Eigen::Vector3d(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1));
  return T;
}
Eigen::Matrix3d random_symmetric(Random& random) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 9; ++i) m(i) = random.uniform(-2, 2);
  return m + m.transpose();
}
// Motion transform from parent to child coordinates: blockdiag(R^T, R^T) [1 0; -[t]x 1].
Matrix6 motion_transform(const Pose3& T) {
  Matrix6 X = Matrix6::Zero();
  X.topLeftCorner<3, 3>() = T.R.transpose();
  X.bottomRightCorner<3, 3>() = T.R.transpose();
  X.bottomLeftCorner<3, 3>() = -T.R.transpose() * spatial::skew(T.t);
  return X;
}
Matrix6 full(const ArticulatedInertia& I) {
  Matrix6 m;
  m << I.A, I.B, I.B.transpose(), I.C;
  return m;
}
// The same bits where the compiler fuses no multiply-adds (the x86-64 baseline); where it does (aarch64) it may fuse
// the lane form and the one-vector form differently, so there they agree to rounding.
bool same_result(double a, double b) {
#ifdef __FP_FAST_FMA
  return std::abs(a - b) <= 1e-14 * (1.0 + std::abs(b));
#else
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
#endif
}

TEST(Spatial, MotionPairsComputeLaneByLaneWhatOneVectorDoes) {
  Random random(8);
  for (int trial = 0; trial < 200; ++trial) {
    const Pose3 T = random_pose(random);
    RigidInertia body;
    body.mass = random.uniform(0.1, 5);
    body.h = Eigen::Vector3d(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1));
    body.I = random_symmetric(random);
    const Vector6 v = random_vector(random, 6, 3), a = random_vector(random, 6, 3);
    spatial::MotionPair pair;
    for (int k = 0; k < 6; ++k) pair.e[k] = Lanes{v[k], a[k]};
    const spatial::MotionPair moved = spatial::motion_to_child(T, pair);
    const spatial::MotionPair momenta = spatial::inertia_times(body, pair);
    const Vector6 v_moved = spatial::motion_to_child(T, v), a_moved = spatial::motion_to_child(T, a);
    const Vector6 v_momentum = spatial::inertia_times(body, v), a_momentum = spatial::inertia_times(body, a);
    for (int k = 0; k < 6; ++k) {
      ASSERT_TRUE(same_result(moved.e[k][0], v_moved[k]) && same_result(moved.e[k][1], a_moved[k])) << k;
      ASSERT_TRUE(same_result(momenta.e[k][0], v_momentum[k]) && same_result(momenta.e[k][1], a_momentum[k])) << k;
    }
    EXPECT_LT((v_moved - motion_transform(T) * v).cwiseAbs().maxCoeff(), 1e-12);
  }
}

ArticulatedInertia random_articulated(Random& random) {
  ArticulatedInertia I;
  I.A = random_symmetric(random);
  I.C = random_symmetric(random);
  for (int i = 0; i < 9; ++i) I.B(i) = random.uniform(-2, 2);
  return I;
}

TEST(Spatial, ArticulatedInertiaAlgebraMatchesTheSixBySixProducts) {
  Random random(9);
  for (int trial = 0; trial < 200; ++trial) {
    const Pose3 T = random_pose(random);
    ArticulatedInertia child = random_articulated(random);
    ArticulatedInertia parent = random_articulated(random);
    const Matrix6 X = motion_transform(T);
    const Matrix6 expected_parent = full(parent) + X.transpose() * full(child) * X;
    spatial::TurnedArticulated turned;
    spatial::turn(T.R, child, turned);
    spatial::add_moved_to_parent(T.t, turned, parent);
    EXPECT_LT((full(parent) - expected_parent).cwiseAbs().maxCoeff(), 1e-12);

    // The projection Ia - s U U^T keeps A and C exactly symmetric.
    const Vector6 U = random_vector(random, 6, 2);
    const double s = random.uniform(0.1, 2);
    const Matrix6 expected_projected = full(child) - s * U * U.transpose();
    spatial::subtract_outer(child, U, s);
    EXPECT_LT((full(child) - expected_projected).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(child.A, child.A.transpose());
    EXPECT_EQ(child.C, child.C.transpose());

    // A velocity product about or along z has no z components; Ia times it skips those columns.
    Vector6 x = random_vector(random, 6, 2);
    x[2] = x[5] = 0.0;
    EXPECT_LT((spatial::articulated_times_xy(child, x) - full(child) * x).cwiseAbs().maxCoeff(), 1e-12);
  }
}

Eigen::Matrix3d matrix_of(const std::array<int, 3>& column, const std::array<double, 3>& sign) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < 3; ++i) R(static_cast<Eigen::Index>(i), column[i]) = sign[i];
  return R;
}

// A rotation that permutes the axes and flips signs, drawn from the 24 there are.
SignedPermutation random_signed_permutation(Random& random) {
  const std::array<std::array<int, 3>, 6> orders{{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  const std::array<int, 3> column = orders[static_cast<std::size_t>(random.uniform(0, 5.999))];
  std::array<double, 3> sign{};
  for (double& s : sign) s = random.uniform(-1, 1) < 0 ? -1.0 : 1.0;
  if (matrix_of(column, sign).determinant() < 0) sign[2] = -sign[2];
  return make_signed_permutation(column, sign);
}

TEST(Spatial, PermutedAxisFrameTurnMatchesTheSixBySixProducts) {
  Random random(11);
  for (int trial = 0; trial < 200; ++trial) {
    const SignedPermutation P = random_signed_permutation(random);
    const double q = random.uniform(-4, 4);
    Pose3 T;
    ASSERT_EQ(matrix_of(P.column, P.sign).determinant(), 1.0);
    T.R = matrix_of(P.column, P.sign) * Eigen::AngleAxisd(q, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.t = Eigen::Vector3d(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1));
    ArticulatedInertia child = random_articulated(random);
    ArticulatedInertia parent = random_articulated(random);
    const Matrix6 X = motion_transform(T);
    const Matrix6 expected_parent = full(parent) + X.transpose() * full(child) * X;
    spatial::TurnedArticulated turned;
    spatial::turn(P, SinCos{std::sin(q), std::cos(q)}, child, turned);
    spatial::add_moved_to_parent(T.t, turned, parent);
    EXPECT_LT((full(parent) - expected_parent).cwiseAbs().maxCoeff(), 1e-12) << trial;
  }
}

class DynamicsModels : public ::testing::TestWithParam<const char*> {};

TEST_P(DynamicsModels, AbaThroughPermutedAxisFramesMatchesTheGeneralTurn) {
  const RobotModel m = arkin::kinematics::testing::test_model(GetParam());
  RobotModel general = m;
  int permuted = 0;
  for (Segment& s : general.segments) {
    permuted += s.axis_origin_permutation ? 1 : 0;
    s.axis_origin_permutation.reset();
  }
  // The shipped DH and URDF arms turn their axis frames by quarter turns only; the test trees have oblique axes,
  // so both turns are exercised.
  const std::string name = GetParam();
  if (name == "mixed_joints" || name == "branching_tree") {
    EXPECT_LT(permuted, static_cast<int>(m.segments.size())) << name;
  } else {
    EXPECT_EQ(permuted, static_cast<int>(m.segments.size())) << name;
  }
  KinData data;
  KinData general_data;
  Random random(43);
  for (int trial = 0; trial < 50; ++trial) {
    const auto [q, qd, tau] = random_state(random, m);
    ASSERT_TRUE(aba(m, data, q, qd, tau).is_ok());
    ASSERT_TRUE(aba(general, general_data, q, qd, tau).is_ok());
    EXPECT_LT((data.qdd - general_data.qdd).cwiseAbs().maxCoeff(), 1e-11 * (1.0 + data.qdd.cwiseAbs().maxCoeff()))
        << GetParam();
  }
}

TEST_P(DynamicsModels, AbaInvertsRnea) {
  const RobotModel m = arkin::kinematics::testing::test_model(GetParam());
  KinData data;
  Random random(31);
  for (int trial = 0; trial < 100; ++trial) {
    const auto [q, qd, qdd] = random_state(random, m);
    ASSERT_TRUE(rnea(m, data, q, qd, qdd).is_ok());
    const JointVector tau = data.tau;
    ASSERT_TRUE(aba(m, data, q, qd, tau).is_ok());
    EXPECT_LT((data.qdd - qdd).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + qdd.cwiseAbs().maxCoeff())) << GetParam();
  }
}

TEST_P(DynamicsModels, CrbaIsSymmetricPositiveDefiniteAndMatchesRneaColumns) {
  const RobotModel m = arkin::kinematics::testing::test_model(GetParam());
  KinData data;
  Random random(37);
  for (int trial = 0; trial < 30; ++trial) {
    const JointVector q = random.within_limits(m);
    ASSERT_TRUE(crba(m, data, q).is_ok());
    const JointMatrix M = data.M;
    EXPECT_LT((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(Eigen::LLT<JointMatrix>(M).info(), Eigen::Success);
    ASSERT_TRUE(rnea(m, data, q, m.zero(), m.zero()).is_ok());
    const JointVector gravity = data.tau;
    for (int j = 0; j < m.dof; ++j) {
      JointVector e = m.zero();
      e[j] = 1.0;
      ASSERT_TRUE(rnea(m, data, q, m.zero(), e).is_ok());
      EXPECT_LT((data.tau - gravity - M.col(j)).cwiseAbs().maxCoeff(), 1e-10);
    }
  }
}

TEST_P(DynamicsModels, KineticEnergyIsHalfQdMQd) {
  const RobotModel m = arkin::kinematics::testing::test_model(GetParam());
  KinData data;
  Random random(41);
  const JointVector q = random.within_limits(m);
  const JointVector qd = random_vector(random, m.dof, 1.5);
  ASSERT_TRUE(crba(m, data, q).is_ok());
  const double expected = 0.5 * qd.dot(data.M * qd);
  EXPECT_NEAR(energy(m, data, q, qd).kinetic, expected, 1e-12 * (1.0 + expected));
}

INSTANTIATE_TEST_SUITE_P(Models, DynamicsModels,
                         ::testing::Values("seed_arm", "ur5", "puma560", "panda", "mixed_joints", "branching_tree"));

TEST(Dynamics, UndampedGravityArmConservesEnergyUnderRk4) {
  // UR5 (the benchmark's 6-DOF arm). The seed arm's light wrist (8e-5 kg m^2 on 2e-4 armature) has fast modes
  // that RK4 at 1 ms resolves only to ~1e-5 relative drift over 10 s, so it is not held to 1e-6 here.
  for (const char* name : {"ur5"}) {
    const RobotModel m = undamped(name);
    KinData data;
    JointVector q = m.mid_limits();
    q[1] += 0.9;  // start tilted: it swings through large motions under gravity
    q[2] -= 0.6;
    JointVector qd = m.zero(), qdd = m.zero();
    const Energy e0 = energy(m, data, q, qd);
    auto no_torque = [](double, const JointVector&, const JointVector&, JointVector& tau) { tau.setZero(); };
    double max_kinetic = 0.0;
    for (int k = 0; k < 10000; ++k) {  // 10 s at 1 ms
      ASSERT_TRUE(step_rk4(m, data, k * 1e-3, 1e-3, q, qd, no_torque, qdd).is_ok());
      if (k % 100 == 0) max_kinetic = std::max(max_kinetic, energy(m, data, q, qd).kinetic);
    }
    const Energy e1 = energy(m, data, q, qd);
    EXPECT_GT(max_kinetic, 0.1 * std::abs(e0.total())) << name << ": the arm must really move";
    EXPECT_LT(std::abs(e1.total() - e0.total()) / std::abs(e0.total()), 1e-6) << name;
  }
}

// Complete elliptic integral of the first kind K(k) by the arithmetic-geometric mean.
double elliptic_k(double k) {
  double a = 1.0, b = std::sqrt(1.0 - k * k);
  for (int i = 0; i < 30; ++i) {
    const double an = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = an;
  }
  return kPi / (2.0 * a);
}

TEST(Dynamics, PendulumPeriodMatchesTheExactLargeAmplitudeFormula) {
  const std::string text =
      "[[body]]\nname = \"bob\"\nmass = 2.0\ncom = [0, 0, -0.5]\ninertia = [0.004, 0.004, 0.004, 0, 0, 0]\n"
      "[[joint]]\nname = \"pivot\"\ntype = \"revolute\"\nparent = \"world\"\nchild = \"bob\"\naxis = [0, 1, 0]\n"
      "limits = { lower = -4, upper = 4 }\n";
  BuiltModel built = load_model_string(text, "pendulum.toml", "");
  ASSERT_TRUE(built.model) << built.error_text();
  const RobotModel& m = *built.model;
  const double theta0 = 1.0;  // rad: far from the small-angle regime
  const double inertia = 0.004 + 2.0 * 0.25;
  const double expected = 4.0 * std::sqrt(inertia / (2.0 * 9.81 * 0.5)) * elliptic_k(std::sin(theta0 / 2));
  KinData data;
  JointVector q(1), qd(1), qdd(1);
  q << theta0;
  qd << 0.0;
  auto no_torque = [](double, const JointVector&, const JointVector&, JointVector& tau) { tau.setZero(); };
  const double dt = 1e-4;
  double previous_q = q[0];
  double first_crossing = -1.0, third_crossing = -1.0;
  int crossings = 0;
  for (int k = 0; k < 40000 && crossings < 3; ++k) {
    ASSERT_TRUE(step_rk4(m, data, k * dt, dt, q, qd, no_torque, qdd).is_ok());
    if ((previous_q > 0) != (q[0] > 0)) {
      const double t = k * dt + dt * previous_q / (previous_q - q[0]);  // linear interpolation
      ++crossings;
      if (crossings == 1) first_crossing = t;
      if (crossings == 3) third_crossing = t;
    }
    previous_q = q[0];
  }
  ASSERT_EQ(crossings, 3);
  EXPECT_NEAR((third_crossing - first_crossing) / expected, 1.0, 1e-6);
}

TEST(Dynamics, StaticArmBaseReactionCarriesTheWholeWeight) {
  const RobotModel m = shipped("seed_arm");
  KinData data;
  JointVector q(6);
  q << 0.4, 0.7, -1.1, 0.3, 0.5, -0.2;
  ASSERT_TRUE(rnea(m, data, q, m.zero(), m.zero()).is_ok());
  double total_mass = 0.0;
  for (const Body& b : m.bodies) total_mass += b.inertia.mass;
  const Wrench base = joint_reaction(m, data, 0);
  // The base joint frame rotates about the vertical: its z stays up.
  EXPECT_NEAR(base.force.z(), total_mass * 9.81, 1e-9);
  EXPECT_NEAR(std::hypot(base.force.x(), base.force.y()), 0.0, 1e-9);
  EXPECT_NEAR(base.torque.z(), data.tau[0], 1e-12);  // the axial component is the joint torque
  const Wrench elbow = joint_reaction(m, data, 2);
  EXPECT_NEAR(elbow.force.norm(), (0.6 + 0.25) * 9.81, 1e-9);  // forearm + end-effector hang on the elbow
}

TEST(Dynamics, ReactionAlongEveryAxisIsTheJointForceAndTheMountCarriesTheWeight) {
  // Every moving joint's reaction along its (last) axis is its joint force: 1-DOF joints of every placement,
  // the seed arm's spherical wrist (its third Euler axis) and the joints of a tree.
  for (const char* name : {"mixed_joints", "seed_arm", "branching_tree"}) {
    const RobotModel m = arkin::kinematics::testing::test_model(name);
    KinData data;
    Random random(43);
    for (int trial = 0; trial < 20; ++trial) {
      const auto [q, qd, qdd] = random_state(random, m);
      ASSERT_TRUE(rnea(m, data, q, qd, qdd).is_ok());
      for (std::size_t j = 0; j < m.joints.size(); ++j) {
        const Joint& joint = m.joints[j];
        if (joint.dof_count == 0) continue;
        const Segment& s = m.segments[static_cast<std::size_t>(joint.last_segment)];
        const Wrench w = joint_reaction(m, data, static_cast<int>(j));
        const double along = (s.motion == SegmentMotion::kRevolute ? w.torque : w.force).dot(s.axis);
        const double expected = data.tau[s.dof] - m.armature[static_cast<std::size_t>(s.dof)] * qdd[s.dof];
        EXPECT_NEAR(along, expected, 1e-9 * (1.0 + std::abs(expected))) << name << " " << joint.name;
      }
    }
  }
  const RobotModel m = arkin::kinematics::testing::mixed_joints();
  ASSERT_EQ(m.dof, 6);
  KinData data;
  // At rest the fixed mount holds the whole weight: its force in the world is straight up.
  ASSERT_TRUE(rnea(m, data, m.mid_limits(), m.zero(), m.zero()).is_ok());
  double total_mass = 0.0;
  for (const Body& b : m.bodies) total_mass += b.inertia.mass;
  const Segment& mount = m.segments[static_cast<std::size_t>(m.joints[0].last_segment)];
  const Eigen::Vector3d force_world = mount.T_parent_joint.R * joint_reaction(m, data, 0).force;
  EXPECT_LT((force_world - Eigen::Vector3d(0, 0, total_mass * 9.81)).norm(), 1e-9);
  // and its torque about the mount's origin is the weight's moment there, taken back.
  KinData fk;
  ASSERT_TRUE(forward_kinematics(m, fk, m.mid_limits()).is_ok());
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (const Body& b : m.bodies) {
    const Eigen::Vector3d com = fk.T_world_child[static_cast<std::size_t>(b.segment)] * b.inertia.com;
    moment += (com - mount.T_parent_joint.t).cross(-b.inertia.mass * m.gravity);
  }
  const Eigen::Vector3d torque_world = mount.T_parent_joint.R * joint_reaction(m, data, 0).torque;
  EXPECT_GT(moment.norm(), 0.1);
  EXPECT_LT((torque_world - moment).norm(), 1e-9) << torque_world.transpose() << " vs " << moment.transpose();
}

TEST(Dynamics, NonFiniteOrMissizedInputIsAStatus) {
  const RobotModel m = shipped("ur5");
  KinData data;
  JointVector q = m.zero();
  q[3] = std::nan("");
  EXPECT_EQ(rnea(m, data, q, m.zero(), m.zero()).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(aba(m, data, m.zero(), m.zero(), JointVector::Zero(3)).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(crba(m, data, q).code(), StatusCode::kInvalidArgument);
}

TEST(Dynamics, PerCallFunctionsDoNotAllocate) {
  ASSERT_TRUE(heap_guard::active());
  const RobotModel m = shipped("seed_arm");
  KinData data;
  JointVector q = m.mid_limits(), qd = JointVector::Constant(6, 0.3), qdd = m.zero();
  auto no_torque = [](double, const JointVector&, const JointVector&, JointVector& tau) { tau.setZero(); };
  double sink = 0.0;
  {
    heap_guard::Scope guard;
    for (int i = 0; i < 10; ++i) {
      (void)rnea(m, data, q, qd, qdd);
      (void)crba(m, data, q);
      (void)aba(m, data, q, qd, data.tau);
      (void)step_rk4(m, data, 0.0, 1e-3, q, qd, no_torque, qdd);
      (void)step_semi_implicit_euler(m, data, 0.0, 1e-3, q, qd, no_torque, qdd);
      sink += energy(m, data, q, qd).total() + joint_reaction(m, data, 1).force.x();
    }
    EXPECT_EQ(guard.allocations(), 0u);
  }
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
