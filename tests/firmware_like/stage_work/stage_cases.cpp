#include "tests/firmware_like/stage_work/stage_cases.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "base/camera.hpp"
#include "base/image_view.hpp"
#include "firmware_like/loop/dynamic_follower.hpp"
#include "firmware_like/loop/frame_dynamics.hpp"
#include "firmware_like/loop/frame_pipeline.hpp"
#include "firmware_like/loop/robot_meshes.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/ik_closed_form.hpp"
#include "kinematics/ik_numerical.hpp"
#include "kinematics/model_toml.hpp"
#include "render/overlays.hpp"
#include "render/rasterizer.hpp"
#include "vision/detector.hpp"
#include "vision/pose_ippe.hpp"
#include "vision/synthetic.hpp"

namespace arkin::stage_work {

using kinematics::IkResult;
using kinematics::IkStatus;
using kinematics::JointVector;

struct GrayFrame {
  int width = 0, height = 0;
  std::vector<Gray8> pixels;
  [[nodiscard]] ImageView<const Gray8> view() const { return {pixels.data(), width, height}; }
};

struct SquareCorners {
  std::array<Eigen::Vector2d, 4> corners_px{};
  Pose3 T_cam_marker;    // truth
  Pose3 T_cam_previous;  // last frame's pose (temporal disambiguation)
};

struct IkTarget {
  Pose3 T_world_tool;
  JointVector q_prev;  // last frame's solution (closed form) or the seed (numerical)
};

struct RenderView {
  std::vector<Pose3> T_cam_body;
  Pose3 T_cam_base, T_cam_tool;
  std::vector<Pose3> T_cam_ghost_body;  // the target's pose when the arm lags it (the loop's translucent ghost)
};

struct StageFixtures {
  // detect
  std::unique_ptr<vision::Detector> detector = std::make_unique<vision::Detector>();
  std::unique_ptr<vision::Detector> decimated = std::make_unique<vision::Detector>();  // decimate 2, as the demo
  std::unique_ptr<vision::Detector> capped = std::make_unique<vision::Detector>();     // max_markers 64
  std::unique_ptr<vision::DetectorWorkspace> detect_ws = std::make_unique<vision::DetectorWorkspace>();
  GrayFrame frame_typical, frame_max_clutter, frame_noise, frame_quad_grid, frame_empty, frame_marker_cap;
  const vision::Detections* detections = nullptr;
  // pose
  CameraIntrinsics camera;  // 640 x 480, f = 600 px
  double side_m = 0.05;
  SquareCorners square_typical, square_fronto, square_tiny;
  vision::SquarePoseSolutions solutions;
  Status pose_status;
  Pose3 T_cam_marker;
  // kinematics
  kinematics::RobotModel seed_arm, panda;
  kinematics::IkWorkspace ik_ws;
  kinematics::KinData kin;
  IkResult ik;
  Status fk_status;
  JointVector q_typical, q_wrist_singular;
  IkTarget cf_typical, cf_wrist, cf_shoulder, cf_elbow, cf_out_of_reach, num_typical, num_unreachable;
  // the frame's dynamics and the dynamic follower (seed arm)
  loop::FrameDynamics dynamics;
  JointVector qd_typical, qdd_typical;
  loop::FollowerConfig follower;
  loop::FollowerGains follower_gains;
  loop::DynamicFollower follower_state;
  int follower_steps = 0;
  // render
  render::MeshSet meshes;
  render::RenderCamera render_camera;
  std::unique_ptr<render::RasterTarget> raster;
  std::vector<Rgb8> background, frame;
  RenderView view_typical, view_close, view_behind, view_typical_ghost, view_close_ghost;
  std::string status_line;
  render::RenderStats render_stats, ghost_stats;
  Status render_status;
};

namespace {

constexpr int kW = 640, kH = 480;

bool render_gray(const vision::SyntheticScene& scene, vision::SyntheticWorkspace& ws, GrayFrame& frame, int x0 = 0,
                 std::string* error = nullptr) {
  std::vector<Gray8> pixels(static_cast<std::size_t>(scene.camera.width) * scene.camera.height);
  const Status s =
      vision::render_synthetic(scene, ws, {pixels.data(), scene.camera.width, scene.camera.height}, nullptr);
  if (!s) {
    if (error) *error = std::string("render_synthetic: ") + s.message();
    return false;
  }
  for (int y = 0; y < scene.camera.height; ++y) {
    std::copy_n(pixels.begin() + static_cast<std::ptrdiff_t>(y) * scene.camera.width, scene.camera.width,
                frame.pixels.begin() + static_cast<std::ptrdiff_t>(y) * frame.width + x0);
  }
  return true;
}

// The demo's two markers (0 = robot base, 1 = the hand-held virtual sensor) over `clutter` shapes.
vision::SyntheticScene demo_scene(const vision::MarkerFamily& family, int clutter, double noise, double blur) {
  vision::SyntheticScene scene;
  scene.family = &family;
  scene.clutter_shapes = clutter;
  scene.noise_sigma = noise;
  scene.blur_sigma_px = blur;
  scene.seed = 11;
  vision::SyntheticMarker m0, m1;
  m0.id = 0;
  m0.T_cam_marker = vision::marker_pose_for_pixel(scene.camera, 220.0, 300.0, 90.0, 0.05, 0.2, 0.5, 1.0);
  m1.id = 1;
  m1.T_cam_marker = vision::marker_pose_for_pixel(scene.camera, 440.0, 170.0, 70.0, 0.05, 0.9, 0.35, 2.5);
  (void)scene.markers.push_back(m0);
  (void)scene.markers.push_back(m1);
  return scene;
}

// The marker cap the detect.marker_cap case runs with (80 tags in view).
constexpr int kMarkerCap = 64;

bool build_detect_frames(StageFixtures& f, std::string* error) {
  const vision::MarkerFamily* family = vision::find_family("tag36h11");
  vision::DetectorParams half;
  half.decimate = 2;
  vision::DetectorParams cap64;
  cap64.max_markers = kMarkerCap;
  if (family == nullptr || !make_detector(*family, vision::DetectorParams{}, f.detector.get()) ||
      !make_detector(*family, half, f.decimated.get()) || !make_detector(*family, cap64, f.capped.get())) {
    *error = "tag36h11 detector";
    return false;
  }
  auto synth = std::make_unique<vision::SyntheticWorkspace>();
  for (GrayFrame* g : {&f.frame_typical, &f.frame_max_clutter, &f.frame_noise, &f.frame_quad_grid, &f.frame_empty}) {
    g->width = kW;
    g->height = kH;
    g->pixels.assign(static_cast<std::size_t>(kW) * kH, 128);
  }
  if (!render_gray(demo_scene(*family, 40, 2.0, 0.6), *synth, f.frame_typical, 0, error) ||
      !render_gray(demo_scene(*family, static_cast<int>(vision::limits::kMaxClutterShapes), 8.0, 0.8), *synth,
                   f.frame_max_clutter, 0, error)) {
    return false;
  }
  std::uint32_t lcg = 12345;  // uniform sensor noise: every pixel its own grey level
  for (Gray8& p : f.frame_noise.pixels) {
    lcg = lcg * 1664525U + 1013904223U;
    p = static_cast<Gray8>(lcg >> 24);
  }
  // 14 px dark squares on an 18 px pitch: 35 x 26 = 910 quad candidates > limits::kMaxQuads = 512, each refined
  // and decoded (and rejected) until the cap.
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const bool dark = x % 18 >= 2 && x % 18 < 16 && y % 18 >= 2 && y % 18 < 16 && x < 632 && y < 470;
      f.frame_quad_grid.pixels[static_cast<std::size_t>(y) * kW + x] = dark ? 30 : 220;
    }
  }
  // 80 tags (> DetectorParams::max_markers = 64) in a 10 x 8 grid at 1280 x 720, rendered as two 640 x 720 halves
  // because one synthetic scene holds kMaxSyntheticMarkers = 48.
  f.frame_marker_cap.width = 1280;
  f.frame_marker_cap.height = 720;
  f.frame_marker_cap.pixels.assign(std::size_t{1280} * 720, 128);
  for (int half = 0; half < 2; ++half) {
    vision::SyntheticScene scene;
    scene.family = family;
    scene.camera.width = 640;
    scene.camera.height = 720;
    scene.camera.cx = 319.5;
    scene.camera.cy = 359.5;
    scene.clutter_shapes = 0;
    scene.noise_sigma = 2.0;
    scene.blur_sigma_px = 0.5;
    scene.seed = 21 + static_cast<std::uint64_t>(half);
    for (int r = 0; r < 8; ++r) {
      for (int c = 0; c < 5; ++c) {
        vision::SyntheticMarker m;
        m.id = half * 40 + r * 5 + c;
        m.T_cam_marker = vision::marker_pose_for_pixel(scene.camera, 64.0 + 128.0 * c, 45.0 + 90.0 * r, 40.0, 0.05,
                                                       0.1 * c, 0.25, 0.7 * r);
        (void)scene.markers.push_back(m);
      }
    }
    if (!render_gray(scene, *synth, f.frame_marker_cap, 640 * half, error)) return false;
  }
  return true;
}

