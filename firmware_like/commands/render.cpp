// `arkin render`: one frame of the robot (or a VRML/STL file) rendered into a camera image, to PNG.
//
//   arkin render --model models/seed_arm.toml --q 0 0.5 -0.8 0 0.6 0 --calib cam.yaml
//                --pose x y z qw qx qy qz [--background img.png] [--wireframe] [--alpha A] --out out.png
//   arkin render --mesh part.wrl|part.stl ...            (no robot model: one body at the pose)
//
// --pose is T_cam_base (metres, unit quaternion). Without --calib the camera is 640x480, f = 600 px.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "firmware_like/command_registry.hpp"
#include "firmware_like/commands/model_option.hpp"
#include "firmware_like/commands/number_checks.hpp"
#include "firmware_like/loop/robot_meshes.hpp"
#include "hal/camera/image_file.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "render/overlays.hpp"
#include "render/rasterizer.hpp"
#include "render/scene_extent.hpp"
#include "render/stl_loader.hpp"
#include "render/vrml_loader.hpp"
#include "vision/calibration_file.hpp"

namespace arkin_render_command {  // named: `arkin` is a unity build (CMakeLists.txt)

using namespace arkin;
using namespace arkin::render;

struct Options {
  arkin::cli::ModelOption model;
  std::vector<double> q;
  std::string mesh;
  std::string calib;
  std::vector<double> pose;
  std::string background;
  bool wireframe = false;
  double alpha = 1.0;
  bool flat = false;
  double scale = 1.0;
  std::string out;
};

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

int fail(const std::string& message) {
  std::fprintf(stderr, "arkin render: %s\n", message.c_str());
  return 1;
}

int run(const Options& o) {
  CameraIntrinsics intrinsics;
  if (!o.calib.empty()) {
    const vision::CalibrationLoad load = vision::load_calibration_file(o.calib);
    if (!load.ok) {
      return fail(load.error);
    }
    intrinsics = load.camera;
  }
  if (o.pose.size() != 7) {
    return fail("--pose needs 7 numbers: x y z qw qx qy qz");
  }
  const Eigen::Quaterniond quaternion(o.pose[3], o.pose[4], o.pose[5], o.pose[6]);
  if (!(quaternion.norm() > 1e-9)) {
    return fail("--pose quaternion must not be zero");
  }
  const Pose3 T_cam_base = Pose3::from_quaternion({o.pose[0], o.pose[1], o.pose[2]}, quaternion);

  MeshSetBuilder builder;
  std::vector<Pose3> T_cam_body;
  std::vector<std::pair<std::string, Pose3>> frames_to_mark = {{"base", T_cam_base}};
  std::string status_line;
  if (!o.model.path.empty() && o.scale != 1.0) {
    return fail(
        "--scale applies to --mesh; a model's units are its own `scale` (TOML [robot] / visual, URDF <mesh scale>)");
  }
  if (!o.model.path.empty()) {
    const kinematics::BuiltModel built = o.model.load();
    if (!built.model) {
      return fail(built.error_text());
    }
    const kinematics::RobotModel& model = *built.model;
    if (static_cast<int>(o.q.size()) != model.dof) {
      return fail("--q needs " + std::to_string(model.dof) + " joint values for " + model.name + ", got " +
                  std::to_string(o.q.size()));
    }
    kinematics::JointVector q = model.zero();
    for (int i = 0; i < model.dof; ++i) {
      q[i] = o.q[static_cast<std::size_t>(i)];
    }
    kinematics::KinData data;
    const Status fk = kinematics::forward_kinematics(model, data, q);
    if (!fk) {
      return fail(std::string("forward kinematics: ") + fk.message());
    }
    for (std::size_t b = 0; b < model.bodies.size(); ++b) {
      T_cam_body.push_back(T_cam_base * kinematics::body_pose(model, data, static_cast<int>(b)));
    }
    const robot_meshes::LoadResult loaded =
        robot_meshes::load(model, builder, arkin::robot_description::mesh_options());
    for (const std::string& w : loaded.warnings) {
      std::fprintf(stderr, "warning: %s\n", w.c_str());
    }
    if (!loaded.ok) {
      return fail(loaded.error);
    }
    frames_to_mark.emplace_back("tool", T_cam_base * data.T_world_tool);
    char line[160];
    int n = std::snprintf(line, sizeof line, "%s q:", model.name.c_str());
    for (int i = 0; i < model.dof && n > 0 && n < static_cast<int>(sizeof line) - 8; ++i) {
      n += std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n), " %.2f", q[i]);
    }
    status_line = line;
  } else if (!o.mesh.empty()) {
    const bool vrml = ends_with(o.mesh, ".wrl") || ends_with(o.mesh, ".WRL") || ends_with(o.mesh, ".vrml");
    const bool stl = ends_with(o.mesh, ".stl") || ends_with(o.mesh, ".STL");
    if (!stl && !vrml && o.scale != 1.0) {
      return fail("--scale is available for VRML and STL files (COLLADA carries its own unit)");
    }
    StlOptions stl_options;
    stl_options.scale = static_cast<float>(o.scale);
    LoadReport r = stl    ? load_stl_file(o.mesh, builder, stl_options)
                   : vrml ? load_vrml_file(o.mesh, builder, 0, Pose3::identity(), o.scale)
                          : arkin::robot_description::load_other_mesh(o.mesh, builder, 0);  // .dae, .obj: assimp
    for (const std::string& w : r.warnings) {
      std::fprintf(stderr, "warning: %s\n", w.c_str());
    }
    if (!r.ok) {
      return fail(r.error);
    }
    T_cam_body.push_back(T_cam_base);
    status_line = o.mesh;
  } else {
    return fail("give --model M (with --q) or --mesh file.wrl|.stl|.dae|.obj");
  }
  const MeshSet meshes = builder.build();

  // Units: a model over 20 m or under 1 cm is most likely in other units than metres.
  const SceneExtent extent = scene_extent(meshes, T_cam_body);
  const NearFar planes = near_far_for(extent);
  if (extent.size_m > 20.0) {
    std::fprintf(stderr,
                 "warning: the model spans %.4g m: is it in millimetres? (--mesh: --scale 0.001; a model: its scale)\n",
                 extent.size_m);
  } else if (meshes.drawn_triangle_count() > 0 && extent.size_m < 0.01) {
    std::fprintf(stderr, "warning: the model spans %.4g m: is it in metres? (--mesh: --scale; a model: its scale)\n",
                 extent.size_m);
  }
  // Near and far planes from the scene's extent (they were 0.02 and 50 m whatever the model).
  const double near_m = planes.near_m, far_m = planes.far_m;
  const Expected<RenderCamera> camera = make_render_camera(intrinsics, near_m, far_m);
  if (!camera) {
    return fail(camera.status().message());
  }

  const int width = intrinsics.width, height = intrinsics.height;
  cv::Mat rgb(height, width, CV_8UC3, cv::Scalar(70, 80, 96));
  if (!o.background.empty()) {
    std::string problem;
    const cv::Mat bgr = arkin::hal::read_image(o.background, cv::IMREAD_COLOR, problem);
    if (bgr.empty()) {
      return fail("--background: " + problem);
    }
    if (bgr.cols != width || bgr.rows != height) {
      return fail("background is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + " but the camera is " +
                  std::to_string(width) + "x" + std::to_string(height));
    }
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  }
  ImageView<Rgb8> frame(reinterpret_cast<Rgb8*>(rgb.data), width, height, static_cast<int>(rgb.step / sizeof(Rgb8)));
  RasterTarget target(width, height, std::max<std::size_t>(meshes.vertices().size(), 1));
  if (const Status s = target.begin_frame(width, height, camera->far_m); !s) {
    return fail(s.message());
  }
  DrawOptions options;
  options.wireframe = o.wireframe;
  options.alpha = static_cast<float>(o.alpha);
  options.shading = o.flat ? Shading::kFlat : Shading::kGouraud;
  RenderStats stats;
  const cv::Mat before = rgb.clone();
  if (const Status s = draw_meshes(meshes, T_cam_body, *camera, options, target, frame, &stats); !s) {
    return fail(s.message());
  }
  // Where the robot landed in the image (before the axes and text go on top): tests check it is plausible.
  cv::Mat changed;
  cv::compare(before.reshape(1), rgb.reshape(1), changed, cv::CMP_NE);
  changed = changed.reshape(3);
  cv::Mat any_channel;
  cv::transform(changed, any_channel, cv::Matx13f(1, 1, 1));
  const cv::Rect box = cv::boundingRect(any_channel);
  const int robot_pixels = cv::countNonZero(any_channel);
  for (const auto& [name, pose] : frames_to_mark) {
    draw_axes(frame, *camera, pose, 0.08, 2.0f, name);
  }
  draw_text(frame, 6, 6, status_line);
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  if (!cv::imwrite(o.out, bgr)) {
    return fail("cannot write " + o.out);
  }
  if (stats.triangles_drawn == 0) {
    if (meshes.triangles().empty()) {
      std::fprintf(stderr, "warning: nothing was drawn: the model has no triangles\n");
    } else {
      std::fprintf(stderr,
                   "warning: nothing was drawn: %zu triangles, all outside the view (the model spans %.4g m, camera "
                   "z %.4g..%.4g m; check --pose and the units)\n",
                   meshes.drawn_triangle_count(), extent.size_m, extent.nearest_z, extent.farthest_z);
    }
  }
  std::printf(
      "wrote %s: %dx%d, %zu triangles, %u drawn, %llu pixels; mesh store %.2f MB (%zu triangles stored, %zu "
      "instances), "
      "near %.3g m, far %.4g m\n",
      o.out.c_str(), width, height, meshes.drawn_triangle_count(), stats.triangles_drawn,
      static_cast<unsigned long long>(stats.pixels_written), static_cast<double>(meshes.memory_bytes()) / 1e6,
      meshes.triangles().size(), meshes.instances().size(), near_m, far_m);
  std::printf("robot %d pixels, box x %d..%d y %d..%d\n", robot_pixels, box.x, box.x + box.width - 1, box.y,
              box.y + box.height - 1);
  return 0;
}

