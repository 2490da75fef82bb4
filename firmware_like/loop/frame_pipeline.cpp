#include "firmware_like/loop/frame_pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "base/clock.hpp"
#include "firmware_like/loop/frame_overlays.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/ik_closed_form.hpp"
#include "kinematics/ik_numerical.hpp"
#include "kinematics/jacobian.hpp"
#include "render/scene_extent.hpp"

namespace arkin::loop {

namespace {

bool finite_pose(const Pose3& p) noexcept {
  return p.R.allFinite() && p.t.allFinite();
}

// Replay: the trajectory sample at `t` (looped), linearly interpolated. O(log n), no heap.
void sample_replay(const ReplayTrajectory& trajectory, double t, kinematics::JointVector& q,
                   kinematics::JointVector& qd, kinematics::JointVector& tau) noexcept {
  const std::vector<double>& ts = trajectory.t;
  const double duration = trajectory.duration();
  double local = duration > 0.0 ? std::fmod(t, duration) : 0.0;
  local = (local < 0.0 ? local + duration : local) + ts.front();
  const auto upper = std::upper_bound(ts.begin(), ts.end(), local);
  const std::size_t i1 = std::min<std::size_t>(static_cast<std::size_t>(upper - ts.begin()), ts.size() - 1);
  const std::size_t i0 = i1 == 0 ? 0 : i1 - 1;
  const double span = ts[i1] - ts[i0];
  const double a = span > 0.0 ? std::clamp((local - ts[i0]) / span, 0.0, 1.0) : 0.0;
  q = trajectory.q[i0] + a * (trajectory.q[i1] - trajectory.q[i0]);
  if (!trajectory.qd.empty()) qd = trajectory.qd[i0] + a * (trajectory.qd[i1] - trajectory.qd[i0]);
  if (!trajectory.tau.empty()) tau = trajectory.tau[i0] + a * (trajectory.tau[i1] - trajectory.tau[i0]);
}

// Replay: joint rates and accelerations at `t` from the samples around it (differences over +-5 ms kept
// inside the clip, which loops), the trajectory's own rates where it has them.
void replay_derivatives(const ReplayTrajectory& trajectory, double t, const kinematics::JointVector& q,
                        kinematics::JointVector& qd, kinematics::JointVector& qdd) noexcept {
  const double duration = trajectory.duration();
  const double h = std::min(0.005, 0.25 * duration);
  const double t0 = std::max(t - h, 0.0), t1 = std::min(t + h, duration * (1.0 - 1e-9));
  qdd.setZero(q.size());
  if (!(t1 > t0)) {
    if (trajectory.qd.empty()) qd.setZero(q.size());
    return;
  }
  kinematics::JointVector q0, q1, qd0, qd1, unused;
  qd0 = qd1 = qd;
  sample_replay(trajectory, t0, q0, qd0, unused);
  sample_replay(trajectory, t1, q1, qd1, unused);
  if (!trajectory.qd.empty()) {
    qdd = (qd1 - qd0) / (t1 - t0);
    return;
  }
  qd = (q1 - q0) / (t1 - t0);
  if (t > t0 && t1 > t) qdd = 2.0 * ((q1 - q) / (t1 - t) - (q - q0) / (t - t0)) / (t1 - t0);
}

// Fastest speed from which constant deceleration `a` stops within `distance` in whole steps of dt (the discrete
// form of sqrt(2 a d), as the CAN side's command gate brakes), so the ramp lands on its destination.
double braking_speed(double distance, double a, double dt) noexcept {
  const double step = a * dt * dt;
  const double n = std::sqrt(0.25 + 2.0 * distance / step) - 0.5;
  return n * a * dt;
}

// The ramp starts where the targets are, at their rate (or, when no target was being sent, where the arm is
// measured, at rest), and toward where it would come to rest braking until it has a destination. Their rate is
// kept up to the joints' own limits, not the ramp's: a clip that ends moving fast, or a hand, would otherwise see
// its rate cut in one frame; the ramp then slows it at its own acceleration.
void start_ramp(const PipelineModel& model, PipelineWorkspace& ws, const FrameInput& input) noexcept {
  const int dof = model.robot->dof;
  ModeRamp& ramp = ws.ramp;
  const bool from_arm = !ws.report.targets_valid && input.can != nullptr && input.can->measured_valid &&
                        input.can->nodes == static_cast<std::size_t>(dof);
  for (int i = 0; i < dof; ++i) {
    const double v = ramp.v_limit[i], a = ramp.a_max[i];
    ramp.q[i] = from_arm ? input.can->measured[static_cast<std::size_t>(i)] : ws.q_target[i];
    ramp.qd[i] = from_arm ? 0.0 : std::clamp(ws.q_rate[i], -v, v);
    ramp.hold[i] = std::clamp(ramp.q[i] + ramp.qd[i] * std::fabs(ramp.qd[i]) / (2.0 * a), ramp.lower[i], ramp.upper[i]);
  }
  ramp.active = true;
  ramp.blending = false;
}

// Whether a clip ends away from where it starts: further, on some joint, than the ramp moves in a frame. Looping
// such a clip as it is would step the targets (the drives would take the step at their full speed).
bool clip_ends_elsewhere(const PipelineModel& model, const ModeRamp& ramp) noexcept {
  const ReplayTrajectory& clip = *model.trajectory;
  if (clip.q.size() < 2) return false;
  const double frame_s = static_cast<double>(model.frame_period_ns) * 1e-9;
  for (Eigen::Index i = 0; i < clip.q.front().size() && i < ramp.v_max.size(); ++i) {
    if (std::fabs(clip.q.back()[i] - clip.q.front()[i]) > ramp.v_max[i] * frame_s) return true;
  }
  return false;
}

// A mode switch: the ramp from where the targets are to the new mode's.
void begin_switch(const PipelineModel& model, PipelineWorkspace& ws, const FrameInput& input, scene::Mode to) noexcept {
  start_ramp(model, ws, input);
  ws.mode = to;
  ++ws.stats.mode_switches;
  if (to == scene::Mode::kInteractive) {
    ws.ik_since_switch = false;
    ws.q_mode = ws.ramp.q;  // the IK's seed: where the arm is going now
  } else {
    ws.replay_start_ns = -1;  // the clip starts at t = 0 when the ramp reaches its first sample
  }
}

void count_ik(PipelineStats& stats, const kinematics::IkResult& r) noexcept {
  ++stats.ik_solves;
  switch (r.status) {
    case kinematics::IkStatus::kOk: ++stats.ik_ok; break;
    case kinematics::IkStatus::kOutOfReach: ++stats.ik_out_of_reach; break;
    case kinematics::IkStatus::kAllOutsideLimits: ++stats.ik_outside_limits; break;
    case kinematics::IkStatus::kInvalidTarget:
    case kinematics::IkStatus::kNoSolver: ++stats.ik_invalid; break;
    case kinematics::IkStatus::kNotConverged: ++stats.ik_not_converged; break;
  }
  if (r.singularity != 0) ++stats.ik_singular;
  stats.ik_iterations_max = std::max<std::uint64_t>(stats.ik_iterations_max, static_cast<std::uint64_t>(r.iterations));
}

const Pose3* pose_of(const PipelineWorkspace& ws, int marker) noexcept {
  for (const auto& entry : ws.marker_poses) {
    if (entry.first == marker) return &entry.second;
  }
  return nullptr;
}

bool posed(const PipelineWorkspace& ws, std::size_t m) noexcept {
  return pose_of(ws, static_cast<int>(m)) != nullptr;
}

// The pose of declared marker `m` from one detection (first detection of it this frame wins).
void pose_marker(const PipelineModel& model, PipelineWorkspace& ws, std::size_t m,
                 const vision::Detection& detection) noexcept {
  const MarkerSpec& spec = model.markers[m];
  if (posed(ws, m)) return;
  vision::SquarePoseSolutions solutions;
  if (!vision::solve_square_pose(model.camera, detection.corners, spec.side_m, &solutions)) return;
  const int key = spec.detector * 4096 + spec.code;
  const Pose3& chosen = ws.pose_history.select(key, solutions);
  const Pose3 refined = vision::refine_square_pose(model.camera, detection.corners, spec.side_m, chosen);
  if (!finite_pose(refined)) return;
  (void)ws.marker_poses.push_back({static_cast<int>(m), refined});
  std::array<double, 4>& box = ws.marker_box[m];
  box = {1e9, 1e9, -1e9, -1e9};
  for (const Eigen::Vector2d& c : detection.corners) {
    box = {std::min(box[0], c.x()), std::min(box[1], c.y()), std::max(box[2], c.x()), std::max(box[3], c.y())};
  }
}

// A marker found recently but missed by the decimated search now may have become too small or too soft for it:
// look for it at full resolution in a window around where it was, three times its size. Only markers up to
// kWindowMaxMarkerPx are looked for, in a window at most kWindowPx square, at most kMaxWindowsPerFrame windows a
// frame (taken in turn when more markers are lost): the extra work per frame is bounded (docs/WORST_CASE.md).
constexpr double kWindowMaxMarkerPx = 80.0;
constexpr int kWindowPx = 240;
constexpr int kWindowFrames = 15;  // after this many frames without it, a marker is left to the decimated search
constexpr int kMaxWindowsPerFrame = 2;

void search_windows(const PipelineModel& model, PipelineWorkspace& ws, const FrameInput& input,
                    FrameReport& report) noexcept {
  const int w = input.gray.width(), h = input.gray.height();
  const std::size_t count = model.markers.size();
  int windows = 0;
  for (std::size_t k = 0; k < count && windows < kMaxWindowsPerFrame; ++k) {
    const std::size_t m = (ws.window_turn + k) % count;
    const MarkerSpec& spec = model.markers[m];
    const vision::Detector& detector = model.detectors[static_cast<std::size_t>(spec.detector)];
    const std::array<double, 4>& box = ws.marker_box[m];
    const int since = ws.marker_frames_since[m];
    if (detector.params.decimate != 2 || since < 1 || since > kWindowFrames || posed(ws, m)) continue;
    if (box[2] - box[0] > kWindowMaxMarkerPx || box[3] - box[1] > kWindowMaxMarkerPx) continue;
    const int side = std::clamp(static_cast<int>(3.0 * std::max(box[2] - box[0], box[3] - box[1])), 64, kWindowPx);
    const int cx = static_cast<int>(0.5 * (box[0] + box[2])), cy = static_cast<int>(0.5 * (box[1] + box[3]));
    const int x0 = std::clamp(cx - side / 2, 0, std::max(0, w - side));
    const int y0 = std::clamp(cy - side / 2, 0, std::max(0, h - side));
    const int ww = std::min(side, w - x0), wh = std::min(side, h - y0);
    const ImageView<const Gray8> window(input.gray.row(y0) + x0, ww, wh, input.gray.stride());
    ++windows;
    ws.window_turn = (m + 1) % count;  // the next frame starts after this marker
    const vision::Detections& found = vision::detect(detector, ws.detector, window, vision::Search::kFullResolution);
    if (!found.status && report.detect_status) report.detect_status = found.status;
    for (const vision::Detection& d : found.markers) {
      if (d.id != spec.code) continue;
      vision::Detection shifted = d;
      for (Eigen::Vector2d& c : shifted.corners) c += Eigen::Vector2d(x0, y0);
      ++report.markers_detected;
      pose_marker(model, ws, m, shifted);
      break;
    }
  }
}

// Detect every family and estimate the pose of each declared marker found.
void detect_and_pose(const PipelineModel& model, PipelineWorkspace& ws, const FrameInput& input, FrameReport& report,
                     std::int64_t& pose_ns) noexcept {
  ws.marker_poses.clear();
  pose_ns = 0;
  for (std::size_t d = 0; d < model.detectors.size(); ++d) {
    const vision::Detections& found = vision::detect(model.detectors[d], ws.detector, input.gray);
    if (!found.status) {
      report.detect_status = found.status;
    }
    report.markers_detected += static_cast<int>(found.markers.size());
    const std::int64_t pose_start = monotonic_ns();
    for (const vision::Detection& detection : found.markers) {
      for (std::size_t m = 0; m < model.markers.size(); ++m) {
        const MarkerSpec& spec = model.markers[m];
        if (spec.detector != static_cast<int>(d) || spec.code != detection.id) continue;
        pose_marker(model, ws, m, detection);
        break;
      }
    }
    pose_ns += monotonic_ns() - pose_start;
  }
  search_windows(model, ws, input, report);
  for (std::size_t m = 0; m < model.markers.size(); ++m) {
    int& since = ws.marker_frames_since[m];
    since = posed(ws, m) ? 1 : (since > 0 && since <= kWindowFrames ? since + 1 : 0);
  }
}

}  // namespace

bool mode_available(const PipelineModel& model, scene::Mode mode) noexcept {
  if (mode == scene::Mode::kReplay) return model.trajectory != nullptr && model.trajectory->t.size() >= 2;
  return model.sensor_marker >= 0;
}

double mode_blend_duration(const kinematics::JointVector& p0, const kinematics::JointVector& m0,
                           const kinematics::JointVector& v_max, const kinematics::JointVector& a_max) noexcept {
  double duration = 0.0;
  for (Eigen::Index i = 0; i < p0.size(); ++i) {
    const double p = std::fabs(p0[i]), m = std::fabs(m0[i]), v = v_max[i], a = a_max[i];
    const double by_velocity = 1.5 * p / v;
    const double by_acceleration = (4.0 * m + std::sqrt(16.0 * m * m + 24.0 * a * p)) / (2.0 * a);
    duration = std::max({duration, by_velocity, by_acceleration});
  }
  return duration;
}

bool step_mode_ramp(ModeRamp& ramp, const kinematics::JointVector* destination, double dt_s) noexcept {
  const Eigen::Index n = ramp.q.size();
  if (destination == nullptr) {
    // Braking onto the rest point at the ramp's acceleration (no faster than the speed that still stops on it).
    for (Eigen::Index i = 0; i < n && dt_s > 0.0; ++i) {
      const double v = ramp.v_max[i], a = ramp.a_max[i];
      const double err = ramp.hold[i] - ramp.q[i];
      const double cap = std::min(v, braking_speed(std::fabs(err), a, dt_s));
      const double v_des = std::clamp(err / dt_s, -cap, cap);
      ramp.qd[i] += std::clamp(v_des - ramp.qd[i], -a * dt_s, a * dt_s);
      const double q = std::clamp(ramp.q[i] + ramp.qd[i] * dt_s, ramp.lower[i], ramp.upper[i]);
      ramp.qd[i] = (q - ramp.q[i]) / dt_s;
      ramp.q[i] = q;
    }
    return false;
  }
  if (!ramp.blending) {
    ramp.p0 = ramp.q - *destination;
    ramp.m0 = ramp.qd;
    ramp.duration_s = mode_blend_duration(ramp.p0, ramp.m0, ramp.v_max, ramp.a_max);
    ramp.t_s = 0.0;
    ramp.blending = true;
  }
  ramp.t_s += std::max(dt_s, 0.0);
  // Landed when the time is up (to within the rounding of the summed steps).
  const double s = ramp.duration_s > 0.0 ? std::min(ramp.t_s / ramp.duration_s, 1.0) : 1.0;
  if (s >= 1.0 - 1e-9) {
    ramp.q = *destination;
    return true;
  }
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2.0 * s3 - 3.0 * s2 + 1.0, h10 = s3 - 2.0 * s2 + s;
  const double dh00 = (6.0 * s2 - 6.0 * s) / ramp.duration_s, dh10 = (3.0 * s2 - 4.0 * s + 1.0);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double offset = h00 * ramp.p0[i] + h10 * ramp.duration_s * ramp.m0[i];
    ramp.q[i] = std::clamp((*destination)[i] + offset, ramp.lower[i], ramp.upper[i]);
    ramp.qd[i] = dh00 * ramp.p0[i] + dh10 * ramp.m0[i];  // the offset's rate (the destination's own not included)
  }
  return false;
}