SquareCorners square_at(const CameraIntrinsics& camera, double side_m, const Pose3& T_cam_marker, double noise_px) {
  SquareCorners s;
  s.T_cam_marker = T_cam_marker;
  s.T_cam_previous =
      Pose3::from_axis_angle(Eigen::Vector3d(0.3, 1.0, 0.2).normalized(), 0.02, Eigen::Vector3d::Zero()) * T_cam_marker;
  const double h = side_m / 2;
  const std::array<Eigen::Vector3d, 4> corners = {Eigen::Vector3d(-h, h, 0), Eigen::Vector3d(h, h, 0),
                                                  Eigen::Vector3d(h, -h, 0), Eigen::Vector3d(-h, -h, 0)};
  // Fixed, deterministic corner noise (a detector's sub-pixel error), alternating sign.
  const std::array<Eigen::Vector2d, 4> offsets = {Eigen::Vector2d(1, -0.5), Eigen::Vector2d(-0.7, 0.9),
                                                  Eigen::Vector2d(0.4, 0.8), Eigen::Vector2d(-0.9, -0.6)};
  for (int i = 0; i < 4; ++i) s.corners_px[i] = project(camera, T_cam_marker * corners[i]) + noise_px * offsets[i];
  return s;
}

bool load(const std::string& path, kinematics::RobotModel& model, std::string* error) {
  const kinematics::BuiltModel built = kinematics::load_model(path);
  if (!built.model) {
    *error = built.error_text();
    return false;
  }
  model = *built.model;
  return true;
}

