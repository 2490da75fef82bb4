// One loader for both formats; URDF: package:// through --package-path and ROS_PACKAGE_PATH, visuals with
// scale, origin and material colours, collision shapes as capsule radii; mimic, floating, planar joints and
// closed chains refused by name; `arkin model convert`'s TOML loads back to the same FK (1e-12).
#include "kinematics/model_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/ik_numerical.hpp"
#include "kinematics/link_proxies.hpp"
#include "kinematics/model_toml.hpp"
#include "kinematics/model_toml_writer.hpp"
#include "kinematics/urdf_import.hpp"

namespace {

using namespace arkin;
using namespace arkin::kinematics;
namespace fs = std::filesystem;

const std::string kUrdfModels = std::string(ARKIN_SOURCE_DIR) + "/models/urdf";

UrdfOptions packages() {
  UrdfOptions o;
  o.package_paths = {kUrdfModels};
  o.use_ros_package_path = false;
  return o;
}

std::string temp_folder(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("arkin_model_file_" + name + "_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir.string();
}

void write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

std::string errors_of(const BuiltModel& b) {
  return b.error_text();
}

TEST(ModelFile, PicksTheFormatByContentNotByName) {
  const std::string dir = temp_folder("format");
  fs::copy_file(kUrdfModels + "/kr6/kr6.urdf", dir + "/kr6_as.model", fs::copy_options::overwrite_existing);
  EXPECT_EQ(model_file_format(dir + "/kr6_as.model"), ModelFormat::kUrdf);
  EXPECT_EQ(model_file_format(std::string(ARKIN_SOURCE_DIR) + "/models/ur5.toml"), ModelFormat::kToml);
  EXPECT_EQ(model_file_format(dir + "/missing.urdf"), ModelFormat::kUrdf);
  const BuiltModel toml = load_model_file(std::string(ARKIN_SOURCE_DIR) + "/models/ur5.toml");
  ASSERT_TRUE(toml.model) << errors_of(toml);
  EXPECT_EQ(toml.model->dof, 6);
}

TEST(ModelFile, LoadsTheShippedUrdfsThroughThePackagePath) {
  for (const char* name : {"ur5/ur5.urdf", "kr6/kr6.urdf"}) {
    const BuiltModel built = load_model_file(kUrdfModels + "/" + name, packages());
    ASSERT_TRUE(built.model) << name << ": " << errors_of(built);
    EXPECT_EQ(built.model->dof, 6) << name;
    for (const Body& b : built.model->bodies) {
      for (const VisualGeometry& v : b.visuals) {
        if (v.shape == VisualShape::kMesh) {
          EXPECT_TRUE(fs::exists(v.file)) << name << ": " << v.file;
        }
      }
    }
  }
  // The KR6 is a spherical-wrist arm: the closed form is recognised from its axes.
  const BuiltModel kr6 = load_model_file(kUrdfModels + "/kr6/kr6.urdf", packages());
  ASSERT_TRUE(kr6.model);
  EXPECT_EQ(kr6.model->closed_form, ClosedFormKind::kSphericalWrist);
}

TEST(ModelFile, Ur5UrdfHasThePublishedGeometry) {
  const BuiltModel built = load_model_file(kUrdfModels + "/ur5/ur5.urdf", packages());
  ASSERT_TRUE(built.model) << errors_of(built);
  KinData data;
  ASSERT_TRUE(forward_kinematics(*built.model, data, built.model->zero()).is_ok());
  // At q = 0 the description stretches the arm along +x: the DH table's lengths fix the tool at
  // x = -(a2 + a3) = 0.81725, y = d4 + d6 = 0.19145, z = d1 - d5.
  const Eigen::Vector3d p = data.T_world_tool.t;
  EXPECT_NEAR(p.x(), 0.425 + 0.39225, 1e-9);
  EXPECT_NEAR(p.y(), 0.10915 + 0.0823, 1e-9);
  EXPECT_NEAR(p.z(), 0.089159 - 0.09465, 1e-9);
}

TEST(ModelFile, VisualsKeepScaleOriginAndNamedMaterialColours) {
  const BuiltModel built = load_model_file(kUrdfModels + "/ur5/ur5.urdf", packages());
  ASSERT_TRUE(built.model) << errors_of(built);
  const Body& forearm = built.model->bodies[static_cast<std::size_t>(built.model->body_index("forearm_link"))];
  ASSERT_EQ(forearm.visuals.size(), 1u);
  EXPECT_EQ(forearm.visuals[0].scale, Eigen::Vector3d::Constant(0.001));
  EXPECT_TRUE(forearm.visuals[0].has_color);
  EXPECT_FLOAT_EQ(forearm.visuals[0].color[0], 0.72f);  // top-level material "ur_grey"
  const Body& upper = built.model->bodies[static_cast<std::size_t>(built.model->body_index("upper_arm_link"))];
  // The capsule from the link origin to the elbow's that holds the <collision> cylinder's box.
  BodyBounds cylinder_box;
  cylinder_box.min = Eigen::Vector3d(-0.06, -0.06, 0.0);
  cylinder_box.max = Eigen::Vector3d(0.06, 0.06, 0.425);
  cylinder_box.empty = false;
  EXPECT_NEAR(upper.collision_radius,
              capsule_radius_covering(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, -0.1197, 0.425), cylinder_box),
              1e-12);
  EXPECT_GT(upper.collision_radius, 0.06);
  // A <collision> mesh is kept for the renderer to fit the capsule to, not drawn.
  const Body& wrist_2 = built.model->bodies[static_cast<std::size_t>(built.model->body_index("wrist_2_link"))];
  ASSERT_EQ(wrist_2.visuals.size(), 2u);
  EXPECT_FALSE(wrist_2.visuals[0].collision_only);
  EXPECT_TRUE(wrist_2.visuals[1].collision_only);
  EXPECT_EQ(wrist_2.collision_radius, -1.0);

  const std::string dir = temp_folder("visuals");
  write(dir + "/prims.urdf", R"(<robot name="prims">
  <material name="red"><color rgba="1 0 0 1"/></material>
  <link name="base"/>
  <link name="arm"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0 0 0.1" rpy="0 0 1.5707963267948966"/><geometry><box size="0.1 0.2 0.3"/></geometry><material name="red"/></visual>
    <visual><geometry><cylinder radius="0.05" length="0.4"/></geometry><material name="own"><color rgba="0 1 0 1"/></material></visual>
    <visual><geometry><sphere radius="0.07"/></geometry></visual>
    <visual><geometry><mesh filename="file://sub/part.stl" scale="2 2 2"/></geometry></visual>
  </link>
  <joint name="j" type="prismatic"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0.5" effort="10" velocity="1"/><dynamics damping="3"/></joint>
</robot>)");
  const UrdfDescription d = describe_urdf(dir + "/prims.urdf", packages());
  ASSERT_TRUE(d.errors.empty()) << d.errors.front();
  const std::vector<VisualGeometry>& v = d.description.bodies.at(0).visuals;
  ASSERT_EQ(v.size(), 4u);
  EXPECT_EQ(v[0].shape, VisualShape::kBox);
  EXPECT_EQ(v[0].size, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_NEAR(v[0].T_body_visual.t.z(), 0.1, 1e-15);
  EXPECT_FLOAT_EQ(v[0].color[0], 1.0f);
  EXPECT_EQ(v[1].shape, VisualShape::kCylinder);
  EXPECT_FLOAT_EQ(v[1].color[1], 1.0f);
  EXPECT_EQ(v[2].shape, VisualShape::kSphere);
  EXPECT_FALSE(v[2].has_color);
  EXPECT_EQ(v[3].file, dir + "/sub/part.stl");
  EXPECT_EQ(v[3].scale, Eigen::Vector3d::Constant(2.0));
  EXPECT_DOUBLE_EQ(d.description.joints.at(0).damping, 3.0);
}

TEST(ModelFile, PackagesAreFoundByFolderNameByPackageXmlAndThroughRosPackagePath) {
  const std::string dir = temp_folder("packages");
  fs::create_directories(dir + "/checkout-main/meshes");
  write(dir + "/checkout-main/package.xml", "<package><name>  my_robot </name></package>");
  fs::create_directories(dir + "/plain_pkg");
  UrdfOptions o;
  o.use_ros_package_path = false;
  o.package_paths = {dir};
  EXPECT_EQ(find_ros_package("my_robot", o), dir + "/checkout-main");
  EXPECT_EQ(find_ros_package("plain_pkg", o), dir + "/plain_pkg");
  o.package_paths = {dir + "/checkout-main"};  // the package folder itself
  EXPECT_EQ(find_ros_package("my_robot", o), dir + "/checkout-main");
  EXPECT_EQ(find_ros_package("nowhere", o), "");
  ::setenv("ROS_PACKAGE_PATH", (std::string("/no/such:") + kUrdfModels).c_str(), 1);
  UrdfOptions env;
  const BuiltModel through_env = load_model_file(kUrdfModels + "/ur5/ur5.urdf", env);
  EXPECT_TRUE(through_env.model) << errors_of(through_env);
  ::unsetenv("ROS_PACKAGE_PATH");
  // No package path at all: the URDF's own package (its folder's package.xml) is found from where the file is.
  const BuiltModel own = load_model_file(kUrdfModels + "/ur5/ur5.urdf", UrdfOptions{{}, {}, false});
  EXPECT_TRUE(own.model) << errors_of(own);
  // A copy outside any package: not found, and said so.
  const std::string lone = temp_folder("lone");
  fs::copy_file(kUrdfModels + "/ur5/ur5.urdf", lone + "/ur5.urdf", fs::copy_options::overwrite_existing);
  const BuiltModel none = load_model_file(lone + "/ur5.urdf", UrdfOptions{{}, {}, false});
  ASSERT_FALSE(none.model);
  EXPECT_NE(errors_of(none).find("ur5.urdf: link \"base_link\": visual mesh package://arkin_ur5/meshes/base.stl: "
                                 "package \"arkin_ur5\" not found"),
            std::string::npos)
      << errors_of(none);
}

std::string one_joint_urdf(const std::string& joint) {
  return R"(<robot name="r"><link name="base"/>
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="ja" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  )" + joint +
         "</robot>";
}

TEST(ModelFile, RefusesMimicFloatingPlanarAndClosedChainsByName) {
  const std::pair<std::string, std::string> cases[] = {
      {R"(<joint name="follower" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
           <limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="ja" multiplier="1"/></joint>)",
       "bad.urdf: joint \"follower\": mimic: joints that follow another (mimic of \"ja\") are not supported"},
      {R"(<joint name="free" type="floating"><parent link="a"/><child link="b"/></joint>)",
       "bad.urdf: joint \"free\": type: floating joints are not supported"},
      {R"(<joint name="slide" type="planar"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>)",
       "bad.urdf: joint \"slide\": type: planar joints are not supported"},
      {R"(<joint name="jb" type="fixed"><parent link="a"/><child link="b"/></joint>
          <joint name="loop" type="fixed"><parent link="base"/><child link="b"/></joint>)",
       "closed kinematic chains are not supported"},
  };
  for (const auto& [joint, message] : cases) {
    const BuiltModel built = import_urdf_string(one_joint_urdf(joint), "bad.urdf", "", UrdfOptions{});
    ASSERT_FALSE(built.model) << message;
    EXPECT_NE(errors_of(built).find(message), std::string::npos) << errors_of(built);
  }
  const BuiltModel loop = import_urdf_string(one_joint_urdf(cases[3].first), "bad.urdf", "", UrdfOptions{});
  EXPECT_NE(errors_of(loop).find("link \"b\" is already the child of joint"), std::string::npos) << errors_of(loop);
  const BuiltModel garbage = import_urdf_string(
      "<robot name='x'><link name='a'/><joint name='j' type='revolute'>"
      "<parent link='a'/></joint></robot>",
      "garbage.urdf", "", UrdfOptions{});
  ASSERT_FALSE(garbage.model);
  EXPECT_NE(errors_of(garbage).find("garbage.urdf: not a valid URDF"), std::string::npos);
}

