// The frame pipeline on the demo scene, frame by frame on simulated time, with the in-process arm on the
// loopback bus: each phase of the scripted hand gives the documented behaviour, and nothing allocates.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "base/heap_guard.hpp"
#include "firmware_like/loop/can_link.hpp"
#include "firmware_like/loop/frame_pipeline.hpp"
#include "firmware_like/loop/loop_setup.hpp"
#include "firmware_like/synthetic/synthetic_camera.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/ik_result.hpp"
#include "render/scene_extent.hpp"

namespace {

using namespace arkin;
using namespace arkin::loop;

constexpr double kFps = 60.0;
constexpr std::int64_t kFramePeriod = 16'666'667;

std::string demo_scene_path() {
  return std::string(ARKIN_SOURCE_DIR) + "/scenes/demo.toml";
}

// The loop's frame thread and CAN cycles, in one thread on simulated time (what --lockstep runs).
struct Rig {
  scene::Scene scene;
  std::unique_ptr<LoopResources> res;
  std::unique_ptr<PipelineWorkspace> ws;
  std::unique_ptr<demo::SyntheticCamera> camera;
  std::unique_ptr<CanLink> can;
  std::unique_ptr<hal::CameraFrame> frame = std::make_unique<hal::CameraFrame>();
  std::unique_ptr<StaticImage<Rgb8, limits::kMaxFrameWidth, limits::kMaxFrameHeight>> out =
      std::make_unique<StaticImage<Rgb8, limits::kMaxFrameWidth, limits::kMaxFrameHeight>>();
  CanSnapshot snapshot;
  demo::ScriptedFrame script;
  std::int64_t t0 = 1'000'000'000;

  std::optional<scene::Mode> mode;  // the mode asked for in every frame (the live view's control); none: keep

  // width, height: the camera's frame size instead of the scene's (0: the scene's). trajectory: a [replay]
  // trajectory for the (interactive) demo scene.
  explicit Rig(bool with_can = true, int width = 0, int height = 0, const std::string& trajectory = "") {
    scene::LoadResult loaded = scene::load_scene(demo_scene_path());
    EXPECT_TRUE(loaded.scene) << loaded.errors;
    scene = *loaded.scene;
    scene.trajectory = trajectory;
    if (width > 0) {
      scene.camera.width = width;
      scene.camera.height = height;
    }
    SetupResult setup = build_pipeline(scene);
    EXPECT_TRUE(setup.resources) << setup.error;
    res = std::move(setup.resources);
    ws = make_workspace(res->model);
    demo::SyntheticCameraConfig sc;
    sc.camera = res->model.camera;
    sc.family = res->base_family;
    sc.base_marker_side_m = 0.08;
    sc.sensor_marker_side_m = 0.07;
    sc.reach_m = res->reach_m;
    sc.fps = kFps;
    sc.clutter_shapes = 8;  // lighter frames: the test is about the loop, not the detector
    camera = std::make_unique<demo::SyntheticCamera>(sc);
    (void)out->reshape(sc.camera.width, sc.camera.height);
    if (with_can) {
      CanLinkConfig cc;
      cc.node_ids = scene.can.nodes;
      cc.period_ns = scene.can.period_ns;
      cc.joint_limits = res->joint_limits;
      std::string error;
      can = CanLink::open(cc, error);
      EXPECT_TRUE(can) << error;
      restrict_to_bus_limits(*res, can->bus_config());
      std::int64_t end = 0;
      EXPECT_TRUE(can->bring_up(t0, end, error)) << error;
      t0 = end;
    }
  }

  [[nodiscard]] const PipelineModel& model() const { return res->model; }
  static std::uint64_t sequence_at(double seconds) { return static_cast<std::uint64_t>(seconds * kFps) + 1; }

  const FrameReport& step(std::uint64_t sequence) {
    EXPECT_TRUE(camera->capture(sequence, *frame, &script));
    frame->capture_ns = t0 + static_cast<std::int64_t>(sequence - 1) * kFramePeriod;
    if (can && can->snapshots().acquire()) snapshot = can->snapshots().read_slot();
    JointTargets local;
    JointTargets& targets = can ? can->targets().write_slot() : local;
    FrameInput input;
    input.gray = frame->gray.view();
    input.colour = frame->rgb.view();
    input.capture_ns = frame->capture_ns;
    input.sequence = sequence;
    input.can = can ? &snapshot : nullptr;
    input.mode = mode;
    const FrameReport& r = process_frame(model(), *ws, input, out->view(), targets);
    if (can) {
      can->targets().publish();
      can->advance_to(frame->capture_ns + kFramePeriod - 1, false);
    }
    return r;
  }