IkTarget ik_target(const kinematics::RobotModel& m, kinematics::KinData& kin, const JointVector& q, double step) {
  JointVector prev = q;
  for (int i = 0; i < m.dof; ++i) prev[i] += step * (i % 2 == 0 ? 1.0 : -1.0);  // last frame: a small step away
  return {kinematics::tool_pose(m, kin, q), prev};
}

bool build_kinematics(StageFixtures& f, const std::string& dir, std::string* error) {
  if (!load(dir + "/models/seed_arm.toml", f.seed_arm, error) || !load(dir + "/models/panda.toml", f.panda, error)) {
    return false;
  }
  const kinematics::RobotModel& s = f.seed_arm;
  f.q_typical = JointVector(6);
  f.q_typical << 0.3, -0.6, 0.9, 0.4, 0.5, 0.5;
  f.cf_typical = ik_target(s, f.kin, f.q_typical, 0.01);
  f.q_wrist_singular = f.q_typical;
  f.q_wrist_singular[4] = 0.0;  // wrist.2 = 0: axes 4 and 6 aligned
  f.cf_wrist = ik_target(s, f.kin, f.q_wrist_singular, 0.01);
  JointVector q = f.q_typical;  // wrist centre on the base axis: x_P = 0.25 sin q2 + 0.22 sin(q2 + q3) = 0
  q[0] = 0.0;
  q[2] = -1.2;
  q[1] = std::atan2(0.22 * std::sin(1.2), 0.25 + 0.22 * std::cos(1.2));
  f.cf_shoulder = ik_target(s, f.kin, q, 0.01);
  q = f.q_typical;
  q[2] = 0.0;  // elbow straight: the arm stretched, elbow branches coincide
  f.cf_elbow = ik_target(s, f.kin, q, 0.01);
  f.cf_out_of_reach = {Pose3::translation(Eigen::Vector3d(3.0, 1.0, 0.5)), f.q_typical};
  // Numerical IK on the 7-DOF panda: the loop seeds with the last frame's solution.
  const kinematics::RobotModel& p = f.panda;
  JointVector qp = p.mid_limits();
  for (int i = 0; i < p.dof; ++i) qp[i] += 0.25 * std::sin(1.0 + i);
  f.num_typical = ik_target(p, f.kin, qp, 0.02);
  f.num_unreachable = {Pose3::translation(Eigen::Vector3d(2.0, 0.0, 0.5)), p.mid_limits()};
  // The frame's dynamics and the follower on the seed arm.
  f.qd_typical = JointVector(6);
  f.qd_typical << 0.4, -0.3, 0.5, 0.2, -0.6, 0.8;
  f.qdd_typical = JointVector(6);
  f.qdd_typical << 1.0, 2.0, -1.5, 3.0, -2.0, 0.5;
  f.follower_gains = loop::follower_gains(f.seed_arm, f.follower);
  return true;
}