arkin::cli::Action setup(CLI::App& app) {
  auto o = std::make_shared<Options>();
  app.add_option("--model", o->model.path,
                 "robot model (.toml or URDF); bodies' visuals are drawn, or their link capsules when it has none");
  arkin::cli::add_package_path_option(app, o->model);
  app.add_option("--q", o->q, "joint values (rad | m), model DOF order")->expected(1, 32);
  app.add_option("--mesh", o->mesh, "a single mesh file (VRML97, STL, COLLADA, OBJ) instead of a model");
  app.add_option("--calib", o->calib, "camera calibration YAML (OpenCV or ROS camera_info)");
  app.add_option("--pose", o->pose, "T_cam_base: x y z qw qx qy qz (m, unit quaternion)")->expected(7)->required();
  app.add_option("--background", o->background, "camera image to draw into (size of the calibration)");
  app.add_flag("--wireframe", o->wireframe, "edges only");
  app.add_flag("--flat", o->flat, "flat shading (default Gouraud)");
  app.add_option("--scale", o->scale, "--mesh units to metres (0.001: a file in millimetres)")
      ->check(arkin::cli::above(0, 1e6));
  app.add_option("--alpha", o->alpha, "opacity 0..1 (ghost robot below 1)")->check(arkin::cli::between(0.0, 1.0));
  app.add_option("--out", o->out, "output PNG")->required();
  return [o] { return run(*o); };
}

const bool registered =
    arkin::cli::register_command({"render", "render the robot (or a mesh) into a camera image, to PNG", setup});

}  // namespace arkin_render_command