const char* stage_name(Stage stage) noexcept {
  switch (stage) {
    case kStageDetect: return "detect";
    case kStagePose: return "pose";
    case kStageIk: return "ik";
    case kStageFk: return "fk";
    case kStageRender: return "render";
    case kStageOverlay: return "overlay";
    case kStageFrame: return "frame";
  }
  return "?";
}

std::unique_ptr<PipelineWorkspace> make_workspace(const PipelineModel& model) {
  auto ws = std::make_unique<PipelineWorkspace>(model.camera.width, model.camera.height);
  ws->base = tracking::BaseTracker(model.base_hold_ns);
  ws->sensor = tracking::SensorTracker(model.sensor_limits);
  ws->pen_pick = pen::ThreePointPick(model.pen_stillness);
  const std::size_t vertices = model.meshes != nullptr ? std::max<std::size_t>(model.meshes->vertices().size(), 1) : 1;
  ws->raster = std::make_unique<render::RasterTarget>(model.camera.width, model.camera.height, vertices);
  for (std::size_t s = 0; s < kStageCount; ++s) {
    ws->stats.stages[s].name = stage_name(static_cast<Stage>(s));
    ws->stats.stages[s].budget_ns = model.budget_ns[s];
  }
  const int dof = model.robot != nullptr ? model.robot->dof : 0;
  ws->q_target = model.robot != nullptr ? model.robot->mid_limits() : kinematics::JointVector();
  for (int i = 0; i < dof; ++i) {
    // Start from zero where the limits allow it (a natural home), else mid-limits.
    const kinematics::DofLimits& l = model.robot->dof_limits[static_cast<std::size_t>(i)];
    if (l.lower <= 0.0 && 0.0 <= l.upper) ws->q_target[i] = 0.0;
  }
  ws->report.q_target = ws->q_target;
  ws->report.q_shown = ws->q_target;
  ws->q_mode = ws->q_target;
  ws->q_rate.setZero(dof);
  ws->mode = model.start_mode;
  ws->stats.mode = model.start_mode;
  ws->report.mode = model.start_mode;
  // The switch ramp's limits: a fraction of the model's (narrowed to the bus's at start-up when CAN is on).
  ModeRamp& ramp = ws->ramp;
  ramp.q = ramp.hold = ws->q_target;
  ramp.qd.setZero(dof);
  ramp.p0.setZero(dof);
  ramp.m0.setZero(dof);
  ramp.v_max.setZero(dof);
  ramp.a_max.setZero(dof);
  ramp.v_limit.setZero(dof);
  ramp.lower.setZero(dof);
  ramp.upper.setZero(dof);
  for (int i = 0; i < dof; ++i) {
    const kinematics::DofLimits& l = model.robot->dof_limits[static_cast<std::size_t>(i)];
    const double v = std::isfinite(l.velocity) && l.velocity > 0.0 && l.velocity < 1e8 ? l.velocity : 1.0;
    const double a =
        std::isfinite(l.acceleration) && l.acceleration > 0.0 && l.acceleration < 1e8 ? l.acceleration : 5.0;
    ramp.v_max[i] = model.switch_limit_fraction * v;
    ramp.a_max[i] = model.switch_limit_fraction * a;
    ramp.v_limit[i] = v;
    ramp.lower[i] = l.lower;
    ramp.upper[i] = l.upper;
  }
  ws->clip_returns = model.trajectory != nullptr && clip_ends_elsewhere(model, ramp);
  return ws;
}