RenderView render_view(const StageFixtures& f, const Pose3& T_cam_world, bool with_ghost = false) {
  kinematics::KinData kin;
  (void)kinematics::forward_kinematics(f.seed_arm, kin, f.q_typical);
  RenderView v;
  for (std::size_t b = 0; b < f.seed_arm.bodies.size(); ++b) {
    v.T_cam_body.push_back(T_cam_world * kinematics::body_pose(f.seed_arm, kin, static_cast<int>(b)));
  }
  v.T_cam_base = T_cam_world;
  v.T_cam_tool = T_cam_world * kin.T_world_tool;
  if (with_ghost) {  // the target 0.25 rad ahead on every joint: a hand moving faster than the arm follows
    JointVector q = f.q_typical;
    for (int i = 0; i < f.seed_arm.dof; ++i) q[i] += 0.25;
    (void)kinematics::forward_kinematics(f.seed_arm, kin, q);
    for (std::size_t b = 0; b < f.seed_arm.bodies.size(); ++b) {
      v.T_cam_ghost_body.push_back(T_cam_world * kinematics::body_pose(f.seed_arm, kin, static_cast<int>(b)));
    }
  }
  return v;
}

bool build_render(StageFixtures& f, std::string* error) {
  render::MeshSetBuilder builder;
  const robot_meshes::LoadResult loaded = robot_meshes::load(f.seed_arm, builder);
  if (!loaded.ok) {
    *error = loaded.error;
    return false;
  }
  f.meshes = builder.build();
  const Expected<render::RenderCamera> camera = render::make_render_camera(f.camera, 0.02, 50.0);
  if (!camera) {
    *error = camera.status().message();
    return false;
  }
  f.render_camera = *camera;
  f.raster = std::make_unique<render::RasterTarget>(kW, kH, std::max<std::size_t>(f.meshes.vertices().size(), 1));
  f.background.resize(static_cast<std::size_t>(kW) * kH);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      f.background[static_cast<std::size_t>(y) * kW + x] = {static_cast<std::uint8_t>(60 + x / 8),
                                                            static_cast<std::uint8_t>(70 + y / 8), 96};
    }
  }
  f.frame = f.background;
  const Eigen::Vector3d up(0, 0, 1);
  // The robot seen from 30 deg above the table, 0.8 m away: its screen bounding box is a quarter of the frame.
  const Eigen::Vector3d towards_eye = Eigen::Vector3d(1.0, -1.0, 0.8).normalized();
  const Eigen::Vector3d look_at(0.0, 0.0, 0.3);
  f.view_typical = render_view(f, camera_looking_at(look_at + 0.8 * towards_eye, look_at, up));
  f.view_typical_ghost = render_view(f, camera_looking_at(look_at + 0.8 * towards_eye, look_at, up), true);
  {  // A camera 10 cm from the turret: the robot covers the whole frame.
    kinematics::KinData kin;
    (void)kinematics::forward_kinematics(f.seed_arm, kin, f.q_typical);
    const Eigen::Vector3d turret = kinematics::body_pose(f.seed_arm, kin, 0).t;
    f.view_close = render_view(f, camera_looking_at(turret + 0.1 * towards_eye, turret, up));
    f.view_close_ghost = render_view(f, camera_looking_at(turret + 0.1 * towards_eye, turret, up), true);
  }
  // The same robot behind the camera (the camera turned around): every mesh must be rejected.
  f.view_behind = render_view(f, camera_looking_at(look_at + 1.5 * towards_eye, look_at + 3.0 * towards_eye, up));
  char line[160];
  std::snprintf(line, sizeof line, "seed_arm q: %.2f %.2f %.2f %.2f %.2f %.2f  ik ok", f.q_typical[0], f.q_typical[1],
                f.q_typical[2], f.q_typical[3], f.q_typical[4], f.q_typical[5]);
  f.status_line = line;
  return true;
}

// --- measured calls -------------------------------------------------------------------------------------------

void run_detect(StageFixtures& f, const vision::Detector& detector, const GrayFrame& frame) {
  f.detections = &vision::detect(detector, *f.detect_ws, frame.view());
}

// The loop's full-resolution window around a lost marker (frame_pipeline.cpp): at most 240 x 240 pixels, searched
// by the decimated detector at full resolution, as the loop does.
void run_detect_window(StageFixtures& f, const GrayFrame& frame) {
  const ImageView<const Gray8> all = frame.view();
  f.detections =
      &vision::detect(*f.decimated, *f.detect_ws, ImageView<const Gray8>(all.row(120) + 200, 240, 240, all.stride()),
                      vision::Search::kFullResolution);
}

// IPPE (both solutions), temporal disambiguation against the last frame, Gauss-Newton refinement.
void run_pose(StageFixtures& f, const SquareCorners& s) {
  f.pose_status = vision::solve_square_pose(f.camera, s.corners_px, f.side_m, &f.solutions);
  const int k = vision::choose_consistent_solution(f.solutions, &s.T_cam_previous);
  f.T_cam_marker = vision::refine_square_pose(f.camera, s.corners_px, f.side_m, f.solutions.T_cam_marker[k]);
}

