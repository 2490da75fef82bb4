// The robot's geometry at start-up: a model without visuals (the shipped UR5, PUMA 560, Panda) is drawn as
// its link capsules, which follow the arm (each rigid in the frame it is tagged with) and cover the image
// where the links are; primitives, scale, origin and colour of VisualGeometry land where they should; a
// missing mesh or a format the core does not read is an error naming the body and the file.
#include "firmware_like/loop/robot_meshes.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "firmware_like/loop/loop_setup.hpp"
#include "firmware_like/scene/scene.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/model_toml.hpp"
#include "render/rasterizer.hpp"
#include "render/render_camera.hpp"
#include "render/vrml_loader.hpp"

namespace {

using namespace arkin;
namespace km = arkin::kinematics;

const std::string kModels = std::string(ARKIN_SOURCE_DIR) + "/models/";

km::RobotModel load(const std::string& name) {
  km::BuiltModel built = km::load_model(kModels + name);
  EXPECT_TRUE(built.model) << built.error_text();
  return std::move(*built.model);
}

struct Drawn {
  render::RenderStats stats;
  int covered = 0;
  int min_x = 1 << 30, max_x = -1, min_y = 1 << 30, max_y = -1;
};

// Draws `meshes` at q with the camera 2.5 m in front of the base (looking along the base's -x... +y axis).
Drawn draw(const km::RobotModel& model, const render::MeshSet& meshes, const km::JointVector& q) {
  km::KinData data;
  EXPECT_TRUE(km::forward_kinematics(model, data, q).is_ok());
  // Camera looking at the base origin from 2.5 m along -y (x right, y down = -z of the base, z forward = +y).
  Pose3 T_cam_base;
  T_cam_base.R << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  T_cam_base.t = Eigen::Vector3d(0.0, 0.3, 2.5);
  std::vector<Pose3> T_cam_body;
  for (std::size_t b = 0; b < model.bodies.size(); ++b) {
    T_cam_body.push_back(T_cam_base * km::body_pose(model, data, static_cast<int>(b)));
  }
  CameraIntrinsics intrinsics;  // 640 x 480, f = 600
  const auto camera = render::make_render_camera(intrinsics, 0.02, 50.0);
  EXPECT_TRUE(camera);
  std::vector<Rgb8> pixels(640 * 480, Rgb8{0, 0, 0});
  render::RasterTarget target(640, 480, meshes.vertices().size() + 1);
  EXPECT_TRUE(target.begin_frame(640, 480, camera->far_m).is_ok());
  Drawn out;
  EXPECT_TRUE(render::draw_meshes(meshes, T_cam_body, *camera, render::DrawOptions{}, target,
                                  ImageView<Rgb8>(pixels.data(), 640, 480), &out.stats)
                  .is_ok());
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) {
      const Rgb8& p = pixels[static_cast<std::size_t>(y * 640 + x)];
      if (p.r == 0 && p.g == 0 && p.b == 0) continue;
      ++out.covered;
      out.min_x = std::min(out.min_x, x), out.max_x = std::max(out.max_x, x);
      out.min_y = std::min(out.min_y, y), out.max_y = std::max(out.max_y, y);
    }
  }
  return out;
}

TEST(RobotMeshes, ModelsWithoutVisualsAreDrawnAsTheirLinkCapsules) {
  for (const char* name : {"ur5.toml", "puma560.toml", "panda.toml"}) {
    const km::RobotModel model = load(name);
    render::MeshSetBuilder builder;
    const robot_meshes::LoadResult r = robot_meshes::load(model, builder);
    ASSERT_TRUE(r.ok) << name << ": " << r.error;
    EXPECT_TRUE(r.drawn_as_proxies) << name;
    const render::MeshSet meshes = builder.build();
    EXPECT_GT(meshes.triangles().size(), 500u) << name;
    const Drawn d = draw(model, meshes, model.mid_limits());
    EXPECT_GT(d.stats.triangles_drawn, 200u) << name;
    // A capsule of 0.04 m at 2.5 m is about 19 px wide; the arm spans a few tenths of a metre.
    EXPECT_GT(d.covered, 3000) << name;
    EXPECT_GT(std::max(d.max_x - d.min_x, d.max_y - d.min_y), 100) << name;  // ~0.8 m of arm: ~200 px
  }
}

