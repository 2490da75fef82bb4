#include "firmware_like/loop/frame_overlays.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "hal/cia402/drive_state.hpp"
#include "kinematics/ik_closed_form.hpp"
#include "render/label_layout.hpp"
#include "render/overlays.hpp"

namespace arkin::loop {

namespace {

constexpr double kPi = 3.141592653589793;

// Labels of 3-D things are collected while the geometry is drawn and placed after the panels, so that none
// overlaps another or a panel (render/label_layout.hpp). In order of importance: first placed, first served.
struct PendingLabel {
  Eigen::Vector2f anchor;
  std::array<char, 48> text{};
  Rgb8 colour;
};
struct Labels {
  std::array<PendingLabel, render::kMaxLabels> pending{};
  std::size_t count = 0;
  render::LabelLayout layout;
};

bool on_screen(const render::RenderCamera& camera, const Eigen::Vector3d& p_cam, Eigen::Vector2f& px) noexcept {
  if (!p_cam.allFinite() || p_cam.z() <= camera.near_m) return false;
  px = render::project_vertex(camera, static_cast<float>(p_cam.x()), static_cast<float>(p_cam.y()),
                              static_cast<float>(p_cam.z()));
  return px.allFinite() && std::abs(px.x()) < 1e5f && std::abs(px.y()) < 1e5f;
}

// Queues a label at a camera-frame point (nothing when the point is behind the camera or the queue is full).
template <typename... Args>
void label_at(Labels& labels, const render::RenderCamera& camera, const Eigen::Vector3d& p_cam, Rgb8 colour,
              const char* format, Args... args) noexcept {
  Eigen::Vector2f px;
  if (labels.count == labels.pending.size() || !on_screen(camera, p_cam, px)) return;
  PendingLabel& l = labels.pending[labels.count++];
  l.anchor = px;
  l.colour = colour;
  std::snprintf(l.text.data(), l.text.size(), format, args...);
}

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

// A panel's text line: drawn and kept out of the labels' way.
void panel_text(Labels& labels, ImageView<Rgb8> out, int x, int y, const char* text, Rgb8 colour) noexcept {
  const int width = render::draw_text(out, x, y, text, text_style(colour));
  labels.layout.block({x - 2, y - 2, width + 4, render::text_height(text) + 4});
}

void draw_status_panel(const PipelineModel& model, const PipelineWorkspace& ws, Labels& labels,
                       ImageView<Rgb8> out) noexcept {
  const FrameReport& r = ws.report;
  char line[160];
  int y = 6;
  const bool replay = r.mode == scene::Mode::kReplay;
  std::snprintf(line, sizeof line, "%s  %s%s  frame %llu  markers %d", model.robot->name.c_str(),
                replay ? "replay" : "interactive", r.switching ? " (switching)" : "",
                static_cast<unsigned long long>(r.sequence), r.markers_detected);
  panel_text(labels, out, 6, y, line, kText);
  y += 12;
  std::snprintf(line, sizeof line, "base %s", tracking::to_string(r.base_state));
  panel_text(labels, out, 6, y, line, state_colour(r.base_state));
  if (!replay) {
    std::snprintf(line, sizeof line, "sensor %s", tracking::to_string(r.sensor_state));
    const Rgb8 c = r.sensor_state == tracking::SensorState::kTracking    ? kGood
                   : r.sensor_state == tracking::SensorState::kNeverSeen ? kBad
                                                                         : kWarn;
    panel_text(labels, out, 150, y, line, c);
  }
  y += 12;
  if (replay && r.switching) {
    std::snprintf(line, sizeof line, "replay: moving to the clip's start");
    panel_text(labels, out, 6, y, line, kWarn);
  } else if (replay) {
    std::snprintf(line, sizeof line, "replay t %.2f s of %.2f s", r.replay_t_s, model.trajectory->duration());
    panel_text(labels, out, 6, y, line, kText);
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
    panel_text(labels, out, 6, y, line, ok ? kGood : kWarn);
    // Out of reach is said here, in the panel, not at the target where the tool's labels are.
    if (r.ik_ran && r.ik.status == kinematics::IkStatus::kOutOfReach) {
      panel_text(labels, out, 6, y + 12, "target out of reach: the arm goes to the nearest pose", kWarn);
    }
  }
  const double speed = r.tool_velocity_mps.norm();
  std::snprintf(line, sizeof line, "tool %.3f %.3f %.3f m  v %.2f m/s", r.T_base_tool.t.x(), r.T_base_tool.t.y(),
                r.T_base_tool.t.z(), speed);
  panel_text(labels, out, 6, y + 24, line, kText);
}

// The arrows' scales, and what the marks mean, under the status panel.
void draw_legend(const PipelineModel& model, const PipelineWorkspace& ws, Labels& labels,
                 ImageView<Rgb8> out) noexcept {
  const scene::Overlays& o = model.overlays;
  const VectorScales& s = model.scales;
  char line[200];
  int used = std::snprintf(line, sizeof line, "arrows, 10 cm =");
  auto add = [&](bool on, const char* what, double value, const char* unit) {
    if (on && used < static_cast<int>(sizeof line)) {
      used += std::snprintf(line + used, sizeof line - static_cast<std::size_t>(used), "  %s %g %s", what, value, unit);
    }
  };
  add(o.velocity, "v", s.velocity_per_10cm, "m/s");
  add(o.acceleration, "a", s.acceleration_per_10cm, "m/s2");
  add(o.reactions, "F", s.force_per_10cm, "N");
  add(o.reactions, "M", s.moment_per_10cm, "Nm");
  const int y = 78;
  if (o.velocity || o.acceleration || o.reactions) panel_text(labels, out, 6, y, line, kText);
  if ((o.torques || o.effort) && ws.dynamics.valid) {
    panel_text(labels, out, 6, y + 12,
               ws.dynamics.tau_source == TorqueSource::kTrajectory
                   ? "torques: from the trajectory; arcs: |tau| of the effort limit"
               : ws.dynamics.tau_source == TorqueSource::kFollower
                   ? "torques: the follower's motors (PD + gravity, saturated); arcs: |tau| of the effort limit"
                   : "torques* computed (RNEA) from the joint motion; arcs: |tau| of the "
                     "effort limit",
               kText);
  }
  if (model.follower.enabled) {
    // How far the simulated motors are behind, and which are at their effort limit.
    double error = 0.0;
    for (int i = 0; i < model.robot->dof; ++i) {
      error = std::max(error, std::fabs(ws.report.q_target[i] - ws.report.q_shown[i]));
    }
    int used = std::snprintf(line, sizeof line, "follower %.1f Hz: behind the target by %.3f rad",
                             model.follower.frequency_hz, error);
    const std::uint32_t saturated = ws.follower.saturated_joints();
    if (saturated != 0 && used < static_cast<int>(sizeof line)) {
      used += std::snprintf(line + used, sizeof line - static_cast<std::size_t>(used), "  at effort limit:");
      for (int i = 0; i < model.robot->dof && used < static_cast<int>(sizeof line); ++i) {
        if ((saturated >> i) & 1u) {
          used += std::snprintf(line + used, sizeof line - static_cast<std::size_t>(used), " q%d", i + 1);
        }
      }
    }
    panel_text(labels, out, 6, y + 24, line, saturated != 0 ? kBad : kText);
  }
}

// The pen's pick, step by step: which point is next, how still the tip has been, the points taken (crosses at
// marker 0), the tip, and the last frame picked (its axes) or why it was refused.
void draw_pen(const PipelineModel& model, const PipelineWorkspace& ws, Labels& labels, ImageView<Rgb8> out) noexcept {
  if (model.pen_marker < 0) return;
  static constexpr const char* kPoint[3] = {"the origin", "a point on +x", "a point in the xy-plane (+y side)"};
  const FrameReport& r = ws.report;
  const pen::ThreePointPick& pick = ws.pen_pick;
  char line[160];
  const char* name = model.pen_frame_name.c_str();
  if (ws.pen_last_sequence != 0 && r.sequence < ws.pen_last_sequence + 90) {
    if (ws.pen_last.ok()) {
      std::snprintf(line, sizeof line, "pen: picked frame \"%s\" (written to the scene)", name);
    } else {
      std::snprintf(line, sizeof line, "pen: frame \"%s\" refused: %s", name, ws.pen_last.status.message());
    }
    panel_text(labels, out, 6, 114, line, ws.pen_last.ok() ? kGood : kBad);
  } else if (!r.pen_seen) {
    std::snprintf(line, sizeof line, "pen: pick \"%s\": show the pen and marker 0", name);
    panel_text(labels, out, 6, 114, line, kWarn);
  } else if (pick.still().needs_motion()) {
    std::snprintf(line, sizeof line, "pen: pick \"%s\": %d of 3 taken; move to %s", name, pick.picked(),
                  kPoint[pick.picked()]);
    panel_text(labels, out, 6, 114, line, kText);
  } else {
    std::snprintf(line, sizeof line, "pen: pick \"%s\": point %d of 3, %s: hold still %3.0f%%", name, pick.picked() + 1,
                  kPoint[pick.picked()], 100.0 * std::min(pick.still().progress(), 1.0));
    panel_text(labels, out, 6, 114, line, kText);
  }
  if (!ws.base.usable()) return;
  const render::RenderCamera& camera = model.render_camera;
  const Pose3 T_cam_marker0 = ws.base.pose();
  auto cross = [&](const Eigen::Vector3d& p_marker0, Rgb8 colour) {
    const Eigen::Vector3d c = T_cam_marker0 * p_marker0;
    constexpr double kArm = 0.006;
    for (int axis = 0; axis < 3; ++axis) {
      const Eigen::Vector3d d = T_cam_marker0.R.col(axis) * kArm;
      render::draw_segment_3d(out, camera, c - d, c + d, colour, 2.0f);
    }
  };
  for (int i = 0; i < pick.picked(); ++i) cross(pick.points()[static_cast<std::size_t>(i)], kGood);
  if (r.pen_seen) cross(r.pen_tip, kWarn);
  if (ws.pen_last.ok()) {
    render::draw_axes(out, camera, T_cam_marker0 * ws.pen_last.T_ref_frame, 0.05, 2.0f);
    label_at(labels, camera, T_cam_marker0 * ws.pen_last.T_ref_frame.t, kGood, "%s", name);
  }
}

void draw_joint_gauges(const PipelineModel& model, const PipelineWorkspace& ws, Labels& labels,
                       ImageView<Rgb8> out) noexcept {
  const kinematics::RobotModel& robot = *model.robot;
  const FrameReport& r = ws.report;
  const FrameDynamics& d = ws.dynamics;
  const bool torques = (model.overlays.torques || model.overlays.effort) && d.valid;
  const int height = 10, gap = 3, width = 110, effort_width = 50;
  int y = out.height() - 8 - robot.dof * (height + gap);
  char label[48];
  int widest = 0;
  for (int i = 0; i < robot.dof; ++i, y += height + gap) {
    const kinematics::DofLimits& l = robot.dof_limits[static_cast<std::size_t>(i)];
    if (torques) {
      std::snprintf(label, sizeof label, "q%d %+6.2f  tau %+7.1f%s", i + 1, r.q_shown[i], d.tau[i],
                    d.tau_source != TorqueSource::kComputed ? " " : "*");
    } else {
      std::snprintf(label, sizeof label, "q%d %+6.2f", i + 1, r.q_shown[i]);
    }
    const int label_width = render::text_width(label) + 6;
    render::draw_bar(out, 6, y, width, height, r.q_shown[i], l.lower, l.upper, label);
    int right = 6 + label_width + width;
    if (model.overlays.effort && d.valid) {
      // |tau| of the effort limit: red past it.
      const int x = right + 6;
      if (l.has_effort_limit()) {
        const double use = std::fabs(d.tau[i]) / l.effort;
        std::snprintf(label, sizeof label, "%3.0f%%", use * 100.0);
        render::BarStyle style;
        style.fill = use > 0.8 ? kWarn : kGood;
        style.over_limit = kBad;
        render::draw_bar(out, x, y, effort_width, height, use, 0.0, 1.0, label, style);
        right = x + render::text_width(label) + 6 + effort_width;
      } else {
        render::draw_text(out, x, y + 1, "no effort limit", text_style(kText));
        right = x + render::text_width("no effort limit");
      }
    }
    widest = std::max(widest, right);
  }
  const int top = out.height() - 8 - robot.dof * (height + gap);
  labels.layout.block({0, top - 2, widest + 4, robot.dof * (height + gap) + 4});
}

// A torque as an arc about its joint's axis: the share of the effort limit it uses (of 3/4 of a turn; the
// value's size against the moment scale when the model has no limit), turning the way it acts.
void draw_torque_arc(const PipelineModel& model, const Pose3& T_cam_base, const Eigen::Vector3d& origin,
                     const Eigen::Vector3d& axis, double tau, const kinematics::DofLimits& limits, Rgb8 colour,
                     ImageView<Rgb8> out) noexcept {
  const render::RenderCamera& camera = model.render_camera;
  const double share = limits.has_effort_limit() ? std::fabs(tau) / limits.effort
                                                 : std::fabs(tau) / (4.0 * model.scales.moment_per_10cm);
  const double sweep = 1.5 * kPi * std::min(share, 1.0) * (tau < 0.0 ? -1.0 : 1.0);
  if (std::fabs(sweep) < 0.02 || !axis.allFinite() || axis.norm() < 0.5) return;
  const Eigen::Vector3d a = axis.normalized();
  const Eigen::Vector3d u = a.unitOrthogonal(), w = a.cross(u);
  const double radius = model.scales.arc_radius_m;
  constexpr int kPieces = 24;
  Eigen::Vector3d previous = T_cam_base * (origin + radius * u);
  for (int k = 1; k <= kPieces; ++k) {
    const double angle = sweep * k / kPieces;
    const Eigen::Vector3d next = T_cam_base * (origin + radius * (std::cos(angle) * u + std::sin(angle) * w));
    render::draw_segment_3d(out, camera, previous, next, colour, 2.0f);
    previous = next;
  }
  // The head: along the arc's tangent at its end.
  const Eigen::Vector3d tangent =
      (std::cos(sweep) * w - std::sin(sweep) * u) * (sweep < 0.0 ? -1.0 : 1.0) * (0.35 * radius);
  render::ArrowStyle head;
  head.color = colour;
  head.width_px = 2.0f;
  head.metres_per_unit = 1.0;
  head.label = false;
  render::draw_arrow(out, camera, previous, T_cam_base.R * tangent, head);
}

void draw_frames_and_arrows(const PipelineModel& model, const PipelineWorkspace& ws, Labels& labels,
                            ImageView<Rgb8> out) noexcept {
  const FrameReport& r = ws.report;
  const render::RenderCamera& camera = model.render_camera;
  for (const auto& [index, T_cam_marker] : ws.marker_poses) {
    const MarkerSpec& spec = model.markers[static_cast<std::size_t>(index)];
    render::draw_axes(out, camera, T_cam_marker, spec.side_m * 0.6, 1.5f);
    label_at(labels, camera, T_cam_marker.t, kText, "m%d%s", spec.id,
             spec.is_base     ? " base"
             : spec.is_sensor ? " sensor"
                              : "");
  }
  if (!ws.base.usable()) return;
  const Pose3& T_cam_base = r.T_cam_base;
  if (r.mode != scene::Mode::kReplay && ws.sensor.has_pose()) {
    const Pose3 T_cam_target = T_cam_base * r.T_base_target;
    render::draw_axes(out, camera, T_cam_target, 0.04, 1.5f);
    label_at(labels, camera, T_cam_target.t, kText, "target");
  }
  const Pose3 T_cam_tool = T_cam_base * r.T_base_tool;
  render::draw_axes(out, camera, T_cam_tool, 0.03, 1.5f);

  const FrameDynamics& d = ws.dynamics;
  if (!model.draw_overlays || !d.valid) return;
  const scene::Overlays& o = model.overlays;
  const VectorScales& s = model.scales;
  const kinematics::RobotModel& robot = *model.robot;
  constexpr Rgb8 kVelocity{80, 200, 255}, kAcceleration{120, 255, 120}, kTorque{255, 120, 220}, kForce{255, 170, 60},
      kMoment{200, 140, 255};
  auto arrow = [&](const Eigen::Vector3d& at_base, const Eigen::Vector3d& value_base, double per_10cm, Rgb8 colour) {
    render::ArrowStyle style;
    style.color = colour;
    style.metres_per_unit = VectorScales::metres(1.0, per_10cm);
    style.label = false;
    const Eigen::Vector3d tip = at_base + value_base * style.metres_per_unit;
    render::draw_arrow(out, camera, T_cam_base * at_base, T_cam_base.R * value_base, style);
    return T_cam_base * tip;
  };
  // Points: the tool first, then the links' centres of mass.
  auto point = [&](const PointMotion& m, const char* name) {
    if (o.velocity && m.velocity.norm() > 1e-3) {
      const Eigen::Vector3d tip = arrow(m.position, m.velocity, s.velocity_per_10cm, kVelocity);
      label_at(labels, camera, tip, kVelocity, "v%s %.2f m/s", name, m.velocity.norm());
    }
    if (o.acceleration && m.acceleration.norm() > 1e-2) {
      const Eigen::Vector3d tip = arrow(m.position, m.acceleration, s.acceleration_per_10cm, kAcceleration);
      label_at(labels, camera, tip, kAcceleration, "a%s %.2f m/s2", name, m.acceleration.norm());
    }
  };
  point(d.tool, "");
  // Joint torques (revolute: an arc; prismatic: an arrow along the axis).
  if (o.torques) {
    for (int j = 0; j < d.joints; ++j) {
      const kinematics::Joint& joint = robot.joints[static_cast<std::size_t>(j)];
      if (joint.dof_count != 1) continue;
      const int i = joint.first_dof;
      const kinematics::DofLimits& l = robot.dof_limits[static_cast<std::size_t>(i)];
      const double tau = d.tau[i];
      const bool over = l.has_effort_limit() && std::fabs(tau) > l.effort;
      const Rgb8 colour = over ? kBad : kTorque;
      const Eigen::Vector3d& origin = d.joint_origin[static_cast<std::size_t>(j)];
      if (joint.type == kinematics::JointType::kPrismatic) {
        const Eigen::Vector3d tip =
            arrow(origin, d.joint_axis[static_cast<std::size_t>(j)] * tau, s.force_per_10cm, colour);
        label_at(labels, camera, tip, colour, "F%d %+.1f N%s", i + 1, tau,
                 d.tau_source != TorqueSource::kComputed ? "" : "*");
      } else {
        draw_torque_arc(model, T_cam_base, origin, d.joint_axis[static_cast<std::size_t>(j)], tau, l, colour, out);
        label_at(labels, camera, T_cam_base * origin, colour, "tau%d %+.1f Nm%s", i + 1, tau,
                 d.tau_source != TorqueSource::kComputed ? "" : "*");
      }
    }
  }
  // Reactions: what each joint passes on, and what the mount holds.
  if (o.reactions) {
    for (int j = 0; j < d.joints; ++j) {
      const Eigen::Vector3d& origin = d.joint_origin[static_cast<std::size_t>(j)];
      const kinematics::Wrench& w = d.reaction[static_cast<std::size_t>(j)];
      const Eigen::Vector3d f_tip = arrow(origin, w.force, s.force_per_10cm, kForce);
      label_at(labels, camera, f_tip, kForce, "F%s %.0f N", robot.joints[static_cast<std::size_t>(j)].name.c_str(),
               w.force.norm());
      const Eigen::Vector3d m_tip = arrow(origin, w.torque, s.moment_per_10cm, kMoment);
      label_at(labels, camera, m_tip, kMoment, "M%s %.1f Nm", robot.joints[static_cast<std::size_t>(j)].name.c_str(),
               w.torque.norm());
    }
    const Eigen::Vector3d f_tip = arrow(Eigen::Vector3d::Zero(), d.mount.force, s.force_per_10cm, kForce);
    label_at(labels, camera, f_tip, kForce, "mount %.0f N", d.mount.force.norm());
    const Eigen::Vector3d m_tip = arrow(Eigen::Vector3d::Zero(), d.mount.torque, s.moment_per_10cm, kMoment);
    label_at(labels, camera, m_tip, kMoment, "mount %.1f Nm", d.mount.torque.norm());
  }
  if (o.links) {
    char name[24];
    for (int b = 0; b < d.bodies; ++b) {
      if (robot.bodies[static_cast<std::size_t>(b)].inertia.mass <= 0.0) continue;
      std::snprintf(name, sizeof name, " %s", robot.bodies[static_cast<std::size_t>(b)].name.c_str());
      point(d.com[static_cast<std::size_t>(b)], name);
    }
  }
}

// The scene's obstacles as wire frames at the base, red while a link touches them, with the clearance.
void draw_obstacles(const PipelineModel& model, const PipelineWorkspace& ws, Labels& labels,
                    ImageView<Rgb8> out) noexcept {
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
    panel_text(labels, out, 6, 66, line, kBad);
  } else {
    std::snprintf(line, sizeof line, "clearance %.1f cm", r.interference.min_clearance_m * 100.0);
    panel_text(labels, out, 6, 66, line, kText);
  }
}

void draw_timing_bar(const PipelineModel& model, const std::array<std::int64_t, kStageCount>& stage_ns, Labels& labels,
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
  labels.layout.block({x - 2, 4, 196, y - 2});
}

void draw_can_state(const CanSnapshot& can, Labels& labels, ImageView<Rgb8> out) noexcept {
  char line[64];
  int y = out.height() - 8 - static_cast<int>(can.nodes + 1) * 11;
  const int x = out.width() - 150;
  labels.layout.block({x - 2, y - 2, 152, static_cast<int>(can.nodes + 1) * 11 + 4});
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

OverlayCounts draw_frame_overlays(const PipelineModel& model, const PipelineWorkspace& ws, const CanSnapshot* can,
                                  const std::array<std::int64_t, kStageCount>& stage_ns, ImageView<Rgb8> out) noexcept {
  // Geometry first, then the panels over it, then the labels where neither a panel nor another label is.
  Labels labels;
  labels.layout.reset(out.width(), out.height());
  draw_obstacles(model, ws, labels, out);
  draw_frames_and_arrows(model, ws, labels, out);
  draw_status_panel(model, ws, labels, out);
  draw_legend(model, ws, labels, out);
  draw_pen(model, ws, labels, out);
  draw_joint_gauges(model, ws, labels, out);
  draw_timing_bar(model, stage_ns, labels, out);
  if (can != nullptr && can->nodes > 0) draw_can_state(*can, labels, out);
  for (std::size_t i = 0; i < labels.count; ++i) {
    const PendingLabel& l = labels.pending[i];
    labels.layout.draw(out, l.anchor, l.text.data(), text_style(l.colour));
  }
  return {labels.layout.placed(), labels.layout.dropped()};
}

}  // namespace arkin::loop
