// KDL as the oracle: forward kinematics, inverse dynamics and the mass matrix on random configurations of
// every shipped model and of a chain with every kind of joint placement (host only).
#include <gtest/gtest.h>

#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "kinematics/dynamics.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/jacobian.hpp"
#include "tests/kinematics/kdl_from_model.hpp"
#include "tests/kinematics/test_models.hpp"

namespace {

using namespace arkin;
using namespace arkin::kinematics;
using arkin::kinematics::testing::Random;

KDL::JntArray to_kdl(const JointVector& q) {
  KDL::JntArray out(static_cast<unsigned>(q.size()));
  for (int i = 0; i < q.size(); ++i) out(static_cast<unsigned>(i)) = q[i];
  return out;
}

class KdlOracle : public ::testing::TestWithParam<const char*> {};

TEST_P(KdlOracle, ForwardKinematicsJacobianInverseDynamicsAndMassMatrixAgree) {
  const RobotModel m = arkin::kinematics::testing::test_model(GetParam());
  const KDL::Chain chain = arkin::kinematics::testing::kdl_chain(m);
  ASSERT_EQ(chain.getNrOfJoints(), static_cast<unsigned>(m.dof));
  const KDL::Vector gravity(m.gravity.x(), m.gravity.y(), m.gravity.z());
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  KDL::ChainIdSolver_RNE id(chain, gravity);
  KDL::ChainDynParam dyn(chain, gravity);
  KinData data;
  Random random(21);
  for (int trial = 0; trial < 100; ++trial) {
    const JointVector q = random.within_limits(m);
    JointVector qd(m.dof), qdd(m.dof);
    for (int i = 0; i < m.dof; ++i) {
      qd[i] = random.uniform(-2, 2);
      qdd[i] = random.uniform(-5, 5);
    }
    ASSERT_TRUE(forward_kinematics(m, data, q).is_ok());
    KDL::Frame F;
    ASSERT_GE(fk.JntToCart(to_kdl(q), F), 0);
    const Pose3 T = arkin::kinematics::testing::from_kdl(F);
    EXPECT_LT(translation_distance(T, data.T_world_tool), 1e-12);
    EXPECT_LT((T.R - data.T_world_tool.R).cwiseAbs().maxCoeff(), 1e-12);

    tool_jacobian(m, data);
    KDL::Jacobian J(static_cast<unsigned>(m.dof));
    ASSERT_GE(jac.JntToJac(to_kdl(q), J), 0);
    EXPECT_LT((J.data - data.J).cwiseAbs().maxCoeff(), 1e-12);

    ASSERT_TRUE(rnea(m, data, q, qd, qdd).is_ok());
    KDL::JntArray tau(static_cast<unsigned>(m.dof));
    KDL::Wrenches no_external(chain.getNrOfSegments(), KDL::Wrench::Zero());
    ASSERT_GE(id.CartToJnt(to_kdl(q), to_kdl(qd), to_kdl(qdd), no_external, tau), 0);
    // KDL has no rotor inertia: add ours to its result.
    JointVector armature(m.dof);
    for (int i = 0; i < m.dof; ++i) armature[i] = m.armature[static_cast<std::size_t>(i)];
    const JointVector expected_tau = tau.data + armature.cwiseProduct(qdd);
    EXPECT_LT((expected_tau - data.tau).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + tau.data.cwiseAbs().maxCoeff()));

    ASSERT_TRUE(crba(m, data, q).is_ok());
    KDL::JntSpaceInertiaMatrix M(static_cast<unsigned>(m.dof));
    ASSERT_GE(dyn.JntToMass(to_kdl(q), M), 0);
    const JointMatrix expected_M = M.data + JointMatrix(armature.asDiagonal());
    EXPECT_LT((expected_M - data.M).cwiseAbs().maxCoeff(), 1e-10);
  }
}

INSTANTIATE_TEST_SUITE_P(Models, KdlOracle, ::testing::Values("seed_arm", "ur5", "puma560", "panda", "mixed_joints"));

}  // namespace
