// One camera frame through the loop (docs/ARCHITECTURE.md §4): detect -> pose -> communication frames
// and tracking -> IK (interactive) or trajectory sample (replay) -> FK -> render -> overlays, producing
// the rendered frame and the joint targets for the CAN cycle.
//
// Model + Workspace + free function: PipelineModel is built once at start-up (firmware_like/loop/loop_setup.hpp)
// and read-only afterwards; PipelineWorkspace holds every per-frame buffer and the state carried from frame
// to frame (trackers, previous solution). process_frame() never allocates, never throws, runs a bounded
// amount of work, and reports what happened in a FrameReport (statuses, not crashes, for lost markers,
// unreachable targets, caps hit and NaN).
//
// Frames: camera (OpenCV convention), marker (vision/pose_ippe.hpp), base = the robot's world frame,
// fixed to marker 0 by T_marker0_base; the target tool frame is fixed to marker 1 by T_marker1_ee.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "base/latency_histogram.hpp"
#include "base/static_vector.hpp"
#include "firmware_like/loop/can_link.hpp"
#include "firmware_like/loop/dynamic_follower.hpp"
#include "firmware_like/loop/frame_dynamics.hpp"
#include "firmware_like/loop/marker_tracking.hpp"
#include "firmware_like/pen/frame_picking.hpp"
#include "firmware_like/scene/scene.hpp"
#include "kinematics/ik_result.hpp"
#include "kinematics/ik_workspace.hpp"
#include "kinematics/interference.hpp"
#include "kinematics/robot_model.hpp"
#include "render/mesh_set.hpp"
#include "render/raster_target.hpp"
#include "render/rasterizer.hpp"
#include "render/render_camera.hpp"
#include "vision/detector.hpp"
#include "vision/pose_ippe.hpp"

