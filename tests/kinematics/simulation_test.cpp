// The pre-computed simulation: scripts, motors, the trajectory CSV.
#include "kinematics/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "kinematics/trajectory_csv.hpp"
#include "tests/kinematics/test_models.hpp"

namespace {

using namespace arkin;
using namespace arkin::kinematics;
using arkin::kinematics::testing::shipped;

SimulationScript script_of(const std::string& text, const RobotModel& m) {
  LoadedScript loaded = load_simulation_script_string(text, "script.toml", m);
  EXPECT_TRUE(loaded.script.has_value()) << (loaded.errors.empty() ? "" : loaded.errors[0]);
  return loaded.script ? *loaded.script : SimulationScript{};
}

TEST(Simulation, PdMotorsBringTheSeedArmToItsSetpoint) {
  const RobotModel m = shipped("seed_arm");
  const SimulationScript s = script_of(
      "integrator = \"rk4\"\nq0 = [0, 0, 0, 0, 0, 0]\n"
      "[pd]\nkp = [60, 80, 60, 5, 5, 5]\nkd = [4, 6, 4, 0.3, 0.3, 0.3]\n"
      "[[setpoint]]\nt = 0.0\nq = [0, 0, 0, 0, 0, 0]\n"
      "[[setpoint]]\nt = 1.0\nq = [0.5, 0.6, -0.9, 0.3, 0.4, 0.2]\n",
      m);
  KinData data;
  TrajectorySample last;
  int samples = 0;
  ASSERT_TRUE(simulate(m, data, s, 3.0, 1e-3, [&](const TrajectorySample& x) {
                ++samples;
                last = x;
                return true;
              }).is_ok());
  EXPECT_EQ(samples, 3001);
  EXPECT_DOUBLE_EQ(last.t, 3.0);
  JointVector goal(6);
  goal << 0.5, 0.6, -0.9, 0.3, 0.4, 0.2;
  EXPECT_LT((last.q - goal).cwiseAbs().maxCoeff(), 0.03);  // gravity leaves a small PD offset
  EXPECT_LT(last.qd.cwiseAbs().maxCoeff(), 0.01);
}

TEST(Simulation, ConstantScriptedTorqueOnAFreeWheelIsExactUnderRk4) {
  const std::string model =
      "[robot]\ngravity = [0, 0, 0]\n"
      "[[body]]\nname = \"wheel\"\nmass = 1.0\ninertia = [0.02, 0.02, 0.04, 0, 0, 0]\n"
      "[[joint]]\nname = \"axle\"\ntype = \"revolute\"\nparent = \"world\"\nchild = \"wheel\"\naxis = [0, 0, 1]\n"
      "limits = { lower = -100, upper = 100, effort = 0.5 }\n";
  BuiltModel built = load_model_string(model, "wheel.toml", "");
  ASSERT_TRUE(built.model) << built.error_text();
  const RobotModel& m = *built.model;
  // 2 N m requested, saturated at the 0.5 N m effort limit: q = 0.5 t^2 / (2 * 0.04).
  const SimulationScript s = script_of("[[torque]]\nt = 0\ntau = [2.0]\n", m);
  KinData data;
  TrajectorySample last;
  ASSERT_TRUE(simulate(m, data, s, 2.0, 0.01, [&](const TrajectorySample& x) {
                last = x;
                return true;
              }).is_ok());
  EXPECT_DOUBLE_EQ(last.tau[0], 0.5);
  EXPECT_NEAR(last.q[0], 0.5 * 4.0 / 0.08, 1e-9);
  EXPECT_NEAR(last.qdd[0], 0.5 / 0.04, 1e-9);
}

TEST(Simulation, TrajectoryCsvHasTheDocumentedColumnsAndRoundTrips) {
  const RobotModel m = shipped("seed_arm");
  const std::string header = trajectory_header(m);
  EXPECT_EQ(header.rfind("t,q1,q2,q3,q4,q5,q6,qd1,", 0), 0u);
  EXPECT_NE(header.find(",tau6,base_fx,base_fy,base_fz,base_tx,base_ty,base_tz,shoulder_fx"), std::string::npos);
  EXPECT_NE(header.find(",wrist_tz,kinetic_j,potential_j\n"), std::string::npos);
  const SimulationScript s = script_of("q0 = [0.1, 0.2, 0.3, 0.0, 0.5, 0.0]\n", m);
  std::string text = header;
  std::vector<JointVector> written, written_tau;
  KinData data;
  ASSERT_TRUE(simulate(m, data, s, 0.1, 0.01, [&](const TrajectorySample& x) {
                append_trajectory_row(m, x, text);
                written.push_back(x.q);
                written_tau.push_back(x.tau);
                return true;
              }).is_ok());
  const std::string path = ::testing::TempDir() + "arkin_trajectory_test.csv";
  {
    std::ofstream out(path);
    out << text;
  }
  const Trajectory t = load_trajectory_csv(path, m);
  ASSERT_TRUE(t.errors.empty()) << t.errors[0];
  ASSERT_EQ(t.q.size(), written.size());
  EXPECT_EQ(t.q.back(), written.back());  // 17 significant digits: exact
  EXPECT_EQ(t.qd.size(), written.size());
  // The torques come back too (replay draws them).
  ASSERT_EQ(t.tau.size(), written.size());
  EXPECT_EQ(t.tau.back(), written_tau.back());
  EXPECT_EQ(t.tau[t.tau.size() / 2], written_tau[written_tau.size() / 2]);
  EXPECT_DOUBLE_EQ(t.t[1], 0.01);
  std::remove(path.c_str());
  const Trajectory bad = load_trajectory_csv(path, m);
  EXPECT_FALSE(bad.errors.empty());
}

TEST(Simulation, ScriptErrorsNameFileLineAndKey) {
  const RobotModel m = shipped("seed_arm");
  LoadedScript a = load_simulation_script_string("q0 = [0, 0]\n", "s.toml", m);
  ASSERT_FALSE(a.script);
  EXPECT_NE(a.errors[0].find("s.toml:1: q0:"), std::string::npos) << a.errors[0];
  LoadedScript b = load_simulation_script_string("q0 = [9, 0, 0, 0, 0, 0]\n", "s.toml", m);
  ASSERT_FALSE(b.script);
  EXPECT_NE(b.errors[0].find("s.toml:1: q0: base = 9"), std::string::npos) << b.errors[0];
  LoadedScript c =
      load_simulation_script_string("[pd]\nkp = [1, 1, 1, 1, 1, 1]\nkd = [0, 0, 0, 0, 0, 0]\n", "s.toml", m);
  ASSERT_FALSE(c.script);
  EXPECT_NE(c.errors[0].find("setpoint: PD gains need at least one [[setpoint]]"), std::string::npos) << c.errors[0];
  LoadedScript d = load_simulation_script_string("integrator = \"euler\"\n", "s.toml", m);
  ASSERT_FALSE(d.script);
  EXPECT_NE(d.errors[0].find("s.toml:1: integrator:"), std::string::npos) << d.errors[0];
}

TEST(Simulation, InvalidStepIsAStatus) {
  const RobotModel m = shipped("seed_arm");
  const SimulationScript s = script_of("", m);
  KinData data;
  EXPECT_EQ(simulate(m, data, s, 1.0, 0.0, [](const TrajectorySample&) { return true; }).code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