double fk_difference(const RobotModel& a, const RobotModel& b, const JointVector& q) {
  KinData da, db;
  EXPECT_TRUE(forward_kinematics(a, da, q).is_ok());
  EXPECT_TRUE(forward_kinematics(b, db, q).is_ok());
  double worst = (da.T_world_tool.t - db.T_world_tool.t).norm() + (da.T_world_tool.R - db.T_world_tool.R).norm();
  for (std::size_t s = 0; s < a.segments.size(); ++s) {
    worst = std::max(worst, (da.T_world_child[s].t - db.T_world_child[s].t).norm() +
                                (da.T_world_child[s].R - db.T_world_child[s].R).norm());
  }
  return worst;
}

TEST(ModelFile, ConvertedTomlLoadsToTheSameKinematics) {
  const std::string dir = temp_folder("convert");
  for (const char* name : {"ur5/ur5.urdf", "kr6/kr6.urdf"}) {
    const UrdfDescription d = describe_urdf(kUrdfModels + "/" + name, packages());
    ASSERT_TRUE(d.errors.empty()) << d.errors.front();
    const std::string out = dir + "/converted.toml";
    write(out, model_toml_text(d.description, dir));
    const BuiltModel from_toml = load_model(out);
    ASSERT_TRUE(from_toml.model) << name << ": " << errors_of(from_toml);
    const BuiltModel from_urdf = load_model_file(kUrdfModels + "/" + name, packages());
    ASSERT_TRUE(from_urdf.model);
    const RobotModel& a = *from_urdf.model;
    const RobotModel& b = *from_toml.model;
    ASSERT_EQ(a.dof, b.dof);
    ASSERT_EQ(a.segments.size(), b.segments.size());
    EXPECT_EQ(a.closed_form, b.closed_form);
    for (int k = 0; k < 40; ++k) {
      JointVector q = restart_point(a, k + 1);
      EXPECT_LT(fk_difference(a, b, q), 1e-12) << name << " sample " << k;
    }
    for (int i = 0; i < a.dof; ++i) {
      EXPECT_EQ(a.dof_limits[i].lower, b.dof_limits[i].lower);
      EXPECT_EQ(a.dof_limits[i].effort, b.dof_limits[i].effort);
      EXPECT_EQ(a.damping[i], b.damping[i]);
    }
    for (std::size_t i = 0; i < a.bodies.size(); ++i) {
      EXPECT_EQ(a.bodies[i].inertia.mass, b.bodies[i].inertia.mass);
      EXPECT_LT((a.bodies[i].inertia.inertia - b.bodies[i].inertia.inertia).norm(), 1e-15);
      ASSERT_EQ(a.bodies[i].visuals.size(), b.bodies[i].visuals.size()) << a.bodies[i].name;
      for (std::size_t v = 0; v < a.bodies[i].visuals.size(); ++v) {
        EXPECT_EQ(fs::canonical(a.bodies[i].visuals[v].file), fs::canonical(b.bodies[i].visuals[v].file));
        EXPECT_EQ(a.bodies[i].visuals[v].scale, b.bodies[i].visuals[v].scale);
        EXPECT_EQ(a.bodies[i].visuals[v].color, b.bodies[i].visuals[v].color);
        EXPECT_EQ(a.bodies[i].visuals[v].collision_only, b.bodies[i].visuals[v].collision_only);
      }
    }
  }
}