namespace arkin::loop {

inline constexpr std::size_t kMaxDetectorFamilies = 3;  // distinct marker families in one scene
inline constexpr std::size_t kMaxSceneMarkers = 16;     // markers a scene declares

enum Stage : std::uint8_t { kStageDetect, kStagePose, kStageIk, kStageFk, kStageRender, kStageOverlay, kStageFrame };
inline constexpr std::size_t kStageCount = 7;
const char* stage_name(Stage stage) noexcept;

struct MarkerSpec {
  int detector = 0;  // index into PipelineModel::detectors
  int id = 0;        // the scene's marker id
  int code = 0;      // what that detector reports for it: the code id, or the pattern's index in its set
  double side_m = 0.05;
  bool is_base = false;
  bool is_sensor = false;
};

// A pre-computed simulation for replay mode (from `arkin simulate`), read at start-up.
struct ReplayTrajectory {
  std::vector<double> t;                            // s, strictly increasing
  std::vector<kinematics::JointVector> q, qd, tau;  // qd / tau may be empty
  [[nodiscard]] double duration() const noexcept { return t.empty() ? 0.0 : t.back() - t.front(); }
};

struct PipelineModel {
  CameraIntrinsics camera;
  render::RenderCamera render_camera;
  StaticVector<vision::Detector, kMaxDetectorFamilies> detectors;
  StaticVector<MarkerSpec, kMaxSceneMarkers> markers;
  int base_marker = -1;    // index into markers
  int sensor_marker = -1;  // index into markers; -1 in replay mode without a sensor
  Pose3 T_marker0_base;
  Pose3 T_marker1_ee;
  const kinematics::RobotModel* robot = nullptr;
  const render::MeshSet* meshes = nullptr;
  // The mode the run starts in (the scene's `mode`); the mode in force is per-frame state (ws.mode), switched by
  // FrameInput::mode. Replay needs the trajectory, interactive needs the sensor marker (mode_available()).
  scene::Mode start_mode = scene::Mode::kInteractive;
  const ReplayTrajectory* trajectory = nullptr;  // loaded at start-up whenever the scene names one, whatever the mode
  // A switch moves the targets from where they are to the new mode's at this fraction of each joint's velocity and
  // acceleration limits (a model without limits: 1 rad/s, 5 rad/s^2 before the fraction).
  double switch_limit_fraction = 0.5;
  std::int64_t frame_period_ns = 16'666'667;  // the camera's; caps the switch ramp's time step (a pause, a gap)
  tracking::SensorLimits sensor_limits;
  std::int64_t base_hold_ns = 1'000'000'000;
  std::array<std::int64_t, kStageCount> budget_ns{};
  // A target whose manipulability (Yoshikawa) is below this is near a singularity: flagged and counted.
  // Set at start-up to a tenth of the robot's median over its joint space; 0 = no check.
  double near_singular_manipulability = 0.0;
  // The scene's obstacles (robot base frame) and the check of the drawn robot against them; null: none.
  const kinematics::InterferenceModel* interference = nullptr;
  StaticVector<kinematics::ObstacleGeometry, kinematics::kMaxObstacles> obstacles;
  bool draw_overlays = true;
  scene::Overlays overlays;  // which dynamics overlays (with draw_overlays)
  VectorScales scales;       // the overlay's arrow lengths, from the robot's size (loop_setup)
  // The dynamic follower: when enabled it is the robot drawn (q_shown), the ghost is the target.
  FollowerConfig follower;
  FollowerGains follower_gains;
  // The pen picking a communication frame live ([pen] pick_frame, `arkin run --pick-frame`): its marker (index
  // into markers; -1: no pick), the tip in its marker frame, the frame's name, the stillness in frames.
  int pen_marker = -1;
  Eigen::Vector3d pen_tip = Eigen::Vector3d::Zero();
  std::string pen_frame_name;
  pen::StillnessParams pen_stillness;
};

// What one frame did (for the overlays, the per-frame JSON lines and the tests).
struct FrameReport {
  std::uint64_t sequence = 0;
  std::int64_t capture_ns = 0;
  int markers_detected = 0;  // every decoded marker, declared or not
  bool base_seen = false;
  bool sensor_seen = false;
  Status detect_status;
  tracking::BaseState base_state = tracking::BaseState::kNeverSeen;
  tracking::SensorState sensor_state = tracking::SensorState::kNeverSeen;
  bool ik_ran = false;
  kinematics::IkResult ik;  // the last solve (valid when ik_ran)
  bool targets_valid = false;
  kinematics::JointVector q_target;  // what the arm is asked to do
  kinematics::JointVector q_shown;   // what the robot is drawn at (measured over CAN when streaming)
  Pose3 T_cam_base;                  // valid when the base is usable
  Pose3 T_base_target;               // the target tool pose (the sensor's), valid when the sensor has a pose
  Pose3 T_base_tool;                 // FK of q_shown
  double manipulability = 0.0;       // of q_target
  bool near_singular = false;
  kinematics::InterferenceResult interference;                  // of q_shown against the obstacles
  Eigen::Vector3d tool_velocity_mps = Eigen::Vector3d::Zero();  // base frame
  // The pen (with a pick): seen with marker 0 this frame, its tip in marker 0's frame, and a pick completed this
  // frame (its frame, or why it was refused, in pen_frame).
  bool pen_seen = false;
  Eigen::Vector3d pen_tip = Eigen::Vector3d::Zero();
  bool pen_picked = false;
  pen::PickedFrame pen_frame;
  scene::Mode mode = scene::Mode::kInteractive;  // the mode in force this frame
  bool mode_switched = false;  // this frame started a switch (the request differed from the mode in force)
  bool switching = false;      // the targets are on the switch ramp (not yet the new mode's own)
  double replay_t_s = 0.0;     // replay: the clip's time (0 on the ramp, and on the frame the clip starts)
  kinematics::JointVector replay_qd, replay_tau;  // replay: the simulation's joint rates and torques
  Status render_status;
  std::size_t labels_placed = 0, labels_dropped = 0;  // the overlay's labels (no room: left out, counted)
  render::RenderStats render_stats;                   // the robot's draw (not the ghost's)
  float near_m = 0, far_m = 0;                        // the planes the robot was drawn with (from its extent as posed)
  std::array<std::int64_t, kStageCount> stage_ns{};
  bool deadline_missed = false;
};

// Counters kept over the run (telemetry).
struct PipelineStats {
  std::array<StageCounter, kStageCount> stages{};
  std::uint64_t frames = 0, deadline_misses = 0;
  std::uint64_t base_seen = 0, sensor_seen = 0, markers_detected = 0, detect_capped = 0;
  std::uint64_t base_lost_frames = 0, sensor_held_frames = 0, jumps_rejected = 0;
  std::uint64_t ik_solves = 0, ik_ok = 0, ik_out_of_reach = 0, ik_outside_limits = 0, ik_invalid = 0,
                ik_not_converged = 0, ik_singular = 0, ik_near_singular = 0;
  std::uint64_t ik_iterations_max = 0;
  std::uint64_t render_errors = 0;
  std::uint64_t collision_frames = 0;  // frames in which some link touched an obstacle
  // The dynamic follower: frames with a joint at its effort limit, its worst joint error to the target (rad | m).
  std::uint64_t follower_saturated_frames = 0;
  double follower_max_error = 0.0;
  std::uint64_t pen_picks = 0, pen_refused = 0,
                pen_restarts = 0;  // frames picked live / refused (collinear, too close, wrong side)
  int max_colliding_links = 0;
  double min_clearance_m = 1e9;
  // Mode switches taken (requests for the mode already in force are not switches), frames on the ramp (a switch's
  // or a replay's return to the start of a clip that ends elsewhere), those returns, and the mode in force after
  // the last frame.
  std::uint64_t mode_switches = 0, mode_ramp_frames = 0, replay_returns = 0;
  scene::Mode mode = scene::Mode::kInteractive;
};

// The switch ramp (a mode switch). Until the new mode has a target (interactive: marker 1 not solved yet) the
// joints brake at the ramp's acceleration to where they come to rest. Then the targets are the new mode's plus an
// offset that starts at (where the targets were - the new mode's target) with the rate they had, and fades to zero
// along a cubic Hermite curve over a duration chosen so that the fade adds at most the ramp's velocity (beyond the
// rate the targets had) and acceleration in every joint: the new mode's own motion is what it always is, the switch
// adds no step. Deterministic for the same inputs (time advances by the clamped frame steps); O(dof), no heap.
struct ModeRamp {
  bool active = false;
  bool blending = false;           // false: braking to `hold` (the new mode has no target yet)
  kinematics::JointVector q, qd;   // where the ramp is and its rate (braking)
  kinematics::JointVector hold;    // where the joints come to rest braking from the switch
  kinematics::JointVector p0, m0;  // blending: the offset from the new mode's target at the start, and its rate
  double t_s = 0.0, duration_s = 0.0;
  kinematics::JointVector v_max, a_max, lower, upper;  // per joint (make_workspace: the model's, scaled)
  kinematics::JointVector v_limit;  // the model's own velocity limits: the fastest rate a ramp starts from
};

// The fade's duration for an offset p0 with rate m0 under v, a: 1.5 |p0| / T <= v, and 6 |p0| / T^2 + 4 |m0| / T <= a
// (the largest slope and curvature of the Hermite basis), the longest over the joints.
double mode_blend_duration(const kinematics::JointVector& p0, const kinematics::JointVector& m0,
                           const kinematics::JointVector& v_max, const kinematics::JointVector& a_max) noexcept;

// One step of the switch ramp over `dt_s` (<= 0: no motion) toward `destination` (null: the new mode has no target
// yet, brake). True when the ramp has handed over: its q is then the destination.
bool step_mode_ramp(ModeRamp& ramp, const kinematics::JointVector* destination, double dt_s) noexcept;

struct PipelineWorkspace {
  // The detector's buffers are allocated here, once, for the camera's frame size.
  PipelineWorkspace(int frame_width, int frame_height) : detector(frame_width, frame_height) {}
  vision::DetectorWorkspace detector;
  vision::PoseHistory pose_history;
  tracking::BaseTracker base{1'000'000'000};
  tracking::SensorTracker sensor{tracking::SensorLimits{}};
  kinematics::IkWorkspace ik;
  kinematics::KinData kin_shown;
  kinematics::KinData kin_target;
  kinematics::KinData kin_dynamics;  // frame_dynamics' scratch
  StreamDerivatives stream;          // interactive: rates of the target stream
  kinematics::JointVector replay_qdd;
  FrameDynamics dynamics;  // this frame's (valid when dynamics.valid)
  DynamicFollower follower;
  pen::ThreePointPick pen_pick;
  pen::PickedFrame pen_last;  // the last pick (shown until the next)
  std::uint64_t pen_last_sequence = 0;
  std::unique_ptr<render::RasterTarget> raster;
  std::array<Pose3, limits::kMaxBodies> T_cam_body{};
  std::array<render::BodyStyle, limits::kMaxBodies> body_styles{};     // the ghost
  std::array<render::BodyStyle, limits::kMaxBodies> solid_styles{};    // the robot: colliding links in red
  StaticVector<std::pair<int, Pose3>, kMaxSceneMarkers> marker_poses;  // (marker index, T_cam_marker) this frame
  // Each declared marker's corner bounding box in the last frame it was found (x0, y0, x1, y1), and how many
  // frames ago that was, counting this one as 1 (0: never found, or gone longer than the window search keeps
  // looking): where the full-resolution window search looks, for a few frames.
  std::array<std::array<double, 4>, kMaxSceneMarkers> marker_box{};
  std::array<int, kMaxSceneMarkers> marker_frames_since{};
  std::size_t window_turn = 0;       // the marker the window search considers first (round robin)
  kinematics::JointVector q_target;  // what the arm is asked to do (the mode's target, or the switch ramp's)
  bool q_target_valid = false;
  kinematics::JointVector q_mode;     // the mode's own target: the IK solution (also its seed) or the replay sample
  kinematics::JointVector q_rate;     // the rate of q_target over the last frame (the ramp starts with it)
  std::int64_t last_capture_ns = -1;  // the previous frame's
  scene::Mode mode = scene::Mode::kInteractive;  // the mode in force
  ModeRamp ramp;
  bool clip_returns = false;          // the replay clip ends away from its start: between plays the ramp takes it back
  bool ik_since_switch = true;        // interactive: a target solved since the last switch to it
  std::int64_t replay_start_ns = -1;  // the capture time at which the clip is at t = 0 (-1: not started)
  Pose3 last_tool;
  std::int64_t last_tool_ns = 0;
  bool have_last_tool = false;
  FrameReport report;
  PipelineStats stats;
};

// Start-up: allocates the workspace (detector buffers, raster target) for the model's camera.
std::unique_ptr<PipelineWorkspace> make_workspace(const PipelineModel& model);

struct FrameInput {
  ImageView<const Gray8> gray;   // what the detector reads
  ImageView<const Rgb8> colour;  // what the robot is drawn over (same size)
  std::int64_t capture_ns = 0;   // monotonic (or simulated) time of the exposure
  std::uint64_t sequence = 0;
  const CanSnapshot* can = nullptr;  // the bus as last seen; null when CAN is off
  // False: the timing bar shows no measured times (lockstep runs: the picture is then the same on every machine
  // and build, and per-frame hashes compare; `arkin run --lockstep`).
  bool measured_timings = true;
  // The operator asked for the pen's pick to start again (the live view's re-pick control): the points taken so
  // far are dropped.
  bool restart_pick = false;
  // The mode asked for (the live view's mode control); none: keep the mode in force. A mode the scene cannot run
  // (mode_available() false) is ignored.
  std::optional<scene::Mode> mode;
};

// Whether the scene can run `mode`: replay needs the trajectory, interactive the sensor marker (marker 1).
bool mode_available(const PipelineModel& model, scene::Mode mode) noexcept;

// The translucent ghost of the target pose as the loop draws it: sets every entry of `styles` (one per body)
// to `colour` at the ghost's opacity and returns the draw options that use them (one pass, nearest first: the
// links are convex and do not interpenetrate, so no depth pre-pass is needed).
render::DrawOptions ghost_draw_options(std::span<render::BodyStyle> styles, Rgb8 colour) noexcept;

// One frame: writes the picture into `out` (same size as the input) and the joint targets to send into
// `targets`. Returns the report (also in ws.report).
const FrameReport& process_frame(const PipelineModel& model, PipelineWorkspace& ws, const FrameInput& input,
                                 ImageView<Rgb8> out, JointTargets& targets) noexcept;

}  // namespace arkin::loop