TEST(RobotMeshes, CapsulesFollowTheLinksAtEveryConfiguration) {
  // Each capsule is tagged with a body in whose frame its ends do not move: at any q, the drawn tool end of
  // the last link sits at the tool (the picture of the arm tip moves with FK).
  const km::RobotModel model = load("ur5.toml");
  render::MeshSetBuilder builder;
  ASSERT_TRUE(robot_meshes::load(model, builder).ok);
  const render::MeshSet meshes = builder.build();
  for (const double f : {0.2, 0.5, 0.8}) {
    km::JointVector q(model.dof);
    for (int i = 0; i < model.dof; ++i)
      q[i] = model.lower()[i] + f * (model.upper()[i] - model.lower()[i]) * 0.4 + 0.3 * i;
    km::KinData data;
    ASSERT_TRUE(km::forward_kinematics(model, data, q).is_ok());
    // Every capsule vertex, placed by its body's pose, lies within radius + tessellation slack of some link
    // segment's world position at this q.
    const km::LinkProxies proxies = km::make_link_proxies(model);
    for (const render::Mesh& mesh : meshes.meshes()) {
      const Pose3 T = km::body_pose(model, data, mesh.body);
      for (std::uint32_t v = mesh.first_vertex; v < mesh.first_vertex + mesh.vertex_count; ++v) {
        const float* p = meshes.vertices()[v].position;
        const Eigen::Vector3d w = T.R * Eigen::Vector3d(p[0], p[1], p[2]) + T.t;
        double nearest = 1e9;
        for (int k = 0; k < proxies.count; ++k) {
          const Eigen::Vector3d a = proxies.proxies[k].a.in_world(data), b = proxies.proxies[k].b.in_world(data);
          const double t =
              (b - a).squaredNorm() > 0 ? std::clamp((w - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0) : 0;
          nearest = std::min(nearest, (w - (a + t * (b - a))).norm());
        }
        ASSERT_LE(nearest, 0.04 + 1e-4) << "mesh of body " << mesh.body << " at f " << f;
      }
    }
  }
}

TEST(RobotMeshes, PrimitivesScaleOriginAndColourArePlaced) {
  km::RobotModel model = load("ur5.toml");
  km::VisualGeometry box;
  box.shape = km::VisualShape::kBox;
  box.size = Eigen::Vector3d(0.1, 0.2, 0.3);
  box.T_body_visual.t = Eigen::Vector3d(1.0, 0.0, 0.0);
  box.scale = Eigen::Vector3d(2.0, 1.0, 1.0);
  box.color = {1.0f, 0.0f, 0.0f};
  box.has_color = true;
  km::VisualGeometry cylinder;
  cylinder.shape = km::VisualShape::kCylinder;
  cylinder.size = Eigen::Vector3d(0.05, 0.4, 0.0);  // along z, as URDF
  model.bodies[1].visuals = {box, cylinder};
  render::MeshSetBuilder builder;
  const robot_meshes::LoadResult r = robot_meshes::load(model, builder);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_FALSE(r.drawn_as_proxies);
  const render::MeshSet meshes = builder.build();
  ASSERT_EQ(meshes.meshes().size(), 2u);
  const render::Mesh& b = meshes.meshes()[0];
  EXPECT_EQ(b.body, 1);
  EXPECT_NEAR(b.bounds_min[0], 0.9f, 1e-6);
  EXPECT_NEAR(b.bounds_max[0], 1.1f, 1e-6);
  EXPECT_NEAR(b.bounds_max[2], 0.15f, 1e-6);
  EXPECT_EQ(meshes.vertices()[b.first_vertex].color[0], 1.0f);
  const render::Mesh& c = meshes.meshes()[1];
  EXPECT_NEAR(c.bounds_max[2], 0.2f, 1e-6);
  EXPECT_NEAR(c.bounds_max[1], 0.05f, 1e-3);
  ASSERT_FALSE(r.body_bounds[1].empty);
  EXPECT_NEAR(r.body_bounds[1].max.x(), 1.1, 1e-6);
}

// A VRML visual with DEF/USE keeps its instances through the visual's origin and scale: one stored gear, 202 drawn.
TEST(RobotMeshes, InstancedVrmlVisualKeepsItsInstancesPlaced) {
  km::RobotModel model = load("ur5.toml");
  km::VisualGeometry part;
  part.file = std::string(ARKIN_SOURCE_DIR) + "/tests/render/data/cad_corpus/heavy_use.wrl";
  part.T_body_visual.t = Eigen::Vector3d(1.0, 0.0, 0.0);
  part.scale = Eigen::Vector3d(0.5, 0.5, 0.5);
  model.bodies[1].visuals = {part};
  render::MeshSetBuilder builder;
  const robot_meshes::LoadResult r = robot_meshes::load(model, builder);
  ASSERT_TRUE(r.ok) << r.error;
  const render::MeshSet meshes = builder.build();
  ASSERT_EQ(meshes.meshes().size(), 1u);
  EXPECT_EQ(meshes.triangles().size(), 796u);
  EXPECT_EQ(meshes.instances().size(), 202u);
  EXPECT_EQ(meshes.drawn_triangle_count(), 202u * 796u);
  // Every instance's box (its mesh's bounds through its transform), against the file's own read directly: halved
  // and moved 1 m in x.
  auto instance_boxes = [](const render::MeshSet& set) {
    Eigen::AlignedBox3d box;
    for (const render::MeshInstance& inst : set.instances()) {
      const render::Mesh& m = set.meshes()[inst.mesh];
      const Eigen::Matrix3d A =
          Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(inst.linear).cast<double>();
      const Eigen::Vector3d a(inst.translation[0], inst.translation[1], inst.translation[2]);
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d p(c & 1 ? m.bounds_max[0] : m.bounds_min[0], c & 2 ? m.bounds_max[1] : m.bounds_min[1],
                                c & 4 ? m.bounds_max[2] : m.bounds_min[2]);
        box.extend(A * p + a);
      }
    }
    return box;
  };
  render::MeshSetBuilder direct;
  ASSERT_TRUE(render::load_vrml_file(part.file, direct).ok);
  const Eigen::AlignedBox3d file_box = instance_boxes(direct.build());
  const Eigen::AlignedBox3d box = instance_boxes(meshes);
  for (int axis = 0; axis < 3; ++axis) {
    const double shift = axis == 0 ? 1.0 : 0.0;
    EXPECT_NEAR(box.min()[axis], shift + 0.5 * file_box.min()[axis], 1e-5) << axis;
    EXPECT_NEAR(box.max()[axis], shift + 0.5 * file_box.max()[axis], 1e-5) << axis;
  }
  EXPECT_NEAR(box.min().x(), 1.0 + 0.5 * (-0.2 - 0.02), 1e-5);  // the red gear, unturned, at x -0.2
  for (const render::MeshInstance& inst : meshes.instances()) EXPECT_EQ(inst.body, 1);
  EXPECT_TRUE(meshes.instances()[200].mirrored);
  ASSERT_FALSE(r.body_bounds[1].empty);
  EXPECT_NEAR(r.body_bounds[1].max.y(), box.max().y(), 1e-5);
}