TEST(ModelFile, RpyOfRecoversRotationsIncludingGimbalLock) {
  for (const Eigen::Vector3d& rpy :
       {Eigen::Vector3d(0.3, -1.2, 2.9), Eigen::Vector3d(0.0, 1.5707963267948966, 0.4),
        Eigen::Vector3d(-0.7, -1.5707963267948966, 0.2), Eigen::Vector3d(3.1, 0.0, -3.1)}) {
    const Eigen::Matrix3d R =
        (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    const Eigen::Vector3d back = rpy_of(R);
    const Eigen::Matrix3d R2 =
        (Eigen::AngleAxisd(back.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(back.y(), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(back.x(), Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    EXPECT_LT((R - R2).norm(), 1e-15) << rpy.transpose();
  }
}

TEST(ModelToml, ScaleAndColorKeysAtModelAndVisualLevel) {
  const std::string dir = temp_folder("toml_keys");
  const std::string body = R"(
[[body]]
name = "a"
mass = 1.0
inertia = [0.01, 0.01, 0.01, 0, 0, 0]
visual = { file = "a.stl" }
visuals = [ { box = [0.1, 0.2, 0.3], color = [0, 0, 1] }, { file = "b.dae", scale = [1, 2, 3] }, { sphere = 0.05 } ]

[[joint]]
name = "j"
type = "revolute"
parent = "world"
child = "a"
axis = [0, 0, 1]
limits = { lower = -1, upper = 1 }
)";
  write(dir + "/m.toml", "[robot]\nscale = [0.001, 0.001, 0.001]\ncolor = [1, 0.5, 0]\n" + body);
  const BuiltModel built = load_model(dir + "/m.toml");
  ASSERT_TRUE(built.model) << errors_of(built);
  const std::vector<VisualGeometry>& v = built.model->bodies[0].visuals;
  ASSERT_EQ(v.size(), 4u);  // the single visual joins the list
  EXPECT_EQ(v[0].file, dir + "/a.stl");
  EXPECT_EQ(v[0].scale, Eigen::Vector3d::Constant(0.001));
  EXPECT_FLOAT_EQ(v[0].color[1], 0.5f);
  EXPECT_EQ(v[1].shape, VisualShape::kBox);
  EXPECT_FLOAT_EQ(v[1].color[2], 1.0f);
  EXPECT_EQ(v[2].scale, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(v[3].shape, VisualShape::kSphere);
  write(dir + "/bad.toml", "[robot]\nscale = [1, -1, 1]\n" + body);
  const BuiltModel bad = load_model(dir + "/bad.toml");
  ASSERT_FALSE(bad.model);
  EXPECT_NE(errors_of(bad).find("robot.scale: expected three positive numbers"), std::string::npos) << errors_of(bad);
  // Without the new keys a body keeps its single visual file, as before.
  write(dir + "/plain.toml", std::string(R"(
[[body]]
name = "a"
mass = 1.0
inertia = [0.01, 0.01, 0.01, 0, 0, 0]
visual = { file = "a.wrl" }
[[joint]]
name = "j"
type = "revolute"
parent = "world"
child = "a"
axis = [0, 0, 1]
limits = { lower = -1, upper = 1 }
)"));
  const BuiltModel plain = load_model(dir + "/plain.toml");
  ASSERT_TRUE(plain.model) << errors_of(plain);
  EXPECT_TRUE(plain.model->bodies[0].visuals.empty());
  EXPECT_EQ(plain.model->bodies[0].visual_file, dir + "/a.wrl");
}

}  // namespace
