#include "firmware_like/loop/loop_setup.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "firmware_like/loop/obstacle_geometry.hpp"
#include "firmware_like/loop/robot_meshes.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/ik_numerical.hpp"
#include "kinematics/jacobian.hpp"
#include "kinematics/model_toml.hpp"
#include "kinematics/trajectory_csv.hpp"
#include "kinematics/trajectory_mapping.hpp"
#include "vision/calibration_file.hpp"
#include "vision/families.hpp"
#include "vision/pattern_file.hpp"

namespace arkin::loop {

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// T_marker_frame of the named frame, else of the first frame on that marker, else identity.
Pose3 frame_on_marker(const scene::Scene& scene, const std::string& preferred_name, int marker_id) {
  if (const scene::CommunicationFrame* f = scene.frame_named(preferred_name);
      f != nullptr && f->marker_id == marker_id) {
    return f->T_marker_frame;
  }
  for (const scene::CommunicationFrame& f : scene.frames) {
    if (f.marker_id == marker_id) return f.T_marker_frame;
  }
  return Pose3::identity();
}

// Over a fixed sample of the joint-limit box: the largest tool distance from the base, and the median
// manipulability.
void survey(const kinematics::RobotModel& robot, double& reach, double& median_manipulability) {
  kinematics::KinData data;
  reach = kinematics::tool_pose(robot, data, robot.zero()).t.norm();
  std::vector<double> w;
  for (int k = 1; k <= 2000; ++k) {
    const kinematics::JointVector q = kinematics::restart_point(robot, k);
    (void)kinematics::forward_kinematics(robot, data, q);
    reach = std::max(reach, data.T_world_tool.t.norm());
    kinematics::tool_jacobian(robot, data);
    w.push_back(kinematics::manipulability(robot, data));
  }
  std::nth_element(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(w.size() / 2), w.end());
  median_manipulability = w[w.size() / 2];
}

}  // namespace

bool camera_from_scene(const scene::Scene& scene, CameraIntrinsics& camera, std::string& error) {
  if (!scene.camera.calibration.empty()) {
    const vision::CalibrationLoad load = vision::load_calibration_file(scene.camera.calibration);
    if (!load.ok) {
      error = load.error;
      return false;
    }
    camera = load.camera;
    // A calibration holds for the image size it was made at: a scene that asks for another size would silently
    // run at the calibration's (or, scaled, with intrinsics nobody measured).
    if (scene.camera.size_given && (camera.width != scene.camera.width || camera.height != scene.camera.height)) {
      error = scene.file + ": [camera] width x height " + std::to_string(scene.camera.width) + "x" +
              std::to_string(scene.camera.height) + " but " + scene.camera.calibration + " was calibrated at " +
              std::to_string(camera.width) + "x" + std::to_string(camera.height) +
              " (drop width/height to use the calibration's size, or calibrate at this size)";
      return false;
    }
    return true;
  }
  camera = CameraIntrinsics{};
  camera.width = scene.camera.width;
  camera.height = scene.camera.height;
  const double half_fov = 0.5 * scene.camera.horizontal_fov_deg * 3.141592653589793 / 180.0;
  camera.fx = camera.fy = 0.5 * camera.width / std::tan(half_fov);
  camera.cx = 0.5 * (camera.width - 1);
  camera.cy = 0.5 * (camera.height - 1);
  return true;
}