render::DrawOptions ghost_draw_options(std::span<render::BodyStyle> styles, Rgb8 colour) noexcept {
  for (render::BodyStyle& style : styles) {
    style.override_color = true;
    style.color = colour;
    style.alpha = 0.35f;
  }
  render::DrawOptions ghost;
  ghost.translucent = render::TranslucentOrder::kNearestFirst;
  ghost.body_styles = styles;
  return ghost;
}

const FrameReport& process_frame(const PipelineModel& model, PipelineWorkspace& ws, const FrameInput& input,
                                 ImageView<Rgb8> out, JointTargets& targets) noexcept {
  const std::int64_t frame_start = monotonic_ns();
  FrameReport& r = ws.report;
  std::array<std::int64_t, kStageCount> previous_stage_ns = r.stage_ns;
  if (!input.measured_timings) previous_stage_ns = {};
  const kinematics::RobotModel& robot = *model.robot;
  r.sequence = input.sequence;
  r.capture_ns = input.capture_ns;
  r.markers_detected = 0;
  r.detect_status = Status();
  r.render_status = Status();
  r.render_stats = {};
  r.near_m = r.far_m = 0;
  r.ik_ran = false;
  r.stage_ns = {};

  // 1-2. Detection and marker poses.
  std::int64_t pose_ns = 0;
  detect_and_pose(model, ws, input, r, pose_ns);
  const std::int64_t after_detect = monotonic_ns();
  r.stage_ns[kStagePose] = pose_ns;
  r.stage_ns[kStageDetect] = after_detect - frame_start - pose_ns;

  // 3. Communication frames and the plausibility filters.
  const Pose3* seen_base = pose_of(ws, model.base_marker);
  const Pose3* seen_sensor = model.sensor_marker >= 0 ? pose_of(ws, model.sensor_marker) : nullptr;
  r.base_seen = seen_base != nullptr;
  r.sensor_seen = seen_sensor != nullptr;
  r.base_state = ws.base.update(seen_base ? std::optional<Pose3>(*seen_base) : std::nullopt, input.capture_ns);
  const bool base_usable = ws.base.usable();
  if (base_usable) r.T_cam_base = ws.base.pose() * model.T_marker0_base;
  std::optional<Pose3> measured_target;
  if (base_usable && seen_sensor != nullptr) {
    measured_target = r.T_cam_base.inverse() * (*seen_sensor) * model.T_marker1_ee;
  }
  // Updated in either mode: a switch to interactive finds the hand's pose current.
  r.sensor_state = ws.sensor.update(measured_target, input.capture_ns);
  if (ws.sensor.has_pose()) r.T_base_target = ws.sensor.pose();
  // The pen: its tip's still points in marker 0's frame; three make a frame (firmware_like/pen/frame_picking.hpp).
  r.pen_picked = false;
  if (model.pen_marker >= 0) {
    if (input.restart_pick) {
      ws.pen_pick.restart();
      ++ws.stats.pen_restarts;
    }
    const Pose3* seen_pen = pose_of(ws, model.pen_marker);
    r.pen_seen = seen_pen != nullptr && seen_base != nullptr;
    if (r.pen_seen) r.pen_tip = seen_base->inverse() * (*seen_pen * model.pen_tip);
    (void)ws.pen_pick.push(r.pen_seen ? &r.pen_tip : nullptr);
    if (ws.pen_pick.done()) {
      pen::FrameFromPointsParams params;
      params.expected_z = Eigen::Vector3d::UnitZ();  // marker 0's +z, out of the table
      const std::array<Eigen::Vector3d, 3>& p = ws.pen_pick.points();
      r.pen_frame = pen::frame_from_points(p[0], p[1], p[2], params);
      r.pen_picked = true;
      ws.pen_last = r.pen_frame;
      ws.pen_last_sequence = input.sequence;
      ++(r.pen_frame.ok() ? ws.stats.pen_picks : ws.stats.pen_refused);
      ws.pen_pick.restart();
    }
  }
  const std::int64_t after_pose = monotonic_ns();
  r.stage_ns[kStagePose] += after_pose - after_detect;

  // 4. Targets: IK on the sensor (interactive) or the simulation's sample (replay); after a mode switch, the
  // ramp from where the targets were to the new mode's.
  r.mode_switched = false;
  if (input.mode && *input.mode != ws.mode && mode_available(model, *input.mode)) {
    begin_switch(model, ws, input, *input.mode);
    r.mode_switched = true;
  }
  r.mode = ws.mode;
  const bool replay = ws.mode == scene::Mode::kReplay;
  // The ramp's step: the time since the previous frame, at most two frame periods (after a pause or a gap the
  // ramp goes on from where it was, it does not jump).
  const double dt_s = ws.last_capture_ns >= 0
                          ? static_cast<double>(std::clamp<std::int64_t>(input.capture_ns - ws.last_capture_ns, 0,
                                                                         2 * model.frame_period_ns)) *
                                1e-9
                          : 0.0;
  r.replay_t_s = 0.0;
  if (replay) {
    // The clip loops: the time shown is the clip's own. It starts at t = 0 on the run's first frame, or (after a
    // switch) on the frame the ramp reaches the clip's first sample; on the ramp it waits at t = 0.
    if (!ws.ramp.active && ws.replay_start_ns < 0) ws.replay_start_ns = input.capture_ns;
    const double clip_s = model.trajectory->duration();
    double since_start_s = ws.ramp.active ? 0.0 : static_cast<double>(input.capture_ns - ws.replay_start_ns) * 1e-9;
    // At the end of a clip that ends elsewhere, the ramp takes the targets back to its start (as after a switch),
    // and the clip plays again from t = 0 when they are there. A clip that ends where it starts loops as it is.
    if (!ws.ramp.active && clip_s > 0.0 && since_start_s >= clip_s && ws.clip_returns) {
      start_ramp(model, ws, input);
      ws.replay_start_ns = -1;
      since_start_s = 0.0;
      ++ws.stats.replay_returns;
    }
    r.replay_t_s = clip_s > 0.0 ? std::fmod(since_start_s, clip_s) : 0.0;
    r.replay_qd.setZero(robot.dof);
    r.replay_tau.setZero(robot.dof);
    sample_replay(*model.trajectory, r.replay_t_s, ws.q_mode, r.replay_qd, r.replay_tau);
    replay_derivatives(*model.trajectory, r.replay_t_s, ws.q_mode, r.replay_qd, ws.replay_qdd);
    ws.q_target_valid = true;
  } else if (base_usable && r.sensor_state == tracking::SensorState::kTracking) {
    r.ik = robot.closed_form != kinematics::ClosedFormKind::kNone
               ? kinematics::solve_closed_form(robot, ws.ik, r.T_base_target, ws.q_mode)
               : kinematics::solve_numerical(robot, ws.ik, r.T_base_target, ws.q_mode);
    r.ik_ran = true;
    count_ik(ws.stats, r.ik);
    // The nearest reachable pose is still a safe, useful command; anything else keeps the last one.
    if ((r.ik.status == kinematics::IkStatus::kOk || r.ik.status == kinematics::IkStatus::kOutOfReach) &&
        r.ik.q.allFinite()) {
      ws.q_mode = r.ik.q;
      ws.q_target_valid = true;
      ws.ik_since_switch = true;
    }
  }
  const kinematics::JointVector q_before = ws.q_target;
  if (ws.ramp.active) {
    const bool have_destination = replay || ws.ik_since_switch;
    // Without marker 0 no targets are sent (the arm holds): the ramp waits with it.
    const bool arrived = step_mode_ramp(ws.ramp, have_destination ? &ws.q_mode : nullptr, base_usable ? dt_s : 0.0);
    ws.q_target = ws.ramp.q;
    if (arrived) {
      // Handed over: from this frame on the mode's own targets (replay: this frame is the clip's t = 0).
      ws.ramp.active = false;
      ws.q_target = ws.q_mode;
      if (replay) ws.replay_start_ns = input.capture_ns;
    }
  } else {
    ws.q_target = ws.q_mode;
  }
  r.switching = ws.ramp.active;
  ws.stats.mode_ramp_frames += r.switching ? 1 : 0;
  ws.stats.mode = ws.mode;
  if (dt_s > 0.0) {
    ws.q_rate = (ws.q_target - q_before) / dt_s;
  } else {
    ws.q_rate.setZero(robot.dof);
  }
  ws.last_capture_ns = input.capture_ns;
  r.targets_valid = base_usable && ws.q_target_valid;
  r.q_target = ws.q_target;
  targets.valid = r.targets_valid;
  targets.stamp_ns = input.capture_ns;
  targets.sequence = input.sequence;
  for (int i = 0; i < robot.dof; ++i) targets.q[static_cast<std::size_t>(i)] = ws.q_target[i];
  const std::int64_t after_ik = monotonic_ns();
  r.stage_ns[kStageIk] = after_ik - after_pose;

  // 5. FK of what is drawn: the dynamic follower when it is on, else the arm as measured when streaming, else
  // the target itself.
  r.q_shown = ws.q_target;
  if (model.follower.enabled) {
    ws.follower.advance(robot, model.follower_gains, model.follower, ws.kin_dynamics, ws.q_target, input.capture_ns);
    r.q_shown = ws.follower.q();
    ws.stats.follower_saturated_frames += ws.follower.saturated_joints() != 0 ? 1 : 0;
    for (int i = 0; i < robot.dof; ++i) {
      ws.stats.follower_max_error = std::max(ws.stats.follower_max_error, std::fabs(r.q_target[i] - r.q_shown[i]));
    }
  } else if (input.can != nullptr && input.can->measured_valid &&
             input.can->nodes == static_cast<std::size_t>(robot.dof)) {
    for (int i = 0; i < robot.dof; ++i) r.q_shown[i] = input.can->measured[static_cast<std::size_t>(i)];
  }
  (void)kinematics::forward_kinematics(robot, ws.kin_shown, r.q_shown);
  (void)kinematics::forward_kinematics(robot, ws.kin_target, r.q_target);
  r.T_base_tool = ws.kin_shown.T_world_tool;
  kinematics::tool_jacobian(robot, ws.kin_target);
  r.manipulability = kinematics::manipulability(robot, ws.kin_target);
  r.near_singular = r.manipulability < model.near_singular_manipulability;
  if (r.ik_ran && r.near_singular) ++ws.stats.ik_near_singular;
  if (model.interference != nullptr) {
    // A non-finite link pose (it cannot happen after a successful FK) clears the result: no contact claimed.
    (void)kinematics::check_interference(*model.interference, ws.kin_shown, r.interference);
    if (r.interference.colliding_links > 0) ++ws.stats.collision_frames;
    ws.stats.max_colliding_links = std::max(ws.stats.max_colliding_links, r.interference.colliding_links);
    ws.stats.min_clearance_m = std::min(ws.stats.min_clearance_m, r.interference.min_clearance_m);
  }
  if (ws.have_last_tool && input.capture_ns > ws.last_tool_ns) {
    const double dt = static_cast<double>(input.capture_ns - ws.last_tool_ns) * 1e-9;
    const Eigen::Vector3d v = (r.T_base_tool.t - ws.last_tool.t) / dt;
    // A light low-pass: the measured arm moves in SYNC-sized steps between frames.
    r.tool_velocity_mps = 0.5 * r.tool_velocity_mps + 0.5 * v;
  }
  ws.last_tool = r.T_base_tool;
  ws.last_tool_ns = input.capture_ns;
  ws.have_last_tool = true;
  // The dynamics drawn (torques, reactions, points' motion): the follower's own, the replay's rates, or the
  // target stream's (also on a switch ramp). The stream's rates are kept in every mode, so a switch finds them
  // current.
  ws.stream.update(robot, r.q_target, input.capture_ns);
  if (model.follower.enabled) {
    compute_frame_dynamics(robot, ws.kin_dynamics, ws.follower.q(), ws.follower.qd(), ws.follower.qdd(),
                           &ws.follower.tau(), TorqueSource::kFollower, ws.dynamics);
  } else if (replay && !r.switching) {
    const bool has_tau = !model.trajectory->tau.empty();
    compute_frame_dynamics(robot, ws.kin_dynamics, r.q_target, r.replay_qd, ws.replay_qdd,
                           has_tau ? &r.replay_tau : nullptr, TorqueSource::kTrajectory, ws.dynamics);
  } else {
    compute_frame_dynamics(robot, ws.kin_dynamics, r.q_target, ws.stream.qd(), ws.stream.qdd(), nullptr,
                           TorqueSource::kComputed, ws.dynamics);
  }
  const std::int64_t after_fk = monotonic_ns();
  r.stage_ns[kStageFk] = after_fk - after_ik;

  // 6. Render: the camera picture, the robot at the base, a ghost at the target.
  const int w = input.colour.width(), h = input.colour.height();
  for (int y = 0; y < h; ++y) std::memcpy(out.row(y), input.colour.row(y), static_cast<std::size_t>(w) * sizeof(Rgb8));
  if (base_usable && model.meshes != nullptr) {
    const std::size_t bodies = std::min<std::size_t>(robot.bodies.size(), limits::kMaxBodies);
    const std::span<const Pose3> posed(ws.T_cam_body.data(), bodies);
    auto pose_bodies = [&](const kinematics::KinData& kin) {
      for (std::size_t b = 0; b < bodies; ++b) {
        ws.T_cam_body[b] = r.T_cam_base * kinematics::body_pose(robot, kin, static_cast<int>(b));
      }
    };
    double apart = 0.0;
    for (int i = 0; i < robot.dof; ++i) apart = std::max(apart, std::fabs(r.q_target[i] - r.q_shown[i]));
    const bool ghost_drawn = apart > 0.01;
    // Near and far from the robot's extent as posed (and the ghost's), so a millimetre part or a large model is
    // neither cut by the near plane nor beyond the far one; the scene camera's planes when nothing is in front.
    render::SceneExtent extent;
    if (ghost_drawn) {
      pose_bodies(ws.kin_target);
      extent = render::scene_extent(*model.meshes, posed);
    }
    pose_bodies(ws.kin_shown);
    render::merge_extent(extent, render::scene_extent(*model.meshes, posed));
    const render::RenderCamera camera = render::with_planes(
        model.render_camera, render::near_far_for(extent, {model.render_camera.near_m, model.render_camera.far_m}));
    r.near_m = camera.near_m;
    r.far_m = camera.far_m;
    if (const Status s = ws.raster->begin_frame(w, h, camera.far_m); !s) {
      r.render_status = s;
    }
    render::DrawOptions solid;
    for (std::size_t b = 0; b < bodies; ++b) {
      const bool touching = (r.interference.colliding_bodies >> b) & 1u;
      ws.solid_styles[b].override_color = touching;
      ws.solid_styles[b].color = Rgb8{235, 40, 40};
    }
    solid.body_styles = std::span<const render::BodyStyle>(ws.solid_styles.data(), bodies);
    if (r.render_status) {
      r.render_status = render::draw_meshes(*model.meshes, posed, camera, solid, *ws.raster, out, &r.render_stats);
    }
    if (ghost_drawn && r.render_status) {
      pose_bodies(ws.kin_target);
      const render::DrawOptions ghost = ghost_draw_options(
          std::span<render::BodyStyle>(ws.body_styles.data(), bodies),
          r.ik_ran && r.ik.status == kinematics::IkStatus::kOutOfReach ? Rgb8{255, 150, 40} : Rgb8{90, 230, 120});
      r.render_status = render::draw_meshes(*model.meshes, posed, camera, ghost, *ws.raster, out);
    }
  }
  if (!r.render_status) ++ws.stats.render_errors;
  const std::int64_t after_render = monotonic_ns();
  r.stage_ns[kStageRender] = after_render - after_fk;

  // 7. On-frame information (the timing bar shows the previous frame's stages).
  if (model.draw_overlays) {
    const OverlayCounts counts = draw_frame_overlays(model, ws, input.can, previous_stage_ns, out);
    r.labels_placed = counts.labels_placed;
    r.labels_dropped = counts.labels_dropped;
  }
  const std::int64_t frame_end = monotonic_ns();
  r.stage_ns[kStageOverlay] = frame_end - after_render;
  r.stage_ns[kStageFrame] = frame_end - frame_start;

  PipelineStats& st = ws.stats;
  for (std::size_t s = 0; s < kStageCount; ++s) {
    if (s == kStageIk && !r.ik_ran && !replay) continue;  // IK timing only for frames that solved
    st.stages[s].record(r.stage_ns[s]);
  }
  ++st.frames;
  r.deadline_missed = model.budget_ns[kStageFrame] > 0 && r.stage_ns[kStageFrame] > model.budget_ns[kStageFrame];
  st.deadline_misses += r.deadline_missed ? 1 : 0;
  st.base_seen += r.base_seen ? 1 : 0;
  st.sensor_seen += r.sensor_seen ? 1 : 0;
  st.markers_detected += static_cast<std::uint64_t>(r.markers_detected);
  st.detect_capped += r.detect_status.code() == StatusCode::kCapacityExceeded ? 1 : 0;
  st.base_lost_frames += r.base_state == tracking::BaseState::kLost ? 1 : 0;
  st.sensor_held_frames +=
      !replay && r.sensor_state != tracking::SensorState::kTracking && ws.sensor.has_pose() ? 1 : 0;
  st.jumps_rejected = ws.sensor.jumps_rejected();
  return r;
}

}  // namespace arkin::loop
