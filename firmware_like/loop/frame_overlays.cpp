#include "firmware_like/loop/frame_overlays.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "hal/cia402/drive_state.hpp"
#include "kinematics/ik_closed_form.hpp"
#include "render/overlays.hpp"

namespace arkin::loop {

namespace {

constexpr Rgb8 kGood{90, 230, 120};
constexpr Rgb8 kWarn{255, 190, 60};
constexpr Rgb8 kBad{255, 80, 70};
constexpr Rgb8 kText{235, 235, 235};

render::TextStyle text_style(Rgb8 colour) noexcept {
  render::TextStyle style;
  style.color = colour;
  return style;
}

const char* ik_text(const FrameReport& r, bool replay) noexcept {
  if (replay) return "replay";
  if (!r.ik_ran) return r.targets_valid ? "holding" : "no target";
  return kinematics::to_string(r.ik.status);
}

Rgb8 state_colour(tracking::BaseState s) noexcept {
  return s == tracking::BaseState::kTracking ? kGood : s == tracking::BaseState::kHolding ? kWarn : kBad;
}

void draw_status_panel(const PipelineModel& model, const PipelineWorkspace& ws, ImageView<Rgb8> out) noexcept {
  const FrameReport& r = ws.report;
  char line[160];
  int y = 6;
  std::snprintf(line, sizeof line, "%s  %s  frame %llu  markers %d", model.robot->name.c_str(),
                model.replay ? "replay" : "interactive", static_cast<unsigned long long>(r.sequence),
                r.markers_detected);
  render::draw_text(out, 6, y, line, text_style(kText));
  y += 12;
  std::snprintf(line, sizeof line, "base %s", tracking::to_string(r.base_state));
  render::draw_text(out, 6, y, line, text_style(state_colour(r.base_state)));
  if (!model.replay) {
    std::snprintf(line, sizeof line, "sensor %s", tracking::to_string(r.sensor_state));
    const Rgb8 c = r.sensor_state == tracking::SensorState::kTracking    ? kGood
                   : r.sensor_state == tracking::SensorState::kNeverSeen ? kBad
                                                                         : kWarn;
    render::draw_text(out, 150, y, line, text_style(c));
  }
  y += 12;
  if (model.replay) {
    std::snprintf(line, sizeof line, "replay t %.2f s of %.2f s", r.replay_t_s, model.trajectory->duration());
    render::draw_text(out, 6, y, line, text_style(kText));
  } else {
    const bool ok = r.ik_ran && r.ik.status == kinematics::IkStatus::kOk;
    if (r.ik_ran) {
      std::snprintf(line, sizeof line, "IK %s  %s  err %.1f mm %.2f deg%s", ik_text(r, false),
                    kinematics::branch_name(r.ik.branch), r.ik.position_error_m * 1e3,
                    r.ik.rotation_error_rad * 57.29577951308232,
                    r.ik.singularity != 0 ? "  singular"
                    : r.near_singular     ? "  near singular"
                                          : "");
    } else {
      std::snprintf(line, sizeof line, "IK %s", ik_text(r, false));
    }
    render::draw_text(out, 6, y, line, text_style(ok ? kGood : kWarn));
    if (r.ik_ran && r.ik.status == kinematics::IkStatus::kOutOfReach) {
      render::draw_text(out, 6, y + 12, "target out of reach: the arm goes to the nearest pose", text_style(kWarn));
    }
  }
  const double speed = r.tool_velocity_mps.norm();
  std::snprintf(line, sizeof line, "tool %.3f %.3f %.3f m  v %.2f m/s", r.T_base_tool.t.x(), r.T_base_tool.t.y(),
                r.T_base_tool.t.z(), speed);
  render::draw_text(out, 6, y + 24, line, text_style(kText));
}

void draw_joint_gauges(const PipelineModel& model, const PipelineWorkspace& ws, ImageView<Rgb8> out) noexcept {
  const kinematics::RobotModel& robot = *model.robot;
  const FrameReport& r = ws.report;
  const int height = 10, gap = 3, width = 110;
  int y = out.height() - 8 - robot.dof * (height + gap);
  char label[48];
  for (int i = 0; i < robot.dof; ++i, y += height + gap) {
    const kinematics::DofLimits& l = robot.dof_limits[static_cast<std::size_t>(i)];
    if (model.replay && r.replay_tau.size() == robot.dof && !model.trajectory->tau.empty()) {
      std::snprintf(label, sizeof label, "q%d %+.2f  tau %+.1f", i + 1, r.q_shown[i], r.replay_tau[i]);
    } else if (model.replay) {
      // A trajectory without torque columns: no value is shown as if it were one.
      std::snprintf(label, sizeof label, "q%d %+.2f  tau n/a", i + 1, r.q_shown[i]);
    } else {
      std::snprintf(label, sizeof label, "q%d %+.2f", i + 1, r.q_shown[i]);
    }
    const int label_width = render::text_width(label) + 6;
    render::draw_bar(out, 6 + label_width, y, width, height, r.q_shown[i], l.lower, l.upper, label);
  }
}

void draw_frames_and_arrows(const PipelineModel& model, const PipelineWorkspace& ws, ImageView<Rgb8> out) noexcept {
  const FrameReport& r = ws.report;
  const render::RenderCamera& camera = model.render_camera;
  for (const auto& [index, T_cam_marker] : ws.marker_poses) {
    const MarkerSpec& spec = model.markers[static_cast<std::size_t>(index)];
    char label[24];
    std::snprintf(label, sizeof label, "m%d%s", spec.id, spec.is_base ? " base" : spec.is_sensor ? " sensor" : "");
    render::draw_axes(out, camera, T_cam_marker, spec.side_m * 0.6, 1.5f, label);
  }
  if (!ws.base.usable()) return;
  if (!model.replay && ws.sensor.has_pose()) {
    render::draw_axes(out, camera, r.T_cam_base * r.T_base_target, 0.04, 1.5f, "target");
  }
  const Pose3 T_cam_tool = r.T_cam_base * r.T_base_tool;
  render::draw_axes(out, camera, T_cam_tool, 0.03, 1.5f);
  if (r.tool_velocity_mps.norm() > 0.01) {
    render::ArrowStyle v;
    v.color = Rgb8{80, 200, 255};
    v.metres_per_unit = 0.25;  // 1 m/s is drawn 25 cm long
    v.name = "v";
    v.unit = "m/s";
    render::draw_arrow(out, camera, T_cam_tool.t, r.T_cam_base.R * r.tool_velocity_mps, v);
  }
  if (model.replay && r.replay_tau.size() == model.robot->dof) {
    // Joint torques along their axes, at the joints.
    const kinematics::RobotModel& robot = *model.robot;
    for (int i = 0; i < robot.dof; ++i) {
      const int segment = robot.dof_segment[static_cast<std::size_t>(i)];
      const kinematics::Segment& s = robot.segments[static_cast<std::size_t>(segment)];
      if (s.motion != kinematics::SegmentMotion::kRevolute || std::fabs(r.replay_tau[i]) < 1e-3) continue;
      const Pose3& T_base_joint = ws.kin_shown.T_world_joint[static_cast<std::size_t>(segment)];
      render::ArrowStyle tau;
      tau.color = Rgb8{255, 120, 220};
      tau.metres_per_unit = 0.02;  // 1 N m is drawn 2 cm long
      tau.name = "tau";
      tau.unit = "Nm";
      tau.label = false;
      render::draw_arrow(out, camera, r.T_cam_base * T_base_joint.t,
                         r.T_cam_base.R * (T_base_joint.R * s.axis) * r.replay_tau[i], tau);
    }
  }
}

// The scene's obstacles as wire frames at the base, red while a link touches them, with the clearance.
void draw_obstacles(const PipelineModel& model, const PipelineWorkspace& ws, ImageView<Rgb8> out) noexcept {
  const FrameReport& r = ws.report;
  if (!ws.base.usable() || model.obstacles.empty()) return;
  const render::RenderCamera& camera = model.render_camera;
  for (std::size_t i = 0; i < model.obstacles.size(); ++i) {
    const kinematics::ObstacleGeometry& o = model.obstacles[i];
    const bool touched = (r.interference.colliding_obstacles >> i) & 1u;
    const Rgb8 colour = touched ? kBad : kWarn;
    const Pose3 T_cam_obstacle = r.T_cam_base * o.T_world_obstacle;
    auto segment = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      render::draw_segment_3d(out, camera, T_cam_obstacle * a, T_cam_obstacle * b, colour, 1.5f);
    };
    if (o.kind == kinematics::ObstacleKind::kBox) {
      const Eigen::Vector3d h = 0.5 * o.size;
      for (int axis = 0; axis < 3; ++axis) {
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        for (int k = 0; k < 4; ++k) {
          Eigen::Vector3d a = -h;
          a[u] = (k & 1) ? h[u] : -h[u];
          a[v] = (k & 2) ? h[v] : -h[v];
          Eigen::Vector3d b = a;
          b[axis] = h[axis];
          segment(a, b);
        }
      }
    } else {
      constexpr int kSides = 16;
      const double radius = o.size.x(), half = 0.5 * o.size.z();
      for (int k = 0; k < kSides; ++k) {
        const double a0 = 2.0 * 3.141592653589793 * k / kSides, a1 = 2.0 * 3.141592653589793 * (k + 1) / kSides;
        const Eigen::Vector3d p0(radius * std::cos(a0), radius * std::sin(a0), 0.0);
        const Eigen::Vector3d p1(radius * std::cos(a1), radius * std::sin(a1), 0.0);
        segment(p0 + Eigen::Vector3d(0, 0, -half), p1 + Eigen::Vector3d(0, 0, -half));
        segment(p0 + Eigen::Vector3d(0, 0, half), p1 + Eigen::Vector3d(0, 0, half));
        if (k % 4 == 0) segment(p0 + Eigen::Vector3d(0, 0, -half), p0 + Eigen::Vector3d(0, 0, half));
      }
    }
  }
  char line[96];
  if (r.interference.colliding_links > 0) {
    std::snprintf(line, sizeof line, "COLLISION: %d link%s touching an obstacle", r.interference.colliding_links,
                  r.interference.colliding_links == 1 ? "" : "s");
    render::draw_text(out, 6, 66, line, text_style(kBad));
  } else {
    std::snprintf(line, sizeof line, "clearance %.1f cm", r.interference.min_clearance_m * 100.0);
    render::draw_text(out, 6, 66, line, text_style(kText));
  }
}

void draw_timing_bar(const PipelineModel& model, const std::array<std::int64_t, kStageCount>& stage_ns,
                     ImageView<Rgb8> out) noexcept {
  const int x = out.width() - 196, width = 90, height = 8;
  int y = 6;
  char label[40];
  for (std::size_t s = 0; s < kStageCount; ++s, y += height + 3) {
    const double ms = static_cast<double>(stage_ns[s]) * 1e-6;
    const double budget_ms = static_cast<double>(model.budget_ns[s]) * 1e-6;
    std::snprintf(label, sizeof label, "%-7s %5.2f ms", stage_name(static_cast<Stage>(s)), ms);
    render::draw_bar(out, x, y, width, height, ms, 0.0, budget_ms > 0.0 ? budget_ms : 2.5, {}, render::BarStyle{});
    render::draw_text(out, x + width + 4, y, label, text_style(kText));
  }
}

void draw_can_state(const CanSnapshot& can, ImageView<Rgb8> out) noexcept {
  char line[64];
  int y = out.height() - 8 - static_cast<int>(can.nodes + 1) * 11;
  const int x = out.width() - 150;
  const bool stopping = can.safe_stop != hal::SafeStopReason::kNone;
  std::snprintf(line, sizeof line, "CAN %s  cycles %llu", stopping ? hal::to_string(can.safe_stop) : "streaming",
                static_cast<unsigned long long>(can.cycles));
  render::draw_text(out, x, y, line, text_style(stopping ? kBad : kGood));
  y += 11;
  for (std::size_t j = 0; j < can.nodes; ++j, y += 11) {
    const CanNodeView& n = can.node[j];
    const auto state = static_cast<hal::cia402::DriveState>(n.drive_state);
    const Rgb8 c = n.heartbeat_lost                                      ? kBad
                   : state == hal::cia402::DriveState::kOperationEnabled ? kGood
                   : state == hal::cia402::DriveState::kQuickStopActive  ? kWarn
                                                                         : kBad;
    std::snprintf(line, sizeof line, "node %d %s %+.3f", n.id,
                  n.heartbeat_lost ? "lost" : hal::cia402::to_string(state), can.measured[j]);
    render::draw_text(out, x, y, line, text_style(c));
  }
}

}  // namespace

void draw_frame_overlays(const PipelineModel& model, const PipelineWorkspace& ws, const CanSnapshot* can,
                         const std::array<std::int64_t, kStageCount>& stage_ns, ImageView<Rgb8> out) noexcept {
  draw_obstacles(model, ws, out);
  draw_frames_and_arrows(model, ws, out);
  draw_status_panel(model, ws, out);
  draw_joint_gauges(model, ws, out);
  draw_timing_bar(model, stage_ns, out);
  if (can != nullptr && can->nodes > 0) draw_can_state(*can, out);
}

}  // namespace arkin::loop
