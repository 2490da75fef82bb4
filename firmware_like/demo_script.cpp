#include "firmware_like/demo_script.hpp"

#include <cmath>
#include <numbers>

namespace arkin::demo {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::Matrix3d tool_down(double tilt_x, double tilt_y) {
  // Tool z pointing down (into the table), tilted about the base x and y axes.
  return (Eigen::AngleAxisd(tilt_y, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(tilt_x, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()))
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
  const Eigen::Vector3d forward = (look_at - eye).normalized();                        // camera z
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();  // camera x
  const Eigen::Vector3d down = forward.cross(right);                                   // camera y
  Pose3 T_table_cam;
  T_table_cam.R.col(0) = right;
  T_table_cam.R.col(1) = down;
  T_table_cam.R.col(2) = forward;
  T_table_cam.t = eye;
  return T_table_cam.inverse();
}

ScriptedFrame demo_script(double t_seconds, double reach_m) noexcept {
  ScriptedFrame frame;
  const double t = std::fmod(std::max(t_seconds, 0.0), kCycleSeconds);
  const Pose3 T_cam_table = demo_camera_from_table();
  // Marker 0 at the table origin: the base. The base frame is the marker frame (z up).
  frame.T_cam_marker0 = T_cam_table;

  const double r = 0.55 * reach_m;
  const double h = 0.35 * reach_m;
  Eigen::Vector3d p(r, 0.0, h);
  Eigen::Matrix3d R = tool_down(0.0, 0.0);
  if (t < 6.0 || t >= 19.0) {
    const double a = 2.0 * kPi * t / 6.0;
    frame.phase = "circle";
    p = Eigen::Vector3d(r * std::cos(a) * 0.6 + 0.3 * reach_m, r * std::sin(a) * 0.6,
                        h + 0.1 * reach_m * std::sin(2 * a));
  } else if (t < 9.0) {
    const double a = 2.0 * kPi * (t - 6.0) / 3.0;
    frame.phase = "figure-eight";
    p = Eigen::Vector3d(0.5 * reach_m + 0.15 * reach_m * std::sin(2 * a), 0.3 * reach_m * std::sin(a), h);
    R = tool_down(0.35 * std::sin(a), 0.35 * std::cos(a));
  } else if (t < 12.0) {
    // Out to 1.6x the reach and back: smooth in, hold, smooth out.
    const double out = smoothstep(9.0, 10.2, t) * (1.0 - smoothstep(10.8, 12.0, t));
    frame.phase = "unreachable excursion";
    p = Eigen::Vector3d(0.5 * reach_m + out * 1.1 * reach_m, 0.1 * reach_m, h);
    frame.target_reachable = p.norm() < 0.95 * reach_m;
  } else if (t < 16.0) {
    frame.phase = t < 14.0 ? "marker 1 occluded" : (t < 14.1 ? "jump" : "tracking");
    p = Eigen::Vector3d(0.5 * reach_m, 0.1 * reach_m, h);
    frame.marker1_visible = t >= 14.0;
  } else if (t < 17.0) {
    frame.phase = "marker 0 occluded";
    p = Eigen::Vector3d(0.5 * reach_m, 0.1 * reach_m - 0.2 * reach_m * (t - 16.0), h);
    frame.marker0_visible = false;
  } else {
    // Straight over the base: the wrist centre crosses the base axis (shoulder singularity).
    const double s = (t - 17.0) / 2.0;
    frame.phase = "through the singular pose";
    p = Eigen::Vector3d(0.3 * reach_m * (1.0 - 2.0 * s), 0.02 * reach_m, 0.6 * reach_m);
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