TEST(RobotMeshes, CollisionMeshesAreNotDrawnButBoundTheirBody) {
  km::RobotModel model = load("ur5.toml");
  km::VisualGeometry collision;
  collision.file = kModels + "urdf/ur5/meshes/wrist_2.stl";  // cylinders r 0.035/0.036, z 0..0.09465
  collision.collision_only = true;
  model.bodies[4].visuals = {collision};
  render::MeshSetBuilder builder;
  const robot_meshes::LoadResult r = robot_meshes::load(model, builder);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.drawn_as_proxies);  // nothing else to draw: the capsules are
  ASSERT_FALSE(r.body_bounds[4].empty);
  EXPECT_NEAR(r.body_bounds[4].min.z(), 0.0, 1e-6);
  EXPECT_NEAR(r.body_bounds[4].max.z(), 0.09465 + 0.036, 1e-3);
  EXPECT_NEAR(r.body_bounds[4].max.y(), 0.05, 1e-6);
}

TEST(RobotMeshes, MissingFilesAndUnreadFormatsNameTheBody) {
  km::RobotModel model = load("ur5.toml");
  km::VisualGeometry mesh;
  mesh.file = "/no/such/upper_arm.stl";
  mesh.where = "robot.urdf: link \"upper_arm\"";
  model.bodies[2].visuals = {mesh};
  render::MeshSetBuilder builder;
  robot_meshes::LoadResult r = robot_meshes::load(model, builder);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("robot.urdf: link \"upper_arm\": visual: /no/such/upper_arm.stl"), std::string::npos)
      << r.error;
  model.bodies[2].visuals[0].file = "/no/such/upper_arm.dae";
  render::MeshSetBuilder second;
  r = robot_meshes::load(model, second);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find(".dae meshes are read through assimp"), std::string::npos) << r.error;
}

}  // namespace

namespace {

using namespace arkin;

const char* kUrdfScene =
    "[[markers]]\nfamily = \"tag36h11\"\nid = 0\nsize_m = 0.05\nrole = \"base\"\n[[markers]]\nfamily = "
    "\"tag36h11\"\nid = 1\nsize_m = 0.05\nrole = \"sensor\"\n[robot]\nmodel = \"urdf/ur5/ur5.urdf\"\n"
    "package_paths = [\"urdf\"]\n";

std::vector<std::string> g_package_paths_seen;

// Stands in for the host's URDF loader: records what the loop passed and loads the UR5 TOML.
km::BuiltModel recording_loader(const std::string& path, const std::vector<std::string>& package_paths) {
  g_package_paths_seen = package_paths;
  (void)path;
  return km::load_model(kModels + "ur5.toml");
}

TEST(LoopRobotLoaders, TheCoreRefusesUrdfAndTheHostLoaderIsUsedWhenGiven) {
  scene::LoadResult loaded = scene::load_scene_from_string(kUrdfScene, "urdf_scene.toml", kModels);
  ASSERT_TRUE(loaded.scene) << loaded.errors;
  ASSERT_EQ(loaded.scene->robot_package_paths.size(), 1u);
  EXPECT_EQ(loaded.scene->robot_package_paths[0], kModels + "urdf");
  const loop::SetupResult core = loop::build_pipeline(*loaded.scene);
  EXPECT_FALSE(core.resources);
  EXPECT_NE(core.error.find("robot.model: this build reads TOML models only"), std::string::npos) << core.error;

  loop::RobotLoaders loaders;
  loaders.model = &recording_loader;
  const loop::SetupResult host = loop::build_pipeline(*loaded.scene, loaders);
  ASSERT_TRUE(host.resources) << host.error;
  EXPECT_EQ(host.resources->robot.dof, 6);
  EXPECT_EQ(g_package_paths_seen, loaded.scene->robot_package_paths);
  EXPECT_GT(host.resources->meshes.triangles().size(), 500u);  // the UR5's capsules
}

}  // namespace
