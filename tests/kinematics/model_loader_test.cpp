// Model files: the shipped models load with the expected structure; malformed files give errors that name
// the file, the line and the key.
#include <gtest/gtest.h>

#include <string>

#include "kinematics/model_toml.hpp"

namespace {

using namespace arkin::kinematics;

RobotModel load_ok(const std::string& path) {
  BuiltModel built = load_model(path);
  EXPECT_TRUE(built.model.has_value()) << built.error_text();
  return built.model ? *built.model : RobotModel{};
}

std::string errors_of(const std::string& text) {
  BuiltModel built = load_model_string(text, "bad.toml", "");
  EXPECT_FALSE(built.model.has_value());
  return built.error_text();
}

// A valid two-body arm the malformed variants below start from.
const std::string kBody1 = "[[body]]\nname = \"a\"\nmass = 1.0\ninertia = [0.01, 0.01, 0.01, 0, 0, 0]\n";
const std::string kBody2 = "[[body]]\nname = \"b\"\nmass = 1.0\ninertia = [0.01, 0.01, 0.01, 0, 0, 0]\n";
const std::string kJoint1 =
    "[[joint]]\nname = \"j1\"\ntype = \"revolute\"\nparent = \"world\"\nchild = \"a\"\naxis = [0, 0, 1]\n"
    "limits = { lower = -1, upper = 1 }\n";
const std::string kJoint2 =
    "[[joint]]\nname = \"j2\"\ntype = \"revolute\"\nparent = \"a\"\nchild = \"b\"\naxis = [0, 1, 0]\n"
    "limits = { lower = -1, upper = 1 }\n";

TEST(ModelLoader, SeedArmHasFourBodiesThreeRevolutesOneSphericalMobilitySix) {
  const RobotModel m = load_ok("models/seed_arm.toml");
  EXPECT_EQ(m.bodies.size(), 4u);
  ASSERT_EQ(m.joints.size(), 4u);
  EXPECT_EQ(m.joints[3].type, JointType::kSpherical);
  EXPECT_EQ(m.joints[3].dof_count, 3);
  EXPECT_EQ(m.dof, 6);
  EXPECT_EQ(mobility(m), 6);
  EXPECT_EQ(m.closed_form, ClosedFormKind::kSphericalWrist);
  EXPECT_EQ(m.dof_name(4), "wrist.2");
  EXPECT_NE(m.bodies[0].visual_file.find("seed_arm/turret.wrl"), std::string::npos);
}

TEST(ModelLoader, ShippedArmsLoadWithTheirClosedFormStructure) {
  const RobotModel ur5 = load_ok("models/ur5.toml");
  EXPECT_EQ(ur5.dof, 6);
  EXPECT_EQ(ur5.closed_form, ClosedFormKind::kUrType);
  EXPECT_EQ(mobility(ur5), 6);
  EXPECT_NEAR(ur5.ur.a2, -0.425, 1e-12);
  EXPECT_NEAR(ur5.ur.d6, 0.0823, 1e-12);
  const RobotModel puma = load_ok("models/puma560.toml");
  EXPECT_EQ(puma.closed_form, ClosedFormKind::kSphericalWrist);
  EXPECT_NEAR(puma.dof_limits[1].lower, -45.0 * 3.141592653589793 / 180.0, 1e-12);
  const RobotModel panda = load_ok("models/panda.toml");
  EXPECT_EQ(panda.dof, 7);
  EXPECT_EQ(panda.closed_form, ClosedFormKind::kNone);
  EXPECT_EQ(mobility(panda), 7);
}

TEST(ModelLoader, ValidTwoBodyArmLoads) {
  BuiltModel built = load_model_string(kBody1 + kBody2 + kJoint1 + kJoint2, "ok.toml", "");
  ASSERT_TRUE(built.model.has_value()) << built.error_text();
  EXPECT_EQ(built.model->dof, 2);
  EXPECT_EQ(built.model->tool_body, 1);
}

TEST(ModelLoader, MissingKeyNamesFileLineAndKey) {
  const std::string text = "[[body]]\nname = \"a\"\ninertia = [0.01, 0.01, 0.01, 0, 0, 0]\n" + kJoint1;
  const std::string e = errors_of(text);
  EXPECT_NE(e.find("bad.toml:1: body[0].mass: missing, expected a positive number"), std::string::npos) << e;
}

TEST(ModelLoader, WrongTypeNamesTheValue) {
  const std::string text =
      "[[body]]\nname = \"a\"\nmass = \"heavy\"\ninertia = [0.01, 0.01, 0.01, 0, 0, 0]\n" + kJoint1;
  const std::string e = errors_of(text);
  EXPECT_NE(e.find("bad.toml:3: body[0].mass: expected a positive number, got \"heavy\""), std::string::npos) << e;
}

TEST(ModelLoader, ZeroAndNegativeMassAreRejected) {
  const std::string zero = "[[body]]\nname = \"a\"\nmass = 0\ninertia = [0.01, 0.01, 0.01, 0, 0, 0]\n" + kJoint1;
  EXPECT_NE(errors_of(zero).find("bad.toml:3: body[0].mass: expected a positive number, got 0"), std::string::npos);
  const std::string negative = "[[body]]\nname = \"a\"\nmass = -2.5\ninertia = [0.01, 0.01, 0.01, 0, 0, 0]\n" + kJoint1;
  EXPECT_NE(errors_of(negative).find("body[0].mass: expected a positive number, got -2.5"), std::string::npos);
}

TEST(ModelLoader, NonUnitAxisIsRejected) {
  std::string joint = kJoint1;
  joint.replace(joint.find("[0, 0, 1]"), 9, "[0, 0, 2]");
  const std::string e = errors_of(kBody1 + joint);
  EXPECT_NE(e.find("bad.toml:10: joint[0].axis: expected a unit vector, got norm 2"), std::string::npos) << e;
}

TEST(ModelLoader, CycleIsRejected) {
  // a <- b <- a: neither reaches the world.
  const std::string j1 = "[[joint]]\nname = \"j1\"\ntype = \"fixed\"\nparent = \"b\"\nchild = \"a\"\n";
  const std::string j2 = "[[joint]]\nname = \"j2\"\ntype = \"fixed\"\nparent = \"a\"\nchild = \"b\"\n";
  const std::string e = errors_of(kBody1 + kBody2 + j1 + j2);
  EXPECT_NE(e.find("kinematic cycle"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.toml:"), std::string::npos) << e;
}

TEST(ModelLoader, ClosedLoopBodyWithTwoParentsIsRejected) {
  const std::string j3 = "[[joint]]\nname = \"j3\"\ntype = \"fixed\"\nparent = \"world\"\nchild = \"b\"\n";
  const std::string e = errors_of(kBody1 + kBody2 + kJoint1 + kJoint2 + j3);
  EXPECT_NE(e.find("child: body \"b\" already has parent joint \"j2\""), std::string::npos) << e;
}

TEST(ModelLoader, UnknownParentAndUnknownKeyAndUnconnectedBody) {
  std::string joint = kJoint2;
  joint.replace(joint.find("parent = \"a\""), 12, "parent = \"x\"");
  std::string e = errors_of(kBody1 + kBody2 + kJoint1 + joint);
  EXPECT_NE(e.find("parent: no body named \"x\""), std::string::npos) << e;
  e = errors_of(kBody1 + "colour = 3\n" + kJoint1);
  EXPECT_NE(e.find("body[0].colour: unknown key"), std::string::npos) << e;
  e = errors_of(kBody1 + kBody2 + kJoint1);
  EXPECT_NE(e.find("body \"b\" is not connected"), std::string::npos) << e;
}

TEST(ModelLoader, UnphysicalInertiaAndBadLimitsAndBadEuler) {
  std::string body = kBody1;
  body.replace(body.find("[0.01, 0.01, 0.01"), 17, "[0.01, 0.01, 0.05");
  std::string e = errors_of(body + kJoint1);
  EXPECT_NE(e.find("inertia: principal moments"), std::string::npos) << e;
  std::string joint = kJoint1;
  joint.replace(joint.find("lower = -1, upper = 1"), 21, "lower = 1, upper = -1");
  e = errors_of(kBody1 + joint);
  EXPECT_NE(e.find("limits: expected lower < upper"), std::string::npos) << e;
  const std::string sph =
      "[[joint]]\nname = \"w\"\ntype = \"spherical\"\nparent = \"world\"\nchild = \"a\"\neuler = \"ZZY\"\n"
      "limits = { lower = [-1, -1, -1], upper = [1, 1, 1] }\n";
  e = errors_of(kBody1 + sph);
  EXPECT_NE(e.find("euler: expected three of X, Y, Z"), std::string::npos) << e;
  EXPECT_NE(e.find("armature: a spherical joint needs armature > 0"), std::string::npos) << e;
}

TEST(ModelLoader, TooManyDegreesOfFreedomIsACapacityError) {
  std::string text;
  std::string parent = "world";
  for (int i = 0; i < 9; ++i) {
    const std::string name = "b" + std::to_string(i);
    text += "[[body]]\nname = \"" + name + "\"\nmass = 1\ninertia = [0.01, 0.01, 0.01, 0, 0, 0]\n";
    text += "[[joint]]\nname = \"j" + std::to_string(i) + "\"\ntype = \"revolute\"\nparent = \"" + parent +
            "\"\nchild = \"" + name + "\"\naxis = [0, 0, 1]\nlimits = { lower = -1, upper = 1 }\n";
    parent = name;
  }
  EXPECT_NE(errors_of(text).find("9 degrees of freedom exceed the capacity of 8"), std::string::npos);
}

TEST(ModelLoader, SyntaxErrorNamesLineAndColumn) {
  const std::string e = errors_of("[[body]\nname = 1\n");
  EXPECT_NE(e.find("bad.toml:1:"), std::string::npos) << e;
}

TEST(ModelLoader, MissingFileIsReported) {
  BuiltModel built = load_model("models/no_such_model.toml");
  ASSERT_FALSE(built.model.has_value());
  EXPECT_NE(built.error_text().find("models/no_such_model.toml: cannot open file"), std::string::npos);
}

}  // namespace