  // Frames [from, to) seconds of the script.
  void run(double from, double to) {
    for (std::uint64_t s = sequence_at(from); s < sequence_at(to); ++s) step(s);
  }
};

double tool_error_m(const kinematics::RobotModel& robot, const kinematics::JointVector& q, const Pose3& target) {
  kinematics::KinData data;
  return (kinematics::tool_pose(robot, data, q).t - target.t).norm();
}

TEST(LoopPipeline, DemoSceneBuildsWithBothMarkersAndTheRobot) {
  Rig rig(false);
  ASSERT_TRUE(rig.res);
  EXPECT_EQ(rig.model().markers.size(), 2u);
  EXPECT_GE(rig.model().base_marker, 0);
  EXPECT_GE(rig.model().sensor_marker, 0);
  EXPECT_EQ(rig.model().robot->dof, 6);
  EXPECT_GT(rig.res->meshes.triangles().size(), 100u);
  EXPECT_NEAR(rig.res->reach_m, 0.6, 0.15);  // seed arm: 0.15 m shoulder + ~0.53 m reach
  // T_marker1_ee from the scene: 2 cm above the marker, z flipped.
  EXPECT_NEAR(rig.model().T_marker1_ee.t.z(), 0.02, 1e-12);
  EXPECT_NEAR(rig.model().T_marker1_ee.R(2, 2), -1.0, 1e-12);
}

// The demo camera looks at a still table: between two frames half a second apart only the hand's and the base's
// markers (and their blur) change; the clutter does not.
TEST(SyntheticCamera, TheTableStaysPutWhileTheMarkersMove) {
  Rig rig(false);
  ASSERT_TRUE(rig.res);
  demo::SyntheticCameraConfig sc = rig.camera->config();
  sc.noise_sigma = 0.0;
  demo::SyntheticCamera camera(sc);
  hal::CameraFrame& a = *rig.frame;
  auto b = std::make_unique<hal::CameraFrame>();
  ASSERT_TRUE(camera.capture(Rig::sequence_at(1.0), a));
  ASSERT_TRUE(camera.capture(Rig::sequence_at(1.5), *b));
  const int w = sc.camera.width, h = sc.camera.height;
  int differing = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) differing += a.gray.view().row(y)[x] != b->gray.view().row(y)[x] ? 1 : 0;
  }
  EXPECT_GT(differing, 0) << "the markers did not move";
  EXPECT_LT(differing, w * h / 10) << "more than the markers changed";
}

TEST(LoopPipeline, FullHdCamerasLandscapeAndPortraitRunWithoutTouchingTheHeap) {
  for (const auto& [w, h] : {std::pair{1920, 1080}, std::pair{1080, 1920}}) {
    Rig rig(false, w, h);
    ASSERT_TRUE(rig.res);
    EXPECT_EQ(rig.ws->detector.max_width(), w);  // the detector's workspace is built for the camera
    EXPECT_TRUE(rig.ws->detector.fits(w, h));
    rig.run(0.0, 0.2);
    arkin::heap_guard::Scope guard;
    int tracked = 0;
    for (std::uint64_t s = Rig::sequence_at(0.2); s < Rig::sequence_at(0.4); ++s) {
      const FrameReport& r = rig.step(s);
      EXPECT_TRUE(r.detect_status.is_ok()) << r.detect_status.message();
      tracked += r.base_state == tracking::BaseState::kTracking ? 1 : 0;
    }
    EXPECT_EQ(guard.allocations(), 0U) << w << "x" << h;
    EXPECT_GT(tracked, 0) << w << "x" << h;
  }
  // Larger than 1920 x 1080 either way: a start-up error that says so.
  scene::LoadResult loaded = scene::load_scene(demo_scene_path());
  ASSERT_TRUE(loaded.scene);
  scene::Scene big = *loaded.scene;
  big.camera.width = 1920;
  big.camera.height = 1200;
  const SetupResult setup = build_pipeline(big);
  EXPECT_FALSE(setup.resources);
  EXPECT_NE(setup.error.find("either orientation"), std::string::npos) << setup.error;
}

