// `arkin workspace`: the reachable envelope of a robot's tool, sampled over its joint-limit box, printed
// and drawn over the robot at its home pose (q = 0 clamped into the limits).
//
//   arkin workspace --model models/seed_arm.toml [--samples 4000] [--voxel 0.05] [--out envelope.png]
//                   [--pose x y z qw qx qy qz] [--calib cam.yaml]
//
// Samples: the Halton points of the joint-limit box (kinematics/reach_envelope.hpp), so the same command
// prints the same numbers. --pose is T_cam_base (metres, unit quaternion); without it the camera looks at
// the envelope's centre from the front-right, far enough for the whole envelope to fit. Without --calib
// the camera is 640x480, f = 600 px. Points are coloured by height (blue low, red high), translucent.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "base/output_path.hpp"
#include "firmware_like/command_registry.hpp"
#include "firmware_like/commands/model_option.hpp"
#include "firmware_like/commands/number_checks.hpp"
#include "firmware_like/loop/robot_meshes.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/reach_envelope.hpp"
#include "render/overlays.hpp"
#include "render/rasterizer.hpp"
#include "vision/calibration_file.hpp"

namespace arkin_workspace_command {  // named: `arkin` is a unity build (CMakeLists.txt)

using namespace arkin;

struct Options {
  arkin::cli::ModelOption model;
  int samples = 4000;
  double voxel_m = 0.05;
  std::string out;
  std::vector<double> pose;
  std::string calib;
  bool force = false;
};

// Samples without --force, and with it.
constexpr int kMaxSamples = 10'000'000;
constexpr int kMaxForced = 100'000'000;

int fail(const std::string& message) {
  std::fprintf(stderr, "arkin workspace: %s\n", message.c_str());
  return 1;
}

Rgb8 height_colour(double f) {  // 0 blue .. 1 red, through green
  f = std::clamp(f, 0.0, 1.0);
  const auto c = [](double x) { return static_cast<std::uint8_t>(std::clamp(x, 0.0, 1.0) * 255.0); };
  return {c(2.0 * f - 0.5), c(1.5 - std::abs(2.0 * f - 1.0) * 1.5), c(1.5 - 2.0 * f)};
}

int draw_envelope(const Options& o, const kinematics::RobotModel& model, const kinematics::ReachEnvelope& envelope) {
  CameraIntrinsics intrinsics;
  if (!o.calib.empty()) {
    const vision::CalibrationLoad load = vision::load_calibration_file(o.calib);
    if (!load.ok) return fail(load.error);
    intrinsics = load.camera;
  }
  const Expected<render::RenderCamera> camera = render::make_render_camera(intrinsics, 0.02, 50.0);
  if (!camera) return fail(camera.status().message());
  Pose3 T_cam_base;
  if (!o.pose.empty()) {
    if (o.pose.size() != 7) return fail("--pose needs 7 numbers: x y z qw qx qy qz");
    const Eigen::Quaterniond quaternion(o.pose[3], o.pose[4], o.pose[5], o.pose[6]);
    if (!(quaternion.norm() > 1e-9)) return fail("--pose quaternion must not be zero");
    T_cam_base = Pose3::from_quaternion({o.pose[0], o.pose[1], o.pose[2]}, quaternion);
  } else {
    const Eigen::Vector3d centre = 0.5 * (envelope.min + envelope.max);
    const double radius = std::max(0.5 * (envelope.max - envelope.min).norm(), 0.05);
    const double half_fov =
        std::atan(0.5 * std::min(intrinsics.width / intrinsics.fx, intrinsics.height / intrinsics.fy));
    const Eigen::Vector3d direction = Eigen::Vector3d(1.0, -1.2, 0.6).normalized();
    T_cam_base = camera_looking_at(centre + direction * (0.8 * radius / std::sin(half_fov)), centre);
  }

  render::MeshSetBuilder builder;
  const robot_meshes::LoadResult loaded = robot_meshes::load(model, builder, arkin::robot_description::mesh_options());
  for (const std::string& w : loaded.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (!loaded.ok) return fail(loaded.error);
  const render::MeshSet meshes = builder.build();
  const kinematics::JointVector home = model.zero().cwiseMax(model.lower()).cwiseMin(model.upper());
  kinematics::KinData data;
  if (const Status fk = kinematics::forward_kinematics(model, data, home); !fk) {
    return fail(std::string("forward kinematics: ") + fk.message());
  }
  std::vector<Pose3> T_cam_body;
  for (std::size_t b = 0; b < model.bodies.size(); ++b) {
    T_cam_body.push_back(T_cam_base * kinematics::body_pose(model, data, static_cast<int>(b)));
  }

  const int width = intrinsics.width, height = intrinsics.height;
  cv::Mat rgb(height, width, CV_8UC3, cv::Scalar(70, 80, 96));
  ImageView<Rgb8> frame(reinterpret_cast<Rgb8*>(rgb.data), width, height, static_cast<int>(rgb.step / sizeof(Rgb8)));
  render::RasterTarget target(width, height, std::max<std::size_t>(meshes.vertices().size(), 1));
  if (const Status s = target.begin_frame(width, height, camera->far_m); !s) return fail(s.message());
  if (const Status s = render::draw_meshes(meshes, T_cam_body, *camera, render::DrawOptions{}, target, frame); !s) {
    return fail(s.message());
  }
  // The envelope over the robot, no depth test: a translucent cloud shows its extent through the arm.
  const double z_span = std::max(envelope.max.z() - envelope.min.z(), 1e-9);
  int drawn = 0;
  for (const Eigen::Vector3d& p : envelope.points) {
    const Eigen::Vector3d c = T_cam_base * p;
    if (c.z() < camera->near_m) continue;
    const Eigen::Vector2f px = render::project_vertex(*camera, static_cast<float>(c.x()), static_cast<float>(c.y()),
                                                      static_cast<float>(c.z()));
    if (!(px.x() >= 0 && px.y() >= 0 && px.x() < width && px.y() < height)) continue;
    render::fill_rect(frame, static_cast<int>(px.x()) - 1, static_cast<int>(px.y()) - 1, 3, 3,
                      height_colour((p.z() - envelope.min.z()) / z_span), 0.35f);
    ++drawn;
  }
  render::draw_axes(frame, *camera, T_cam_base, 0.08, 2.0f, "base");
  char line[200];
  std::snprintf(line, sizeof line, "%s reach: radial %.3f..%.3f m, z %.3f..%.3f m, %zu samples", model.name.c_str(),
                envelope.radial_min_m, envelope.radial_max_m, envelope.min.z(), envelope.max.z(),
                envelope.points.size());
  render::draw_text(frame, 6, 6, line);
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  if (!cv::imwrite(o.out, bgr)) return fail("cannot write " + o.out);
  std::printf("wrote %s: %dx%d, %d of %zu envelope points in view\n", o.out.c_str(), width, height, drawn,
              envelope.points.size());
  return 0;
}

int run(const Options& o) {
  if (o.samples < 1) return fail("--samples must be a positive count, got " + std::to_string(o.samples));
  if (o.samples > kMaxSamples && !o.force) {
    return fail("--samples " + std::to_string(o.samples) + " is more than " + std::to_string(kMaxSamples) +
                " (24 bytes each, about a microsecond each); give --force for up to " + std::to_string(kMaxForced));
  }
  if (o.samples > kMaxForced) return fail("--samples is limited to " + std::to_string(kMaxForced) + " (2.4 GB)");
  if (!o.out.empty()) {
    if (std::string problem = prepare_output_file(o.out, "the envelope PNG"); !problem.empty()) return fail(problem);
  }
  if (!(o.voxel_m > 0.0)) return fail("--voxel must be a positive length in metres");
  const kinematics::BuiltModel built = o.model.load();
  if (!built.model) return fail(built.error_text());
  const kinematics::RobotModel& model = *built.model;
  const bool progress = o.samples >= 1'000'000 && isatty(STDERR_FILENO) != 0;
  const kinematics::ReachEnvelope envelope =
      kinematics::sample_reach_envelope(model, o.samples, o.voxel_m, [&](double fraction) {
        if (!progress) return;
        std::fprintf(stderr, "\rsampling %3d%%", static_cast<int>(std::lround(fraction * 100)));
        if (fraction >= 1.0) std::fprintf(stderr, "\n");
      });
  std::printf("%s: %d samples of the joint-limit box (Halton), tool frame origin in the base frame\n",
              model.name.c_str(), o.samples);
  std::printf("radial_m min %.4f max %.4f\n", envelope.radial_min_m, envelope.radial_max_m);
  std::printf("distance_m min %.4f max %.4f\n", envelope.distance_min_m, envelope.distance_max_m);
  std::printf("x_m min %.4f max %.4f\ny_m min %.4f max %.4f\nz_m min %.4f max %.4f\n", envelope.min.x(),
              envelope.max.x(), envelope.min.y(), envelope.max.y(), envelope.min.z(), envelope.max.z());
  std::printf("volume_m3 %.5f (%ld voxels of %.3f m)\n", envelope.volume_m3, envelope.occupied_voxels, o.voxel_m);
  return o.out.empty() ? 0 : draw_envelope(o, model, envelope);
}

arkin::cli::Action setup(CLI::App& app) {
  auto o = std::make_shared<Options>();
  arkin::cli::add_model_options(app, o->model, /*check_exists=*/false);
  app.add_option("--samples", o->samples, "joint-limit box samples (Halton), default 4000");
  app.add_option("--voxel", o->voxel_m, "voxel side for the volume estimate (m), default 0.05")
      ->check(arkin::cli::above(0, 10));
  app.add_flag("--force", o->force, "more than 10 million samples (up to 100 million)");
  app.add_option("--out", o->out, "PNG of the envelope over the robot at its home pose");
  app.add_option("--pose", o->pose, "T_cam_base: x y z qw qx qy qz (m, unit quaternion)")->expected(7);
  app.add_option("--calib", o->calib, "camera calibration YAML (OpenCV or ROS camera_info)");
  return [o] { return run(*o); };
}

const bool registered = arkin::cli::register_command(
    {"workspace", "reachable envelope of the tool over the joint limits, printed and drawn to PNG", setup});

}  // namespace arkin_workspace_command
