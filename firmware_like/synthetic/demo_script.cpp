#include "firmware_like/synthetic/demo_script.hpp"

#include <cmath>
#include <numbers>

namespace arkin::demo {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::Matrix3d tool_down(double tilt_x, double tilt_y) {
  // Tool z pointing down (into the table), tool x towards the base (a natural grip for the seed arm: its
  // wrist roll stays near zero instead of near +-pi, well inside the drives' range), tilted about the base
  // x and y axes.
  return (Eigen::AngleAxisd(tilt_y, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(tilt_x, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

double smoothstep(double a, double b, double t) {
  const double x = std::clamp((t - a) / (b - a), 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

}  // namespace

Pose3 demo_camera_from_table() noexcept {
  // Camera 1.0 m from the base, 50 degrees down, looking at a point 0.1 m in front of the base.
  const double elevation = 50.0 * kPi / 180.0;
  const Eigen::Vector3d look_at(0.15, 0.0, 0.15);
  const Eigen::Vector3d eye = look_at + Eigen::Vector3d(-std::cos(elevation), -0.25, std::sin(elevation)).normalized();
  return camera_looking_at(eye, look_at);
}

ScriptedFrame demo_script(double t_seconds, double reach_m) noexcept {
  ScriptedFrame frame;
  const double t = std::fmod(std::max(t_seconds, 0.0), kCycleSeconds);
  const Pose3 T_cam_table = demo_camera_from_table();
  // Marker 0 at the table origin: the base. The base frame is the marker frame (z up).
  frame.T_cam_marker0 = T_cam_table;

  const double h = 0.35 * reach_m;
  // Every phase starts where the previous one ended (the home point), so the only jump is the scripted one.
  const Eigen::Vector3d home(0.5 * reach_m, 0.0, h);
  Eigen::Vector3d p = home;
  Eigen::Matrix3d R = tool_down(0.0, 0.0);
  if (t < 6.0 || t >= 19.0) {
    // A circle through the home point, clear of the base axis (q1 stays within about +-40 degrees).
    const double a = t < 6.0 ? 2.0 * kPi * t / 6.0 : 2.0 * kPi * (t - 19.0) / 5.0;
    frame.phase = "circle";
    p = Eigen::Vector3d(0.3 * reach_m + 0.2 * reach_m * std::cos(a), 0.2 * reach_m * std::sin(a),
                        h + 0.08 * reach_m * std::sin(2 * a));
  } else if (t < 9.0) {
    const double a = 2.0 * kPi * (t - 6.0) / 3.0;
    frame.phase = "figure-eight";
    p = home + Eigen::Vector3d(0.15 * reach_m * std::sin(2 * a), 0.3 * reach_m * std::sin(a), 0.0);
    R = tool_down(0.35 * std::sin(2 * a), 0.35 * std::sin(a));
  } else if (t < 12.0) {
    // Out of reach away from the camera and slightly up, and back: smooth in, hold, smooth out. The far
    // point is chosen to stay in the picture (sideways the marker leaves the view before the reach).
    const double out = smoothstep(9.0, 10.2, t) * (1.0 - smoothstep(10.8, 12.0, t));
    frame.phase = "unreachable excursion";
    const Eigen::Vector3d far(1.03 * reach_m, 0.0, 0.5 * reach_m);
    p = home + out * (far - home);
    frame.target_reachable = p.norm() < 0.95 * reach_m;
  } else if (t < 16.0) {
    frame.phase = t < 14.0 ? "marker 1 occluded" : (t < 14.1 ? "jump" : "tracking");
    frame.marker1_visible = t >= 14.0;
  } else if (t < 17.0) {
    frame.phase = "marker 0 occluded";
    p = home + Eigen::Vector3d(0.0, -0.2 * reach_m * smoothstep(16.0, 17.0, t), 0.0);
    frame.marker0_visible = false;
  } else {
    // Over the top of the base and back home: the wrist centre passes close to axis 1 (the shoulder
    // singularity), where q1 must turn fast.
    const double s = smoothstep(17.0, 19.0, t);
    frame.phase = "through the singular pose";
    const double over = std::sin(kPi * s);
    p = home + Eigen::Vector3d(-0.5 * reach_m * over, -0.2 * reach_m * (1.0 - s), 0.25 * reach_m * over);
  }
  frame.T_base_target = Pose3{R, p};
  // Marker 1 faces up to the camera with the tool point 2 cm above its face (the scene's ee_target frame
  // is T_marker1_ee = translation (0, 0, 0.02) with a 180 degree flip about x: tool z points down).
  const Pose3 T_marker1_ee{Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix(),
                           Eigen::Vector3d(0.0, 0.0, 0.02)};
  const Pose3 T_base_marker1 = frame.T_base_target * T_marker1_ee.inverse();
  frame.T_cam_marker1 = frame.T_cam_marker0 * T_base_marker1;
  if (t >= 14.0 && t < 14.1) {
    // The mis-detection: marker 1 reported 35 cm off for ~6 frames.
    frame.T_cam_marker1.t += frame.T_cam_marker0.R * Eigen::Vector3d(0.0, 0.35, 0.0);
  }
  return frame;
}

}  // namespace arkin::demo
