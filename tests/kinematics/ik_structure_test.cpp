// The closed-form structure is read from the joint axes' geometry at load: the same arm written as a DH table, as
// xyz/rpy origins the way its maker writes it, or with arbitrary joint frames, gets the same solver and the same
// solutions (to 1e-9), and every solution re-checks by the FK of another form of the arm.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/ik_closed_form.hpp"
#include "tests/kinematics/arm_forms.hpp"
#include "tests/kinematics/test_models.hpp"

namespace {

using namespace arkin;
using namespace arkin::kinematics;
using namespace arkin::kinematics::testing;

constexpr double kPi = 3.141592653589793;

double distance_mod_2pi(const JointVector& a, const JointVector& b) {
  double worst = 0.0;
  for (int i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(std::remainder(a[i] - b[i], 2 * kPi)));
  return worst;
}

struct ArmForms {
  std::string name;
  ClosedFormKind kind;
  std::vector<RobotModel> forms;  // forms[0] is the reference (DH)
  std::vector<std::string> form_names;
};

ArmForms ur_forms(const UrDimensions& u) {
  ArmForms arm{u.name, ClosedFormKind::kUrType, {}, {}};
  arm.forms.push_back(from_toml(ur_dh_toml(u), std::string(u.name) + "_dh.toml"));
  arm.forms.push_back(from_toml(ur_description_style_toml(u), std::string(u.name) + "_urdf_style.toml"));
  arm.forms.push_back(rewritten_with_arbitrary_frames(arm.forms[0], 21));
  arm.form_names = {"dh", "ur_description xyz/rpy", "arbitrary frames"};
  return arm;
}

ArmForms spherical_forms(const std::string& name, const RobotModel& dh) {
  ArmForms arm{name, ClosedFormKind::kSphericalWrist, {dh}, {"dh", "arbitrary frames", "arbitrary frames 2"}};
  arm.forms.push_back(rewritten_with_arbitrary_frames(dh, 22));
  arm.forms.push_back(rewritten_with_arbitrary_frames(dh, 23));
  return arm;
}

std::vector<ArmForms> all_arms() {
  std::vector<ArmForms> arms = {ur_forms(kUr5), ur_forms(kUr10), ur_forms(kUr3)};
  arms.push_back(spherical_forms("puma560", shipped("puma560")));
  arms.push_back(spherical_forms("kr6_like", from_toml(kr6_like_dh_toml(), "kr6_like.toml")));
  arms.push_back(spherical_forms("irb120_like", from_toml(irb120_like_dh_toml(), "irb120_like.toml")));
  return arms;
}

TEST(ClosedFormStructure, IsFoundFromTheAxesWhateverTheFormOfTheArm) {
  for (const ArmForms& arm : all_arms()) {
    for (std::size_t f = 0; f < arm.forms.size(); ++f) {
      EXPECT_EQ(arm.forms[f].closed_form, arm.kind) << arm.name << " " << arm.form_names[f];
    }
  }
  // The shipped xyz/rpy UR10 too, with the DH lengths it is equivalent to.
  const RobotModel ur10 = shipped("ur10_urdf_style");
  ASSERT_EQ(ur10.closed_form, ClosedFormKind::kUrType);
  EXPECT_NEAR(ur10.ur.d1, kUr10.d1, 1e-12);
  EXPECT_NEAR(std::abs(ur10.ur.a2), -kUr10.a2, 1e-12);
  EXPECT_NEAR(std::abs(ur10.ur.a3), -kUr10.a3, 1e-12);
  EXPECT_NEAR(ur10.ur.d4, kUr10.d4, 1e-12);
  EXPECT_NEAR(ur10.ur.d5, kUr10.d5, 1e-12);
  EXPECT_NEAR(ur10.ur.d6, kUr10.d6, 1e-12);
}

// Arms that only look alike are not taken for the structure: the elbow axis tilted by 4e-6 rad is no longer
// parallel to the shoulder's (within the 1e-9 tolerance), while a turn of a joint frame about its own axis, as
// ur_description's rpy (0, pi/2, 0) written as 1.5708, leaves every axis where it was.
TEST(ClosedFormStructure, IsNotFoundWhenAnAxisIsOffByMoreThanTheTolerance) {
  const std::string text = ur_description_style_toml(kUr5);
  const std::string exact = "rpy = [0.0, 1.5707963267948966, 0.0]";
  std::string rounded = text;
  rounded.replace(rounded.find(exact), exact.size(), "rpy = [0.0, 1.5708, 0.0]");
  EXPECT_EQ(from_toml(rounded, "ur5_rounded_pitch.toml").closed_form, ClosedFormKind::kUrType);
  std::string tilted = text;
  const std::string elbow = "xyz = [0, -0.1197, 0.42499999999999999]\nrpy = [0.0, 0.0, 0.0]";
  ASSERT_NE(tilted.find(elbow), std::string::npos) << tilted;
  tilted.replace(tilted.find(elbow), elbow.size(), "xyz = [0, -0.1197, 0.425]\nrpy = [4e-6, 0.0, 0.0]");
  EXPECT_EQ(from_toml(tilted, "ur5_tilted_elbow.toml").closed_form, ClosedFormKind::kNone);
}

TEST(ClosedFormStructure, EveryFormGivesTheSameSolutionsEachReCheckedByAnotherFormsFk) {
  for (const ArmForms& arm : all_arms()) {
    const RobotModel& reference = arm.forms[0];
    ASSERT_EQ(reference.closed_form, arm.kind) << arm.name;
    IkWorkspace ws_ref, ws;
    KinData check;
    Random random(31);
    int compared = 0;
    double worst_difference = 0.0, worst_residual = 0.0;
    for (int trial = 0; trial < 500; ++trial) {
      const JointVector q = random.within_limits(reference);
      const JointVector seed = random.within_limits(reference);
      const Pose3 target = tool_pose(reference, check, q);
      std::uint8_t singular = 0;
      ASSERT_TRUE(closed_form_branches(reference, ws_ref, target, seed, singular)) << arm.name;
      const IkResult r_ref = solve_closed_form(reference, ws_ref, target, seed);
      ASSERT_EQ(r_ref.status, IkStatus::kOk) << arm.name;
      std::vector<JointVector> reference_set;
      for (const IkBranch& b : ws_ref.branches) {
        if (b.exact) reference_set.push_back(b.q);
      }
      for (std::size_t f = 1; f < arm.forms.size(); ++f) {
        const RobotModel& form = arm.forms[f];
        const std::string what = arm.name + " " + arm.form_names[f] + " trial " + std::to_string(trial);
        ASSERT_TRUE(closed_form_branches(form, ws, target, seed, singular)) << what;
        std::size_t exact = 0;
        for (const IkBranch& b : ws.branches) {
          if (!b.exact) continue;
          ++exact;
          double nearest = INFINITY;
          for (const JointVector& r : reference_set) nearest = std::min(nearest, distance_mod_2pi(b.q, r));
          worst_difference = std::max(worst_difference, nearest);
          // The independent check: the reference form's FK, not the form that solved.
          const Pose3 reached = tool_pose(reference, check, b.q);
          worst_residual = std::max(
              {worst_residual, translation_distance(reached, target), rotation_error_rad(reached.R, target.R)});
        }
        EXPECT_EQ(exact, reference_set.size()) << what;
        const IkResult r = solve_closed_form(form, ws, target, seed);
        ASSERT_EQ(r.status, IkStatus::kOk) << what;
        EXPECT_LT((r.q - r_ref.q).cwiseAbs().maxCoeff(), 1e-9) << what;
        ++compared;
      }
    }
    EXPECT_EQ(compared, 500 * static_cast<int>(arm.forms.size() - 1));
    EXPECT_LT(worst_difference, 1e-9) << arm.name;
    EXPECT_LT(worst_residual, 1e-9) << arm.name;
    std::printf(
        "[ measured ] %-11s %s: %d targets x %zu other forms, worst solution difference %.1e rad, worst FK "
        "residual %.1e\n",
        arm.name.c_str(), to_string(arm.kind), 500, arm.forms.size() - 1, worst_difference, worst_residual);
  }
}

}  // namespace
