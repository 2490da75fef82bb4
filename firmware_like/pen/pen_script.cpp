#include "firmware_like/pen/pen_script.hpp"

#include <algorithm>
#include <cmath>

namespace arkin::pen {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// The pen at rest: stick vertical (marker y = world +z), the marker's face turned to the camera (marker z = world -y).
Eigen::Matrix3d rest_orientation() noexcept {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(1, 0, 0);
  R.col(1) = Eigen::Vector3d(0, 0, 1);
  R.col(2) = Eigen::Vector3d(0, -1, 0);
  return R;
}

Pose3 pen_with_tip_at(const PenWorld& w, const Eigen::Matrix3d& R_world_pen, const Eigen::Vector3d& tip_world) {
  return {R_world_pen, tip_world - R_world_pen * w.tip_pen};
}

double smooth(double s) noexcept {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

}  // namespace

PenWorld pen_world(PickVariant variant) noexcept {
  PenWorld w;
  // Camera 0.45 m from the work area, looking down at ~45 degrees along world +y (OpenCV axes: x right, y down).
  const Eigen::Vector3d target(0.05, 0.08, 0.03);
  const Eigen::Vector3d eye = target + Eigen::Vector3d(0.0, -0.32, 0.32);
  w.T_cam_world = camera_looking_at(eye, target);
  // The flange frame: 9 cm right of the world marker, turned 25 degrees about z, raised 2 cm (a plate on the table).
  w.T_world_flange = Pose3::from_axis_angle(Eigen::Vector3d::UnitZ(), 25.0 * kDeg, Eigen::Vector3d(0.09, 0.07, 0.02));
  const Eigen::Vector3d ex = w.T_world_flange.R.col(0), ey = w.T_world_flange.R.col(1);
  const Eigen::Vector3d o = w.T_world_flange.t;
  w.pick_points_world = {o, o + 0.08 * ex, o + 0.03 * ex + 0.06 * ey};
  switch (variant) {
    case PickVariant::kGood: break;
    case PickVariant::kCollinear: w.pick_points_world[2] = o + 0.05 * ex + 0.004 * ey; break;
    case PickVariant::kTooClose: w.pick_points_world[1] = o + 0.008 * ex; break;
    case PickVariant::kWrongSide: w.pick_points_world[2] = o + 0.03 * ex - 0.06 * ey; break;
  }
  return w;
}

Pose3 pivot_script(const PenWorld& w, double t) noexcept {
  // Cone: the stick tilts by 12-24 degrees toward a direction that turns 1.5 times around per 10 s; the tilt
  // toward / away from the camera is kept smaller (the marker must stay readable).
  const double phase = 2.0 * kPi * t / 6.5;
  const double tilt = (18.0 + 6.0 * std::sin(2.0 * kPi * t / 4.1)) * kDeg;
  const Eigen::Vector3d axis(std::cos(phase), 0.6 * std::sin(phase), 0.0);
  const double spin = 20.0 * kDeg * std::sin(2.0 * kPi * t / 5.3);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(tilt, axis.normalized()).toRotationMatrix() * rest_orientation() *
                            Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return pen_with_tip_at(w, R, w.pivot_world);
}

PickScriptFrame pick_script(const PenWorld& w, double t) noexcept {
  // Segments: move in, rest on point 0, move, rest on 1, move, rest on 2, move out. Before / after: at the ends.
  const Eigen::Vector3d away = w.pick_points_world[0] + Eigen::Vector3d(-0.05, -0.03, 0.05);
  struct Segment {
    const Eigen::Vector3d* from;
    const Eigen::Vector3d* to;
    double seconds;
    int rest;  // point index while resting, -1 while moving
  };
  const auto& p = w.pick_points_world;
  const Segment segments[] = {{&away, &p[0], 0.6, -1}, {&p[0], &p[0], 1.6, 0},  {&p[0], &p[1], 0.9, -1},
                              {&p[1], &p[1], 1.6, 1},  {&p[1], &p[2], 0.9, -1}, {&p[2], &p[2], 1.6, 2},
                              {&p[2], &away, 0.6, -1}};
  PickScriptFrame out;
  Eigen::Vector3d tip = away;
  double start = 0.0;
  for (const Segment& seg : segments) {
    if (t < start + seg.seconds || &seg == &segments[6]) {
      tip = *seg.from + smooth((t - start) / seg.seconds) * (*seg.to - *seg.from);
      out.resting_at = t >= start && t < start + seg.seconds ? seg.rest : -1;
      break;
    }
    start += seg.seconds;
  }
  // A hand: the pen tilts a few degrees about the tip, slowly, all the time.
  const Eigen::Vector3d axis(std::cos(1.3 * t), 0.5 * std::sin(1.1 * t), 0.0);
  const double tilt = (15.0 + 4.0 * std::sin(2.3 * t)) * kDeg;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(tilt, axis.normalized()).toRotationMatrix() * rest_orientation();
  out.T_world_pen = pen_with_tip_at(w, R, tip);
  return out;
}

}  // namespace arkin::pen