TEST(LoopPipeline, ArmFollowsTheSensorWithoutTouchingTheHeap) {
  Rig rig;
  ASSERT_TRUE(arkin::heap_guard::active());
  // Warm up (first detections, trackers), then two seconds of the circle under the guard.
  rig.run(0.0, 0.5);
  arkin::heap_guard::Scope guard;
  double worst_ik_error = 0.0;
  int solved = 0;
  for (std::uint64_t s = Rig::sequence_at(0.5); s < Rig::sequence_at(2.5); ++s) {
    const FrameReport& r = rig.step(s);
    ASSERT_EQ(r.base_state, tracking::BaseState::kTracking) << s;
    if (r.sensor_state != tracking::SensorState::kTracking) continue;
    ASSERT_TRUE(r.ik_ran);
    EXPECT_EQ(r.ik.status, kinematics::IkStatus::kOk) << s;
    EXPECT_TRUE(r.targets_valid);
    worst_ik_error = std::max(worst_ik_error, tool_error_m(*rig.model().robot, r.q_target, rig.script.T_base_target));
    ++solved;
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_GT(solved, 100);
  // The target comes from the marker pose: the tool lands within a few millimetres of the scripted one.
  EXPECT_LT(worst_ik_error, 0.01);
  // The arm (measured over CAN) follows the target within the gate's rate limits.
  const FrameReport& last = rig.ws->report;
  double lag = 0.0;
  for (int i = 0; i < rig.model().robot->dof; ++i) lag = std::max(lag, std::fabs(last.q_shown[i] - last.q_target[i]));
  EXPECT_LT(lag, 0.15);
  EXPECT_EQ(rig.can->master().safe_stop, hal::SafeStopReason::kNone);
  rig.can->drain(rig.can->next_cycle_ns());
  EXPECT_EQ(hal::tpdo_lost(rig.can->bus_config(), rig.can->master()), 0u);
  EXPECT_EQ(rig.can->master().counters.tpdo_late, 0u);
}

TEST(LoopPipeline, EveryDynamicsOverlayDrawsWithoutTouchingTheHeapAndTorquesAreComputed) {
  Rig with(false), without(false);
  with.res->model.overlays = scene::Overlays{true, true, true, true, true, true, true};
  without.res->model.overlays = scene::Overlays{false, false, false, false, false, false, false};
  with.run(0.0, 0.5);
  without.run(0.0, 0.5);
  arkin::heap_guard::Scope guard;
  std::size_t most_labels = 0;
  for (std::uint64_t s = Rig::sequence_at(0.5); s < Rig::sequence_at(1.5); ++s) {
    const FrameReport& r = with.step(s);
    most_labels = std::max(most_labels, r.labels_placed);
  }
  EXPECT_EQ(guard.allocations(), 0u);
  const FrameDynamics& d = with.ws->dynamics;
  ASSERT_TRUE(d.valid);
  // Interactive: no torques come with the targets; RNEA gives them, and gravity loads the shoulder.
  EXPECT_EQ(d.tau_source, TorqueSource::kComputed);
  EXPECT_GT(d.tau.cwiseAbs().maxCoeff(), 0.1);
  // Marker names, target, v, a, every joint's torque and reactions, the mount: far more than the status text.
  EXPECT_GE(most_labels, 12u);
  // The same frame with and without the overlays differs (they are drawn, not only computed).
  const std::uint64_t last = Rig::sequence_at(1.5);
  for (std::uint64_t s = Rig::sequence_at(0.5); s <= last; ++s) without.step(s);
  with.step(last);
  int differing = 0;
  for (int y = 0; y < with.out->view().height(); ++y) {
    for (int x = 0; x < with.out->view().width(); ++x) {
      const Rgb8 a = with.out->view().at(x, y), b = without.out->view().at(x, y);
      differing += (a.r != b.r || a.g != b.g || a.b != b.b) ? 1 : 0;
    }
  }
  EXPECT_GT(differing, 2000);
}

TEST(LoopPipeline, TheDynamicFollowerIsDrawnBehindTheTargetWithoutTouchingTheHeap) {
  Rig rig(false);
  PipelineModel& model = rig.res->model;
  model.follower.enabled = true;
  model.follower_gains = follower_gains(*model.robot, model.follower);
  model.overlays = scene::Overlays{true, true, true, true, true, true, true};
  rig.run(0.0, 0.5);
  arkin::heap_guard::Scope guard;
  double most_behind = 0.0;
  for (std::uint64_t s = Rig::sequence_at(0.5); s < Rig::sequence_at(2.5); ++s) {
    const FrameReport& r = rig.step(s);
    for (int i = 0; i < model.robot->dof; ++i)
      most_behind = std::max(most_behind, std::fabs(r.q_target[i] - r.q_shown[i]));
    ASSERT_TRUE(r.q_shown.allFinite());
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(rig.ws->dynamics.tau_source, TorqueSource::kFollower);
  EXPECT_EQ(rig.ws->dynamics.tau, rig.ws->follower.tau());
  // The hand moves: the simulated arm lags the kinematic target, but follows it (no runaway).
  EXPECT_GT(most_behind, 0.005);
  EXPECT_LT(most_behind, 0.5);
  EXPECT_EQ(rig.ws->follower.restarts(), 0u);
  EXPECT_GE(rig.ws->stats.follower_max_error, most_behind);  // the warm-up counts too
}

// The robot's meshes scaled by k about each body's origin (a model in other units than its kinematics).
render::MeshSet scaled_meshes(const render::MeshSet& in, float k) {
  render::MeshSetBuilder builder;
  std::vector<render::MeshVertex> vertices;
  std::vector<render::MeshTriangle> triangles;
  for (const render::Mesh& mesh : in.meshes()) {
    vertices.assign(in.vertices().begin() + mesh.first_vertex,
                    in.vertices().begin() + mesh.first_vertex + mesh.vertex_count);
    for (render::MeshVertex& v : vertices) {
      for (float& p : v.position) p *= k;
    }
    triangles.assign(in.triangles().begin() + mesh.first_triangle,
                     in.triangles().begin() + mesh.first_triangle + mesh.triangle_count);
    for (render::MeshTriangle& t : triangles) {
      for (std::uint32_t& i : t.v) i -= mesh.first_vertex;
    }
    EXPECT_TRUE(builder.add_mesh(mesh, vertices, triangles)) << builder.error();
  }
  return builder.build();
}

// The loop's planes come from the robot's extent as posed: the demo arm gets a near plane under 2 cm and a far
// plane just beyond it; a robot whose meshes are 100 times larger (its far parts beyond the scene camera's fixed
// 20 m far plane, as a model in centimetres read as metres) is still drawn to its far end.
TEST(LoopPipeline, NearAndFarPlanesFollowTheRobotsExtent) {
  for (const float k : {1.0f, 100.0f}) {
    SCOPED_TRACE(k);
    Rig rig(false);
    if (k != 1.0f) rig.res->meshes = scaled_meshes(rig.res->meshes, k);
    rig.run(0.0, 0.3);
    const FrameReport& r = rig.step(Rig::sequence_at(0.3));
    ASSERT_EQ(r.base_state, tracking::BaseState::kTracking);
    ASSERT_TRUE(r.render_status) << r.render_status.message();
    const std::size_t bodies = rig.model().robot->bodies.size();
    std::vector<Pose3> T_cam_body(bodies);
    kinematics::KinData kin;
    (void)kinematics::forward_kinematics(*rig.model().robot, kin, r.q_shown);
    for (std::size_t b = 0; b < bodies; ++b) {
      T_cam_body[b] = r.T_cam_base * kinematics::body_pose(*rig.model().robot, kin, static_cast<int>(b));
    }
    const render::SceneExtent extent = render::scene_extent(*rig.model().meshes, T_cam_body);
    EXPECT_GE(r.far_m, extent.farthest_z);
    EXPECT_LE(r.near_m, 0.02f);
    EXPECT_GT(r.render_stats.triangles_drawn, 0u);
    EXPECT_GT(r.render_stats.pixels_written, 0u);
    if (k == 100.0f) {
      EXPECT_GT(extent.farthest_z, 20.0);  // beyond the scene camera's fixed far plane
      EXPECT_GT(r.far_m, 20.0f);
    } else {
      EXPECT_LT(r.far_m, 20.0f);
    }
  }
}

TEST(LoopPipeline, UnreachableTargetGoesToTheNearestPoseAndSaysSo) {
  Rig rig(false);
  rig.run(9.0, 10.5);
  const FrameReport& r = rig.step(Rig::sequence_at(10.5));
  ASSERT_TRUE(r.ik_ran);
  EXPECT_FALSE(rig.script.target_reachable);
  EXPECT_EQ(r.ik.status, kinematics::IkStatus::kOutOfReach);
  EXPECT_GT(r.ik.position_error_m, 0.05);
  EXPECT_TRUE(r.targets_valid);
  for (int i = 0; i < rig.model().robot->dof; ++i) {
    EXPECT_GE(r.q_target[i], rig.model().robot->dof_limits[static_cast<std::size_t>(i)].lower);
    EXPECT_LE(r.q_target[i], rig.model().robot->dof_limits[static_cast<std::size_t>(i)].upper);
  }
  EXPECT_GT(rig.ws->stats.ik_out_of_reach, 0u);
}

TEST(LoopPipeline, SensorLossHoldsAndAJumpIsRejected) {
  Rig rig(false);
  rig.run(11.5, 12.2);
  const kinematics::JointVector before = rig.ws->report.q_target;
  double moved = 0.0;
  for (std::uint64_t s = Rig::sequence_at(12.2); s < Rig::sequence_at(13.9); ++s) {
    const FrameReport& r = rig.step(s);
    EXPECT_FALSE(r.sensor_seen) << s;
    EXPECT_NE(r.sensor_state, tracking::SensorState::kTracking);
    EXPECT_TRUE(r.targets_valid);  // holding the last target
    moved = std::max(moved, (r.q_target - before).cwiseAbs().maxCoeff());
  }
  EXPECT_EQ(moved, 0.0);
  // 14.0 - 14.1 s: marker 1 reported 35 cm away — rejected, the target does not follow.
  const std::uint64_t jumps_before = rig.ws->stats.jumps_rejected;
  double worst_step = 0.0;
  kinematics::JointVector previous = rig.ws->report.q_target;
  for (std::uint64_t s = Rig::sequence_at(13.9); s < Rig::sequence_at(14.4); ++s) {
    const FrameReport& r = rig.step(s);
    worst_step = std::max(worst_step, (r.q_target - previous).cwiseAbs().maxCoeff());
    previous = r.q_target;
  }
  EXPECT_GT(rig.ws->stats.jumps_rejected, jumps_before);
  EXPECT_LT(worst_step, 0.2);
  EXPECT_EQ(rig.ws->report.sensor_state, tracking::SensorState::kTracking);
}

TEST(LoopPipeline, BaseLossHoldsThePoseThenStopsCommanding) {
  Rig rig;
  rig.run(15.0, 16.0);
  ASSERT_TRUE(rig.ws->report.targets_valid);
  // Hidden at 16 s: held for base_hold_s = 1 s ...
  const FrameReport& held = rig.step(Rig::sequence_at(16.5));
  EXPECT_FALSE(held.base_seen);
  EXPECT_EQ(held.base_state, tracking::BaseState::kHolding);
  EXPECT_TRUE(held.targets_valid);
  rig.run(16.5 + 1.0 / kFps, 16.99);
  // ... seen again at 17 s; had it stayed hidden the base would be invalid (checked on a longer loss below).
  EXPECT_TRUE(rig.ws->report.base_state == tracking::BaseState::kLost ||
              rig.ws->report.base_state == tracking::BaseState::kHolding);

  Rig longer(false);
  PipelineModel model = longer.model();
  model.base_hold_ns = 200'000'000;  // 0.2 s
  longer.res->model = model;
  longer.ws = make_workspace(longer.res->model);
  longer.run(15.5, 16.0);
  for (std::uint64_t s = Rig::sequence_at(16.0); s < Rig::sequence_at(16.9); ++s) longer.step(s);
  EXPECT_EQ(longer.ws->report.base_state, tracking::BaseState::kLost);
  EXPECT_FALSE(longer.ws->report.targets_valid);
  EXPECT_GT(longer.ws->stats.base_lost_frames, 0u);
}

TEST(LoopPipeline, StretchedArmAtTheFarPointIsSingularAndFlagged) {
  Rig rig(false);
  rig.run(9.0, 10.4);
  const FrameReport& r = rig.step(Rig::sequence_at(10.5));
  ASSERT_TRUE(r.ik_ran);
  EXPECT_NE(r.ik.singularity & kinematics::kSingularElbow, 0);  // stretched: the elbow branches coincide
  EXPECT_TRUE(r.near_singular);
  EXPECT_GT(rig.ws->stats.ik_near_singular, 0u);
}

TEST(LoopPipeline, OverheadPassKeepsTheArmInsideItsLimitsAndRates) {
  // 17 - 19 s: over the base with the wrist bending to its limit, then the solution switches branch.
  Rig rig;
  rig.run(16.0, 17.0);
  const kinematics::RobotModel& robot = *rig.model().robot;
  const hal::GateModel& gate = rig.can->bus_config().gate;
  hal::JointArray previous = rig.snapshot.commanded;
  double worst_rate_excess = 0.0;
  for (std::uint64_t s = Rig::sequence_at(17.0); s < Rig::sequence_at(19.0); ++s) {
    const FrameReport& r = rig.step(s);
    ASSERT_TRUE(r.q_target.allFinite()) << s;
    for (int i = 0; i < robot.dof; ++i) {
      const auto j = static_cast<std::size_t>(i);
      ASSERT_GE(r.q_target[i], robot.dof_limits[j].lower) << s;
      ASSERT_LE(r.q_target[i], robot.dof_limits[j].upper) << s;
      // What goes to the arm never moves faster than the gate allows, whatever the IK does. Between two
      // frames the bus runs 4 or 5 SYNC periods (4 ms against 16.7 ms): allow the longer span.
      const double span_s = 1.0 / kFps + static_cast<double>(gate.period_ns) * 1e-9;
      const double rate = std::fabs(rig.snapshot.commanded[j] - previous[j]) / span_s;
      worst_rate_excess = std::max(worst_rate_excess, rate - gate.limits[j].v_max);
    }
    previous = rig.snapshot.commanded;
  }
  EXPECT_LT(worst_rate_excess, 1e-9);
  EXPECT_GT(rig.ws->stats.ik_ok, 60u);
  EXPECT_EQ(rig.can->master().safe_stop, hal::SafeStopReason::kNone);
}

TEST(LoopPipeline, GarbageFramesGiveNoMarkersAndNoCrash) {
  Rig rig(false);
  auto noise = std::make_unique<hal::CameraFrame>();
  const int w = rig.model().camera.width, h = rig.model().camera.height;
  ASSERT_TRUE(noise->gray.reshape(w, h));
  ASSERT_TRUE(noise->rgb.reshape(w, h));
  std::uint32_t x = 12345;
  for (int y = 0; y < h; ++y) {
    for (int i = 0; i < w; ++i) {
      x = x * 1664525u + 1013904223u;
      noise->gray.view().at(i, y) = static_cast<Gray8>(x >> 24);
      noise->rgb.view().at(i, y) = Rgb8{static_cast<std::uint8_t>(x >> 24), 0, 0};
    }
  }
  arkin::heap_guard::Scope guard;
  JointTargets targets;
  for (int k = 1; k <= 5; ++k) {
    FrameInput input;
    input.gray = noise->gray.view();
    input.colour = noise->rgb.view();
    input.capture_ns = k * kFramePeriod;
    input.sequence = static_cast<std::uint64_t>(k);
    const FrameReport& r = process_frame(rig.model(), *rig.ws, input, rig.out->view(), targets);
    EXPECT_FALSE(r.base_seen);
    EXPECT_FALSE(r.targets_valid);
    EXPECT_FALSE(targets.valid);
  }
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(LoopPipeline, LinksTouchingAnObstacleAreCountedAndDrawnRed) {
  // The demo scene plus a box around the robot's foot: the base link touches it in every frame, the mug
  // (0.25, 0.15) stays clear of the arm at home.
  scene::LoadResult loaded = scene::load_scene(demo_scene_path());
  ASSERT_TRUE(loaded.scene) << loaded.errors;
  scene::Obstacle box;
  box.name = "crate";
  box.shape = scene::ObstacleShape::kBox;
  box.T_base_obstacle = Pose3::translation({0.0, 0.0, 0.05});
  box.size = {0.3, 0.3, 0.1};
  loaded.scene->obstacles.push_back(box);
  SetupResult setup = build_pipeline(*loaded.scene);
  ASSERT_TRUE(setup.resources) << setup.error;
  ASSERT_NE(setup.resources->model.interference, nullptr);
  ASSERT_EQ(setup.resources->model.obstacles.size(), 2u);
  Rig rig(false);
  rig.res = std::move(setup.resources);
  rig.ws = make_workspace(rig.model());
  rig.run(0.0, 0.5);
  const FrameReport& r = rig.ws->report;
  EXPECT_GT(r.interference.colliding_links, 0);
  EXPECT_TRUE(r.interference.colliding_obstacles & 2u);   // the crate (obstacle 1)
  EXPECT_FALSE(r.interference.colliding_obstacles & 1u);  // not the mug
  EXPECT_GT(r.interference.clearance_m[0], 0.0);
  EXPECT_EQ(rig.ws->stats.collision_frames, rig.ws->stats.frames);
  bool some_red = false;
  for (std::size_t b = 0; b < rig.model().robot->bodies.size(); ++b)
    some_red = some_red || rig.ws->solid_styles[b].override_color;
  EXPECT_TRUE(some_red);
}

// A 2 s clip for the seed arm (t, q1..q6), well inside its limits, starting away from the demo's interactive pose.
std::string write_clip() {
  const std::string path = testing::TempDir() + "/mode_switch_clip.csv";
  std::ofstream out(path);
  out << "t,q1,q2,q3,q4,q5,q6\n";
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.01 * k, w = 3.141592653589793 * t;
    out << t << "," << -0.8 + 0.3 * std::sin(w) << "," << 0.4 << "," << 0.9 - 0.2 * std::cos(w) << ",0.3,"
        << 0.5 + 0.1 * std::sin(w) << ",-0.4\n";
  }
  return path;
}

kinematics::JointVector uniform(int n, double value) {
  kinematics::JointVector v;
  v.setConstant(n, value);
  return v;
}

// A ramp of n joints at 0 moving at `rate` (v_max 1 rad/s, a_max 4 rad/s^2, limits +-3 rad).
ModeRamp ramp_at_zero(int n, double rate) {
  ModeRamp ramp;
  ramp.v_max = uniform(n, 1.0);
  ramp.a_max = uniform(n, 4.0);
  ramp.lower = uniform(n, -3.0);
  ramp.upper = uniform(n, 3.0);
  ramp.q = uniform(n, 0.0);
  ramp.qd = uniform(n, rate);
  ramp.active = true;
  return ramp;
}

TEST(ModeRamp, FadesOntoAStillDestinationWithinItsLimitsAndLandsOnIt) {
  ModeRamp ramp = ramp_at_zero(2, 0.0);
  ramp.q[1] = 0.5;
  kinematics::JointVector destination(2);
  destination << 2.0, 0.4;
  // 1.5 |p0| / v = 3 s; (sqrt(24 a |p0|)) / (2 a) = 1.37 s: the velocity bound sets the duration.
  EXPECT_NEAR(mode_blend_duration(ramp.q - destination, ramp.qd, ramp.v_max, ramp.a_max), 3.0, 1e-12);
  const double dt = 1.0 / 60.0;
  std::vector<kinematics::JointVector> q{ramp.q, ramp.q};
  int frames = 0;
  while (!step_mode_ramp(ramp, &destination, dt) && frames < 1000) {
    q.push_back(ramp.q);
    ++frames;
  }
  q.push_back(ramp.q);
  EXPECT_EQ(frames, 179);  // 3 s at 60 fps: the 180th step lands
  EXPECT_EQ(ramp.q, destination);
  double v_worst = 0.0, a_worst = 0.0;
  for (std::size_t k = 2; k < q.size(); ++k) {
    for (int j = 0; j < 2; ++j) {
      v_worst = std::max(v_worst, std::fabs(q[k][j] - q[k - 1][j]) / dt);
      a_worst = std::max(a_worst, std::fabs(q[k][j] - 2.0 * q[k - 1][j] + q[k - 2][j]) / (dt * dt));
    }
  }
  EXPECT_LE(v_worst, 1.0);
  EXPECT_LE(a_worst, 4.0);
  EXPECT_GT(v_worst, 0.95);  // the bound is what sets the pace, not a much slower move
}

TEST(ModeRamp, BrakesToRestWithoutADestinationThenFadesFromItsRate) {
  ModeRamp ramp = ramp_at_zero(1, 1.0);
  ramp.hold = uniform(1, 0.125);  // 1^2 / (2 * 4): where it comes to rest
  const double dt = 1.0 / 60.0;
  double q_prev = 0.0, v_prev = 1.0, a_worst = 0.0;
  for (int k = 0; k < 60; ++k) {
    EXPECT_FALSE(step_mode_ramp(ramp, nullptr, dt));
    const double v = (ramp.q[0] - q_prev) / dt;
    a_worst = std::max(a_worst, std::fabs(v - v_prev) / dt);
    q_prev = ramp.q[0];
    v_prev = v;
  }
  EXPECT_NEAR(ramp.q[0], 0.125, 1e-9);  // at rest on the hold point, never past it
  EXPECT_NEAR(ramp.qd[0], 0.0, 1e-9);
  EXPECT_LE(a_worst, 4.0 + 1e-9);
  // A destination arrives: the fade starts from the ramp's own state (no step on the first frame).
  const kinematics::JointVector destination = uniform(1, -0.5);
  EXPECT_FALSE(step_mode_ramp(ramp, &destination, dt));
  EXPECT_LT(std::fabs(ramp.q[0] - 0.125), 4.0 * dt * dt);
}

TEST(LoopPipeline, ModeSwitchRampsToTheClipRestartsItAtZeroAndBackWithoutTouchingTheHeap) {
  Rig rig(false, 0, 0, write_clip());
  ASSERT_TRUE(rig.res);
  const PipelineModel& model = rig.model();
  ASSERT_NE(model.trajectory, nullptr);  // loaded although the scene starts interactive
  EXPECT_EQ(model.start_mode, scene::Mode::kInteractive);
  EXPECT_TRUE(mode_available(model, scene::Mode::kReplay));
  EXPECT_TRUE(mode_available(model, scene::Mode::kInteractive));
  rig.run(0.0, 1.0);
  ASSERT_TRUE(rig.ws->report.targets_valid);
  const int dof = model.robot->dof;
  const double dt = 1.0 / kFps;
  arkin::heap_guard::Scope guard;
  rig.mode = scene::Mode::kReplay;
  std::uint64_t s = Rig::sequence_at(1.0);
  kinematics::JointVector before = rig.ws->report.q_target, before2 = before;
  double a_worst = 0.0, v_worst = 0.0;
  int ramp_frames = 0;
  for (;; ++s) {
    const FrameReport& r = rig.step(s);
    ASSERT_EQ(r.mode, scene::Mode::kReplay);
    EXPECT_EQ(r.mode_switched, ramp_frames == 0);
    for (int j = 0; j < dof; ++j) {
      // Within the joints' limits: the fade adds at most half of them to the rate the targets had.
      const kinematics::DofLimits& l = model.robot->dof_limits[static_cast<std::size_t>(j)];
      v_worst = std::max(v_worst, std::fabs(r.q_target[j] - before[j]) / dt / l.velocity);
      if (ramp_frames > 0) {
        a_worst =
            std::max(a_worst, std::fabs(r.q_target[j] - 2.0 * before[j] + before2[j]) / (dt * dt) / l.acceleration);
      }
    }
    before2 = before;
    before = r.q_target;
    if (!r.switching) break;
    EXPECT_EQ(r.replay_t_s, 0.0);  // the clip waits at its start
    ASSERT_LT(++ramp_frames, 600);
  }
  EXPECT_GT(ramp_frames, 10);
  EXPECT_LE(v_worst, 1.0);
  EXPECT_LE(a_worst, 1.0);
  // The frame the ramp lands is the clip's t = 0; then its samples, frame by frame.
  EXPECT_EQ(rig.ws->report.replay_t_s, 0.0);
  const kinematics::JointVector& first = model.trajectory->q.front();
  for (int j = 0; j < dof; ++j) EXPECT_NEAR(rig.ws->report.q_target[j], first[j], 1e-12);
  for (int n = 1; n <= 30; ++n) {
    const FrameReport& r = rig.step(++s);
    EXPECT_FALSE(r.switching);
    EXPECT_NEAR(r.replay_t_s, n * dt, 1e-6);
    EXPECT_NEAR(r.q_target[0], -0.8 + 0.3 * std::sin(3.141592653589793 * r.replay_t_s), 1e-4);
    EXPECT_FALSE(r.ik_ran);
  }
  // Back to interactive: a ramp again (braking, then the fade onto the hand's IK), then IK targets.
  rig.mode = scene::Mode::kInteractive;
  int back = 0;
  for (; back < 900; ++back) {
    const FrameReport& r = rig.step(++s);
    ASSERT_EQ(r.mode, scene::Mode::kInteractive);
    if (!r.switching) break;
  }
  EXPECT_GT(back, 0);
  EXPECT_LT(back, 900);
  const FrameReport& r = rig.step(++s);
  EXPECT_FALSE(r.switching);
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(rig.ws->stats.mode_switches, 2u);
  EXPECT_EQ(rig.ws->stats.mode_ramp_frames, static_cast<std::uint64_t>(ramp_frames + back));
  EXPECT_EQ(rig.ws->stats.mode, scene::Mode::kInteractive);
}

// A clip whose last sample is 1 rad from its first (joint 1 from -0.8 to 0.2 in 2 s).
std::string write_one_way_clip() {
  const std::string path = testing::TempDir() + "/one_way_clip.csv";
  std::ofstream out(path);
  out << "t,q1,q2,q3,q4,q5,q6\n";
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.01 * k;
    out << t << "," << -0.8 + 0.5 * t << ",0.4,0.7,0.3,0.5,-0.4\n";
  }
  return path;
}

// Replay loops its clip. A clip that ends elsewhere goes back to its start on the ramp (within the joints' limits,
// the clip's time held at 0), then plays again from t = 0; a clip that ends where it starts loops without one.
TEST(LoopPipeline, ReplayReturnsToTheStartOfAClipThatEndsElsewhereOnTheRamp) {
  for (const bool one_way : {true, false}) {
    Rig rig(false, 0, 0, one_way ? write_one_way_clip() : write_clip());
    ASSERT_TRUE(rig.res);
    const PipelineModel& model = rig.model();
    const int dof = model.robot->dof;
    const double dt = 1.0 / kFps;
    rig.run(0.0, 0.5);
    rig.mode = scene::Mode::kReplay;
    std::uint64_t s = Rig::sequence_at(0.5);
    while (rig.step(s++).switching || rig.ws->report.mode_switched) {
    }
    rig.mode.reset();
    arkin::heap_guard::Scope guard;
    kinematics::JointVector before2 = rig.ws->report.q_target;
    kinematics::JointVector before = rig.step(s++).q_target;
    double v_worst = 0.0, a_worst = 0.0, t_before = rig.ws->report.replay_t_s;
    bool was_returning = false;
    int return_frames = 0, restarts = 0;
    for (int n = 0; n < 2 * 60 * 4; ++n) {  // two plays of the 2 s clip and what lies between
      const FrameReport& r = rig.step(s++);
      for (int j = 0; j < dof; ++j) {
        const kinematics::DofLimits& l = model.robot->dof_limits[static_cast<std::size_t>(j)];
        v_worst = std::max(v_worst, std::fabs(r.q_target[j] - before[j]) / dt / l.velocity);
        // The return's acceleration (the clip's own start, at its first sample's rate, is the clip's).
        if (r.switching || was_returning) {
          a_worst =
              std::max(a_worst, std::fabs(r.q_target[j] - 2.0 * before[j] + before2[j]) / (dt * dt) / l.acceleration);
        }
      }
      before2 = before;
      before = r.q_target;
      if (r.switching) {
        ++return_frames;
        EXPECT_EQ(r.replay_t_s, 0.0);
      } else if (was_returning) {  // the frame the ramp lands is the clip's t = 0, on its first sample
        ++restarts;
        EXPECT_EQ(r.replay_t_s, 0.0);
        EXPECT_NEAR(r.q_target[0], -0.8, 1e-9);
      } else if (!one_way && r.replay_t_s < t_before) {
        ++restarts;
      }
      was_returning = r.switching;
      t_before = r.replay_t_s;
    }
    EXPECT_EQ(guard.allocations(), 0u);
    EXPECT_GE(restarts, 2) << "one way " << one_way;
    EXPECT_LE(v_worst, 1.0) << "one way " << one_way;
    EXPECT_LE(a_worst, 1.0) << "one way " << one_way;
    if (one_way) {
      EXPECT_GT(return_frames, 10);
      EXPECT_GE(rig.ws->stats.replay_returns, 2u);
    } else {
      EXPECT_EQ(return_frames, 0);
      EXPECT_EQ(rig.ws->stats.replay_returns, 0u);
    }
    EXPECT_EQ(rig.ws->stats.mode_switches, 1u);
  }
}

TEST(LoopPipeline, AModeTheSceneCannotRunIsIgnored) {
  Rig rig(false);  // the demo scene names no trajectory
  ASSERT_TRUE(rig.res);
  EXPECT_EQ(rig.model().trajectory, nullptr);
  EXPECT_FALSE(mode_available(rig.model(), scene::Mode::kReplay));
  rig.mode = scene::Mode::kReplay;
  rig.run(0.0, 0.2);
  EXPECT_EQ(rig.ws->report.mode, scene::Mode::kInteractive);
  EXPECT_FALSE(rig.ws->report.switching);
  EXPECT_EQ(rig.ws->stats.mode_switches, 0u);
}

TEST(LoopSetup, BadScenesGiveClearErrors) {
  const std::string models = std::string(ARKIN_SOURCE_DIR) + "/models";
  auto build = [&](const std::string& markers) {
    const std::string text = "mode = \"interactive\"\n" + markers + "[robot]\nmodel = \"seed_arm.toml\"\n";
    scene::LoadResult loaded = scene::load_scene_from_string(text, "bad.toml", models);
    if (!loaded.scene) {
      ADD_FAILURE() << loaded.errors;
      return SetupResult{};
    }
    return build_pipeline(*loaded.scene);
  };
  const SetupResult pattern = build(
      "[[markers]]\nfamily = \"tag36h11\"\nid = 0\nsize_m = 0.05\nrole = \"base\"\n"
      "[[markers]]\nfamily = \"aruco_mip_36h12\"\nid = 1\nsize_m = 0.05\nrole = \"sensor\"\n");
  EXPECT_FALSE(pattern.resources);
  EXPECT_NE(pattern.error.find("bad.toml: markers: family \"aruco_mip_36h12\" (id 1) is not supported"),
            std::string::npos)
      << pattern.error;

  scene::LoadResult missing_model = scene::load_scene_from_string(
      "[[markers]]\nfamily = \"tag36h11\"\nid = 0\nsize_m = 0.05\nrole = \"base\"\n[[markers]]\nfamily = "
      "\"tag36h11\"\nid = 1\nsize_m = 0.05\nrole = \"sensor\"\n[robot]\nmodel = \"no_such_model.toml\"\n",
      "bad.toml", models);
  ASSERT_TRUE(missing_model.scene) << missing_model.errors;
  const SetupResult no_model = build_pipeline(*missing_model.scene);
  EXPECT_FALSE(no_model.resources);
  EXPECT_NE(no_model.error.find("no_such_model.toml"), std::string::npos) << no_model.error;
}

TEST(CanLink, RefusesMismatchedNodesAndLimits) {
  CanLinkConfig cc;
  cc.node_ids = {1, 2, 3};
  cc.joint_limits.resize(6);
  std::string error;
  EXPECT_FALSE(CanLink::open(cc, error));
  EXPECT_NE(error.find("3 nodes for 6 joints"), std::string::npos) << error;
  cc.node_ids = {};
  EXPECT_FALSE(CanLink::open(cc, error));
  EXPECT_NE(error.find("can.nodes"), std::string::npos) << error;
  cc.node_ids = {1, 2, 3, 4, 5, 6};
  cc.interface = "no_such_can_interface";
  EXPECT_FALSE(CanLink::open(cc, error));
  EXPECT_NE(error.find("no_such_can_interface"), std::string::npos) << error;
}

TEST(CanLink, QuickStopBringsTheArmToRestAndReportsStopped) {
  Rig rig;
  rig.run(0.0, 1.0);
  CanLink& can = *rig.can;
  int cycles = 0;
  while (!can.stopped() && cycles < 2000) {
    can.advance_to(can.next_cycle_ns(), true);
    ++cycles;
  }
  EXPECT_TRUE(can.stopped());
  EXPECT_EQ(can.master().safe_stop, hal::SafeStopReason::kOperatorStop);
  for (std::size_t j = 0; j < can.bus_config().nodes; ++j) EXPECT_EQ(can.master().gate.velocity[j], 0.0);
}

}  // namespace