void run_render(StageFixtures& f, const RenderView& v) {
  render::RasterTarget& target = *f.raster;
  const ImageView<Rgb8> frame(f.frame.data(), kW, kH);
  f.render_status = target.begin_frame(kW, kH, f.render_camera.far_m);
  if (f.render_status) {
    f.render_status = render::draw_meshes(f.meshes, v.T_cam_body, f.render_camera, render::DrawOptions{}, target, frame,
                                          &f.render_stats);
  }
  if (f.render_status && !v.T_cam_ghost_body.empty()) {
    std::array<render::BodyStyle, limits::kMaxBodies> styles;
    const render::DrawOptions ghost = loop::ghost_draw_options(
        std::span<render::BodyStyle>(styles.data(), v.T_cam_ghost_body.size()), Rgb8{90, 230, 120});
    f.render_status =
        render::draw_meshes(f.meshes, v.T_cam_ghost_body, f.render_camera, ghost, target, frame, &f.ghost_stats);
  }
  render::draw_axes(frame, f.render_camera, v.T_cam_base, 0.08, 2.0f, "base");
  render::draw_axes(frame, f.render_camera, v.T_cam_tool, 0.06, 2.0f, "tool");
  render::ArrowStyle velocity;
  velocity.name = "v";
  velocity.unit = "m/s";
  velocity.metres_per_unit = 0.3;
  render::draw_arrow(frame, f.render_camera, v.T_cam_tool.t, v.T_cam_tool.R.col(0) * 0.4, velocity);
  for (int j = 0; j < 6; ++j) {
    render::draw_bar(frame, 8, 380 + 14 * j, 120, 9, f.q_typical[j], -3.14, 3.14, "q");
  }
  render::draw_text(frame, 8, 8, f.status_line);
}

// --- outcome checks -------------------------------------------------------------------------------------------

std::string expect(bool ok, const std::string& what) {
  return ok ? "" : what;
}

std::string detections_text(const vision::Detections& d) {
  return std::to_string(d.markers.size()) + " markers, status " + d.status.message();
}

std::string check_markers(const StageFixtures& f, std::size_t count, StatusCode code) {
  const vision::Detections& d = *f.detections;
  return expect(d.markers.size() == count && d.status.code() == code,
                "expected " + std::to_string(count) + " markers, got " + detections_text(d));
}

std::string check_no_marker(const StageFixtures& f) {
  const vision::Detections& d = *f.detections;
  return expect(d.markers.empty(), "expected no marker, got " + detections_text(d));
}

std::string check_pose(const StageFixtures& f, const SquareCorners& s, double max_error_m, double min_ambiguity) {
  const double error = (f.T_cam_marker.t - s.T_cam_marker.t).norm();
  return expect(f.pose_status.is_ok() && error < max_error_m && f.solutions.ambiguity >= min_ambiguity,
                "pose error " + std::to_string(error) + " m, ambiguity " + std::to_string(f.solutions.ambiguity));
}

std::string check_ik(const StageFixtures& f, IkStatus status, std::uint8_t singular_bits) {
  return expect(f.ik.status == status && (f.ik.singularity & singular_bits) == singular_bits,
                std::string("status ") + kinematics::to_string(f.ik.status) + ", singularity bits " +
                    std::to_string(f.ik.singularity));
}

// Robot pixels of the last draw, read from the depth buffer (written = nearer than the clear value): their
// share of the frame and the share of their bounding box.
struct Coverage {
  double covered = 0.0, box = 0.0;
};
Coverage robot_coverage(const StageFixtures& f) {
  const render::RasterTarget& target = *f.raster;
  long covered = 0;
  int x0 = kW, y0 = kH, x1 = -1, y1 = -1;
  for (int y = 0; y < kH; ++y) {
    const float* row = target.depth_row(y);
    for (int x = 0; x < kW; ++x) {
      if (row[x] != target.clear_depth()) {
        ++covered;
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
      }
    }
  }
  const double frame = static_cast<double>(kW) * kH;
  return {static_cast<double>(covered) / frame, x1 < 0 ? 0.0 : (x1 - x0 + 1.0) * (y1 - y0 + 1.0) / frame};
}

std::string check_coverage(const StageFixtures& f, double min_box, double max_box, double min_covered) {
  const Coverage c = robot_coverage(f);
  return expect(f.render_status.is_ok() && c.box >= min_box && c.box <= max_box && c.covered >= min_covered,
                "robot bounding box " + std::to_string(c.box) + " of the frame (expected " + std::to_string(min_box) +
                    " .. " + std::to_string(max_box) + "), pixels " + std::to_string(c.covered) +
                    " (expected >= " + std::to_string(min_covered) + ")");
}