SetupResult build_pipeline(const scene::Scene& scene, const RobotLoaders& loaders) {
  SetupResult result;
  auto res = std::make_unique<LoopResources>();
  PipelineModel& m = res->model;
  const std::string where = scene.file + ": ";

  if (!camera_from_scene(scene, m.camera, result.error)) return result;
  if (!limits::frame_fits(m.camera.width, m.camera.height)) {
    result.error = where + "camera: " + std::to_string(m.camera.width) + "x" + std::to_string(m.camera.height) +
                   " is larger than the frame capacity " + std::to_string(limits::kMaxFrameWidth) + "x" +
                   std::to_string(limits::kMaxFrameHeight) + " in either orientation (base/limits.hpp)";
    return result;
  }
  const Expected<render::RenderCamera> render_camera = render::make_render_camera(m.camera, 0.02, 20.0);
  if (!render_camera) {
    result.error = where + "camera: " + render_camera.status().message();
    return result;
  }
  m.render_camera = *render_camera;

  if (scene.tracking.detect_decimate == 2 &&
      (m.camera.width < 2 * vision::limits::kMinFrameSide || m.camera.height < 2 * vision::limits::kMinFrameSide)) {
    result.error = where + "tracking.detect_decimate: 2 needs frames of at least 32x32, the camera gives " +
                   std::to_string(m.camera.width) + "x" + std::to_string(m.camera.height);
    return result;
  }

  // Markers: one detector per family. Pattern markers share one: each adds its pattern_file to the scene's
  // pattern set, and is known to the detector by its index there.
  const std::string* family_of_detector[kMaxDetectorFamilies] = {};
  for (const scene::Marker& marker : scene.markers) {
    const vision::MarkerFamily* family = vision::find_family(marker.family);
    int code = marker.id;
    if (marker.family == "pattern") {
      if (!res->patterns) res->patterns = std::make_unique<vision::PatternSet>();
      for (const scene::Marker& other : scene.markers) {
        if (&other == &marker) break;
        if (other.family == "pattern" && other.pattern_file == marker.pattern_file) {
          result.error = where + "markers: id " + std::to_string(marker.id) + ": pattern_file " + marker.pattern_file +
                         " is marker " + std::to_string(other.id) + "'s too; two markers need two patterns";
          return result;
        }
      }
      std::string error;
      if (!vision::load_patt_file(marker.pattern_file, res->patterns.get(), &error)) {
        result.error = where + "markers: id " + std::to_string(marker.id) + ": pattern_file ";
        result.error += error;
        return result;
      }
      family = &res->patterns->family();
      code = res->patterns->count() - 1;
    }
    if (family == nullptr) {
      result.error = where + "markers: family \"" + marker.family + "\" (id " + std::to_string(marker.id) +
                     ") is not supported by the detector";
      return result;
    }
    int detector = -1;
    for (std::size_t d = 0; d < m.detectors.size(); ++d) {
      if (*family_of_detector[d] == marker.family) detector = static_cast<int>(d);
    }
    if (detector < 0) {
      if (m.detectors.full()) {
        result.error = where + "markers: more than " + std::to_string(kMaxDetectorFamilies) + " marker families";
        return result;
      }
      vision::Detector built;
      vision::DetectorParams params;
      params.decimate = scene.tracking.detect_decimate;
      params.max_markers = scene.tracking.detect_max_markers;
      if (const Status s = vision::make_detector(*family, params, &built); !s) {
        result.error = where + "markers: " + s.message();
        return result;
      }
      family_of_detector[m.detectors.size()] = &marker.family;
      (void)m.detectors.push_back(built);
      detector = static_cast<int>(m.detectors.size()) - 1;
    }
    if (m.markers.full()) {
      result.error = where + "markers: more than " + std::to_string(kMaxSceneMarkers) + " markers";
      return result;
    }
    MarkerSpec spec;
    spec.detector = detector;
    spec.id = marker.id;
    spec.code = code;
    spec.side_m = marker.size_m;
    spec.is_base = marker.role == scene::MarkerRole::kBase;
    spec.is_sensor = marker.role == scene::MarkerRole::kSensor;
    if (spec.is_base) {
      m.base_marker = static_cast<int>(m.markers.size());
      res->base_family = family;
      m.T_marker0_base = frame_on_marker(scene, "base", marker.id);
    }
    if (spec.is_sensor) {
      m.sensor_marker = static_cast<int>(m.markers.size());
      res->sensor_family = family;
      m.T_marker1_ee = frame_on_marker(scene, "ee_target", marker.id);
    }
    (void)m.markers.push_back(spec);
  }
  if (m.base_marker < 0) {
    result.error = where + "markers: the loop needs a marker with role \"base\" (where the robot stands)";
    return result;
  }
  // The pen picking a frame live: its marker among the declared ones, the tip from its calibration.
  if (scene.pen && !scene.pen->pick_frame.empty()) {
    for (std::size_t i = 0; i < m.markers.size(); ++i) {
      if (m.markers[i].id == scene.pen->marker_id) m.pen_marker = static_cast<int>(i);
    }
    if (m.pen_marker < 0 || m.pen_marker == m.base_marker) {
      result.error = where + "pen.marker: the pen needs its own marker, not marker 0 (the reference it picks in)";
      return result;
    }
    m.pen_tip = scene.pen->tip_m;
    m.pen_frame_name = scene.pen->pick_frame;
    m.pen_stillness = pen::stillness_for_fps(scene.camera.fps);
  }

  // The robot and its meshes.
  if (loaders.model == nullptr && (ends_with(scene.robot_model, ".urdf") || ends_with(scene.robot_model, ".xml"))) {
    result.error = where + "robot.model: this build reads TOML models only (URDF import is in the host program), got " +
                   scene.robot_model;
    return result;
  }
  kinematics::BuiltModel built = loaders.model != nullptr ? loaders.model(scene.robot_model, scene.robot_package_paths)
                                                          : kinematics::load_model(scene.robot_model);
  if (!built.model) {
    result.error = built.error_text();
    return result;
  }
  res->robot = std::move(*built.model);
  m.robot = &res->robot;
  render::MeshSetBuilder builder;
  robot_meshes::LoadOptions mesh_options;
  mesh_options.other_formats = loaders.other_mesh_formats;
  const robot_meshes::LoadResult meshes = robot_meshes::load(res->robot, builder, mesh_options);
  result.warnings = meshes.warnings;
  if (!meshes.ok) {
    result.error = meshes.error;
    return result;
  }
  res->meshes = builder.build();
  m.meshes = &res->meshes;
  double median_manipulability = 0.0;
  survey(res->robot, res->reach_m, median_manipulability);
  m.near_singular_manipulability = 0.1 * median_manipulability;
  m.overlays = scene.overlays;
  m.scales = vector_scales_for(res->robot, res->reach_m);
  m.follower.enabled = scene.follower.enabled;
  m.follower.frequency_hz = scene.follower.frequency_hz;
  m.follower.damping_ratio = scene.follower.damping_ratio;
  m.follower.gravity_compensation = scene.follower.gravity_compensation;
  m.follower.step_ns = scene.can.period_ns;
  if (m.follower.enabled) m.follower_gains = follower_gains(res->robot, m.follower);
  for (int i = 0; i < res->robot.dof; ++i) {
    const kinematics::DofLimits& l = res->robot.dof_limits[static_cast<std::size_t>(i)];
    res->joint_limits.push_back(hal::JointLimits{l.lower, l.upper, l.velocity, l.acceleration});
  }

  // Obstacles: the interference check of every frame.
  if (!scene.obstacles.empty()) {
    const std::vector<kinematics::ObstacleGeometry> obstacles = scene::obstacle_geometry(scene.obstacles);
    // Bodies with neither a collision radius nor <collision> shapes get a capsule that holds their visual meshes.
    kinematics::LinkProxyOptions proxy_options;
    proxy_options.body_bounds = meshes.body_bounds;
    kinematics::BuiltInterference built_interference =
        kinematics::make_interference_model(res->robot, obstacles, proxy_options);
    if (!built_interference.model) {
      result.error = where + "obstacles: " + built_interference.error;
      return result;
    }
    res->interference = std::move(built_interference.model);
    m.interference = &*res->interference;
    for (const kinematics::ObstacleGeometry& o : obstacles) (void)m.obstacles.push_back(o);
  }

  // Replay: the trajectory is loaded whenever the scene names one, whatever the mode the run starts in, so that a
  // switch to replay (the live view's mode control) reads no file and allocates nothing.
  m.start_mode = scene.mode;
  m.frame_period_ns = static_cast<std::int64_t>(1e9 / (scene.camera.fps > 0 ? scene.camera.fps : 30.0));
  // A run that starts interactive only loses the switch to replay when the trajectory cannot be read (a warning);
  // one that starts in replay cannot run without it (an error).
  const auto load_trajectory = [&]() -> std::string {
    std::error_code ec;
    if (!std::filesystem::exists(scene.trajectory, ec) && !scene.trajectory_mapping.empty()) {
      return scene.trajectory + ": no such file (the log to read through " + scene.trajectory_mapping + ")";
    }
    if (!std::filesystem::exists(scene.trajectory, ec)) {
      return scene.trajectory + ": no such file; make it with `arkin simulate --model MODEL --script " +
             "SCRIPT.toml --out " + scene.trajectory + "` (the scene's first lines say which)";
    }
    kinematics::Trajectory t;
    if (scene.trajectory_mapping.empty()) {
      t = kinematics::load_trajectory_csv(scene.trajectory, res->robot, scene.clamp_trajectory);
    } else {
      kinematics::TrajectoryMapping mapping;
      if (std::string e = kinematics::load_trajectory_mapping(scene.trajectory_mapping, res->robot, mapping);
          !e.empty()) {
        return e;
      }
      t = kinematics::load_mapped_trajectory(scene.trajectory, mapping, res->robot, scene.clamp_trajectory);
    }
    if (!t.errors.empty()) return t.errors.front();
    if (t.t.size() < 2) return scene.trajectory + ": replay needs at least two samples";
    if (t.clamped > 0) {
      result.warnings.push_back(scene.trajectory + ": " + std::to_string(t.clamped) +
                                " joint positions clamped into the model's limits (--clamp)");
    }
    res->trajectory.t = std::move(t.t);
    res->trajectory.q = std::move(t.q);
    res->trajectory.qd = std::move(t.qd);
    res->trajectory.tau = std::move(t.tau);
    m.trajectory = &res->trajectory;
    return {};
  };
  if (!scene.trajectory.empty()) {
    if (std::string e = load_trajectory(); !e.empty()) {
      if (scene.mode == scene::Mode::kReplay) {
        result.error = e;
        return result;
      }
      result.warnings.push_back(e + " (the run starts interactive; switching to replay is off)");
    }
  }

  m.sensor_limits.max_speed_mps = scene.tracking.max_hand_speed_mps;
  m.sensor_limits.max_rate_radps = scene.tracking.max_hand_rate_dps * 3.141592653589793 / 180.0;
  m.base_hold_ns = static_cast<std::int64_t>(scene.tracking.base_hold_s * 1e9);
  m.budget_ns[kStageDetect] = scene.budgets.detect_ns;
  m.budget_ns[kStageIk] = scene.budgets.ik_ns;
  m.budget_ns[kStageRender] = scene.budgets.render_ns;
  m.budget_ns[kStageFrame] = scene.budgets.frame_ns;
  result.resources = std::move(res);
  return result;
}

void restrict_to_bus_limits(LoopResources& resources, const hal::CanBusConfig& bus) {
  kinematics::RobotModel& robot = resources.robot;
  for (int i = 0; i < robot.dof && static_cast<std::size_t>(i) < bus.nodes; ++i) {
    kinematics::DofLimits& l = robot.dof_limits[static_cast<std::size_t>(i)];
    const hal::JointLimits& g = bus.gate.limits[static_cast<std::size_t>(i)];
    l.lower = std::max(l.lower, g.q_min);
    l.upper = std::min(l.upper, g.q_max);
    l.velocity = std::min(l.velocity, g.v_max);
    l.acceleration = std::min(l.acceleration, g.a_max);
  }
}

}  // namespace arkin::loop