// The ghost was drawn too: it blended over at least 5 % of the frame.
std::string check_with_ghost(const StageFixtures& f, std::string coverage_error) {
  if (!coverage_error.empty()) return coverage_error;
  return expect(f.ghost_stats.pixels_written > kW * kH / 20,
                "the ghost blended " + std::to_string(f.ghost_stats.pixels_written) + " pixels");
}

}  // namespace

std::unique_ptr<StageFixtures, void (*)(StageFixtures*)> make_stage_fixtures(const std::string& source_dir,
                                                                             std::string* error) {
  std::unique_ptr<StageFixtures, void (*)(StageFixtures*)> f(new StageFixtures, [](StageFixtures* p) { delete p; });
  f->square_typical = square_at(f->camera, f->side_m,
                                vision::marker_pose_for_pixel(f->camera, 300, 220, 100, f->side_m, 0.3, 0.5, 1.0), 0.2);
  f->square_fronto = square_at(f->camera, f->side_m,
                               vision::marker_pose_for_pixel(f->camera, 319.5, 239.5, 100, f->side_m, 0, 0, 0), 0.2);
  f->square_tiny = square_at(f->camera, f->side_m,
                             vision::marker_pose_for_pixel(f->camera, 500, 80, 14, f->side_m, 0.4, 0.1, 0.5), 0.3);
  if (!build_detect_frames(*f, error) || !build_kinematics(*f, source_dir, error) || !build_render(*f, error)) {
    f.reset();
  }
  return f;
}

std::vector<StageCase> make_stage_cases(StageFixtures& fx) {
  StageFixtures* f = &fx;
  const kinematics::NumericalIkOptions numerical;
  const std::size_t all_meshes = f->meshes.meshes().size();
  auto reset_frame = [f] {  // the camera image the robot is drawn into; draw_meshes adds to the stats
    std::copy(f->background.begin(), f->background.end(), f->frame.begin());
    f->render_stats = render::RenderStats{};
    f->ghost_stats = render::RenderStats{};
  };
  using kinematics::kSingularElbow;
  using kinematics::kSingularNone;
  using kinematics::kSingularShoulder;
  using kinematics::kSingularWrist;
  return {
      // detect: 640 x 480 unless stated
      {"detect.typical", "the demo frame: markers 0 and 1, 40 clutter shapes, blur 0.6 px, noise 2", nullptr,
       [f] { run_detect(*f, *f->detector, f->frame_typical); }, [f] { return check_markers(*f, 2, StatusCode::kOk); }},
      {"detect.max_clutter", "markers 0 and 1 over the maximum 256 clutter shapes, noise 8", nullptr,
       [f] { run_detect(*f, *f->detector, f->frame_max_clutter); },
       [f] { return check_markers(*f, 2, StatusCode::kOk); }},
      {"detect.random_noise", "uniform random grey levels in every pixel", nullptr,
       [f] { run_detect(*f, *f->detector, f->frame_noise); }, [f] { return check_no_marker(*f); }},
      {"detect.quad_cap", "910 black squares of 14 px: more quad candidates than limits::kMaxQuads = 512", nullptr,
       [f] { run_detect(*f, *f->detector, f->frame_quad_grid); },
       [f] {
         const vision::Detections& d = *f->detections;
         return expect(d.markers.empty() && d.status.code() == StatusCode::kCapacityExceeded &&
                           d.work.quads == static_cast<std::int64_t>(vision::limits::kMaxQuads),
                       "expected the quad cap, got " + std::to_string(d.work.quads) + " quads, " + detections_text(d));
       }},
      {"detect.marker_cap", "80 tags at 1280 x 720: more than DetectorParams::max_markers = 64", nullptr,
       [f] { run_detect(*f, *f->capped, f->frame_marker_cap); },
       [f] { return check_markers(*f, static_cast<std::size_t>(kMarkerCap), StatusCode::kCapacityExceeded); }},
      {"detect.empty", "a flat grey frame", nullptr, [f] { run_detect(*f, *f->detector, f->frame_empty); },
       [f] { return check_markers(*f, 0, StatusCode::kOk); }},
      // detect at half resolution (the demo scenes' [tracking] detect_decimate = 2), and the full-resolution
      // window the loop searches around a marker it lost
      {"detect_decimated.typical", "the demo frame, quads found at half resolution", nullptr,
       [f] { run_detect(*f, *f->decimated, f->frame_typical); }, [f] { return check_markers(*f, 2, StatusCode::kOk); }},
      {"detect_decimated.max_clutter", "markers 0 and 1 over 256 clutter shapes, noise 8, half resolution", nullptr,
       [f] { run_detect(*f, *f->decimated, f->frame_max_clutter); },
       [f] { return check_markers(*f, 2, StatusCode::kOk); }},
      {"detect_decimated.random_noise", "uniform random grey levels, half resolution", nullptr,
       [f] { run_detect(*f, *f->decimated, f->frame_noise); }, [f] { return check_no_marker(*f); }},
      {"detect_decimated.quad_cap", "910 black squares of 14 px (7 px at half resolution)", nullptr,
       [f] { run_detect(*f, *f->decimated, f->frame_quad_grid); }, [f] { return check_no_marker(*f); }},
      {"detect_decimated.window_noise", "the loop's 240 x 240 full-resolution window, over random grey levels", nullptr,
       [f] { run_detect_window(*f, f->frame_noise); }, [f] { return check_no_marker(*f); }},
      {"detect_decimated.window_quad_grid", "the 240 x 240 window over the grid of 14 px squares (all quads)", nullptr,
       [f] { run_detect_window(*f, f->frame_quad_grid); },
       [f] {
         const vision::Detections& d = *f->detections;
         return expect(d.markers.empty() && d.work.quads > 120, "expected over 120 quads and no marker, got " +
                                                                    std::to_string(d.work.quads) + " quads, " +
                                                                    detections_text(d));
       }},
      // pose: one marker, IPPE + disambiguation + refinement
      {"pose.typical", "100 px marker tilted 29 deg, 0.2 px corner noise", nullptr,
       [f] { run_pose(*f, f->square_typical); }, [f] { return check_pose(*f, f->square_typical, 2e-3, 0.0); }},
      {"pose.fronto_parallel", "100 px marker facing the camera: both IPPE solutions explain it (ambiguity ~1)",
       nullptr, [f] { run_pose(*f, f->square_fronto); }, [f] { return check_pose(*f, f->square_fronto, 2e-3, 0.5); }},
      {"pose.tiny_far", "14 px marker, 0.3 px corner noise: near-degenerate", nullptr,
       [f] { run_pose(*f, f->square_tiny); }, [f] { return check_pose(*f, f->square_tiny, 0.2, 0.0); }},
      // closed-form IK, seed arm (every branch enumerated, nearest chosen)
      {"ik_closed_form.typical", "seed arm, general pose, previous solution 0.01 rad away", nullptr,
       [f] {
         f->ik = kinematics::solve_closed_form(f->seed_arm, f->ik_ws, f->cf_typical.T_world_tool, f->cf_typical.q_prev);
       },
       [f] { return check_ik(*f, IkStatus::kOk, kSingularNone); }},
      {"ik_closed_form.wrist_singular", "wrist.2 = 0: wrist axes 4 and 6 aligned", nullptr,
       [f] {
         f->ik = kinematics::solve_closed_form(f->seed_arm, f->ik_ws, f->cf_wrist.T_world_tool, f->cf_wrist.q_prev);
       },
       [f] { return check_ik(*f, IkStatus::kOk, kSingularWrist); }},
      {"ik_closed_form.shoulder_singular", "wrist centre on the base axis: any q1 fits", nullptr,
       [f] {
         f->ik =
             kinematics::solve_closed_form(f->seed_arm, f->ik_ws, f->cf_shoulder.T_world_tool, f->cf_shoulder.q_prev);
       },
       [f] { return check_ik(*f, IkStatus::kOk, kSingularShoulder); }},
      {"ik_closed_form.elbow_stretched", "elbow straight: the elbow branches coincide", nullptr,
       [f] {
         f->ik = kinematics::solve_closed_form(f->seed_arm, f->ik_ws, f->cf_elbow.T_world_tool, f->cf_elbow.q_prev);
       },
       [f] { return check_ik(*f, IkStatus::kOk, kSingularElbow); }},
      {"ik_closed_form.out_of_reach", "target 3.2 m away: nearest reachable pose", nullptr,
       [f] {
         f->ik = kinematics::solve_closed_form(f->seed_arm, f->ik_ws, f->cf_out_of_reach.T_world_tool,
                                               f->cf_out_of_reach.q_prev);
       },
       [f] { return check_ik(*f, IkStatus::kOutOfReach, kSingularNone); }},
      // numerical IK, panda (7 DOF)
      {"ik_numerical.typical", "panda, reachable target, seeded 0.02 rad from the solution", nullptr,
       [f] {
         f->ik = kinematics::solve_numerical(f->panda, f->ik_ws, f->num_typical.T_world_tool, f->num_typical.q_prev);
       },
       [f] { return check_ik(*f, IkStatus::kOk, kSingularNone); }},
      {"ik_numerical.unreachable", "panda, target 2 m away: every step of the fixed budget used", nullptr,
       [f] {
         f->ik = kinematics::solve_numerical(f->panda, f->ik_ws, f->num_unreachable.T_world_tool,
                                             f->num_unreachable.q_prev);
       },
       [f, numerical] {
         return expect(f->ik.status == IkStatus::kNotConverged && f->ik.iterations == numerical.max_iterations,
                       std::string("status ") + kinematics::to_string(f->ik.status) + ", iterations " +
                           std::to_string(f->ik.iterations));
       }},
      // forward kinematics, seed arm
      {"fk.typical", "seed arm, general pose", nullptr,
       [f] { f->fk_status = kinematics::forward_kinematics(f->seed_arm, f->kin, f->q_typical); },
       [f] { return expect(f->fk_status.is_ok(), f->fk_status.message()); }},
      {"fk.wrist_singular", "seed arm, wrist axes aligned (FK work must not depend on the pose)", nullptr,
       [f] { f->fk_status = kinematics::forward_kinematics(f->seed_arm, f->kin, f->q_wrist_singular); },
       [f] { return expect(f->fk_status.is_ok(), f->fk_status.message()); }},
      // the frame's dynamics: three FK passes and RNEA, seed arm (firmware_like/loop/frame_dynamics.hpp)
      {"dynamics.typical", "seed arm, general pose, moving joints", nullptr,
       [f] {
         loop::compute_frame_dynamics(f->seed_arm, f->kin, f->q_typical, f->qd_typical, f->qdd_typical, nullptr,
                                      loop::TorqueSource::kComputed, f->dynamics);
       },
       [f] { return expect(f->dynamics.valid, "the dynamics are not valid"); }},
      // the dynamic follower: ABA steps at the CAN period towards a target with the wrist 0.5 rad away
      {"follower.frame", "one 30 fps frame: 8 steps of 4 ms", [f] { f->follower_state.reset(f->q_typical, 0); },
       [f] {
         f->follower_steps = f->follower_state.advance(f->seed_arm, f->follower_gains, f->follower, f->kin,
                                                       f->q_wrist_singular, 33'333'333);
       },
       [f] { return expect(f->follower_steps == 8, "steps " + std::to_string(f->follower_steps)); }},
      {"follower.gap", "a frame after a 10 s gap: the step cap", [f] { f->follower_state.reset(f->q_typical, 0); },
       [f] {
         f->follower_steps = f->follower_state.advance(f->seed_arm, f->follower_gains, f->follower, f->kin,
                                                       f->q_wrist_singular, 10'000'000'000);
       },
       [f] {
         return expect(f->follower_steps == loop::kMaxFollowerSteps, "steps " + std::to_string(f->follower_steps));
       }},
      // render: seed arm VRML meshes + overlays (axes, velocity arrow, joint bars, status text) at 640 x 480
      {"render.typical", "the robot on about a quarter of the frame", reset_frame,
       [f] { run_render(*f, f->view_typical); }, [f] { return check_coverage(*f, 0.2, 0.3, 0.02); }},
      {"render.fills_screen", "camera a few cm from the forearm: the robot covers the whole frame", reset_frame,
       [f] { run_render(*f, f->view_close); }, [f] { return check_coverage(*f, 1.0, 1.0, 0.95); }},
      {"render.typical_with_ghost", "the typical view and the translucent ghost of a target 0.25 rad ahead",
       reset_frame, [f] { run_render(*f, f->view_typical_ghost); },
       [f] { return check_with_ghost(*f, check_coverage(*f, 0.2, 0.4, 0.02)); }},
      {"render.fills_screen_with_ghost", "the close view and its ghost: the robot twice over the whole frame",
       reset_frame, [f] { run_render(*f, f->view_close_ghost); },
       [f] { return check_with_ghost(*f, check_coverage(*f, 1.0, 1.0, 0.95)); }},
      {"render.behind_camera", "the robot behind the camera: every mesh rejected", reset_frame,
       [f] { run_render(*f, f->view_behind); },
       [f, all_meshes] {
         return expect(f->render_status.is_ok() && f->render_stats.meshes_rejected == all_meshes &&
                           f->render_stats.triangles_drawn == 0,
                       "rejected " + std::to_string(f->render_stats.meshes_rejected) + " of " +
                           std::to_string(all_meshes) + " meshes, drew " +
                           std::to_string(f->render_stats.triangles_drawn) + " triangles");
       }},
  };
}

}  // namespace arkin::stage_work
