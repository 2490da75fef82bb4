#include "firmware_like/scene/scene.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <set>

#include "base/config/pose_table.hpp"
#include "base/config/reader.hpp"
#include "base/limits.hpp"

namespace arkin::scene {
namespace {

using config::Reader;

std::string resolve(const std::string& base_folder, const std::string& path) {
  if (path.empty() || std::filesystem::path(path).is_absolute()) {
    return path;
  }
  return (std::filesystem::path(base_folder) / path).lexically_normal().string();
}

// The pose syntax shared with board files (base/config/pose_table.hpp).
Pose3 read_pose(const Reader& table) {
  return config::read_pose_table(table);
}

std::int64_t micros_to_ns(double us) {
  return static_cast<std::int64_t>(std::llround(us * 1e3));
}

Scene read_scene(const Reader& root, const std::string& base_folder) {
  Scene scene;
  scene.file = root.file();
  root.reject_unknown_keys({"mode", "camera", "markers", "frames", "pen", "robot", "replay", "obstacles", "tracking",
                            "can", "budgets", "outputs", "overlays", "follower"});
  scene.mode =
      root.one_of_or("mode", {"interactive", "replay"}, "interactive") == "replay" ? Mode::kReplay : Mode::kInteractive;

  if (auto camera = root.optional_table("camera")) {
    camera->reject_unknown_keys({"source", "calibration", "width", "height", "fps", "horizontal_fov_deg"});
    scene.camera.source = camera->string_or("source", "synthetic");
    scene.camera.calibration = resolve(base_folder, camera->string_or("calibration", ""));
    scene.camera.size_given = camera->has("width") || camera->has("height");
    scene.camera.width = static_cast<int>(camera->integer_in_or("width", 16, arkin::limits::kMaxFrameSide, 640));
    scene.camera.height = static_cast<int>(camera->integer_in_or("height", 16, arkin::limits::kMaxFrameSide, 480));
    scene.camera.fps = camera->number_in_or("fps", 1.0, 240.0, 60.0);
    scene.camera.horizontal_fov_deg = camera->number_in_or("horizontal_fov_deg", 10.0, 170.0, 60.0);
    if (scene.camera.source != "synthetic" && scene.camera.source.rfind("/dev/", 0) != 0) {
      scene.camera.source = resolve(base_folder, scene.camera.source);
    }
  }

  std::set<int> marker_ids;
  const std::vector<Reader> markers = root.tables("markers");
  if (markers.empty()) {
    root.error("markers", "expected at least one [[markers]] entry");
  }
  for (const Reader& m : markers) {
    m.reject_unknown_keys({"family", "id", "size_m", "role", "pattern_file"});
    Marker marker;
    marker.family = m.one_of("family", {"tag36h11", "tag25h9", "aruco_4x4_50", "aruco_5x5_100", "aruco_6x6_250",
                                        "aruco_mip_36h12", "pattern"});
    // A value that failed its own check must not also fail the cross checks below (id 5000 is not "id 0
    // declared twice", a mistyped role is not a second base).
    const std::size_t errors_before_id = m.errors().messages().size();
    marker.id = static_cast<int>(m.integer_in("id", 0, 4095));
    const bool id_read = m.errors().messages().size() == errors_before_id;
    marker.size_m = m.number_in("size_m", 0.005, 2.0);
    const std::size_t errors_before_role = m.errors().messages().size();
    std::string role = m.one_of_or("role", {"base", "sensor", "world", "other"}, "other");
    if (m.errors().messages().size() != errors_before_role) role = "other";
    marker.role = role == "base"     ? MarkerRole::kBase
                  : role == "sensor" ? MarkerRole::kSensor
                  : role == "world"  ? MarkerRole::kWorld
                                     : MarkerRole::kOther;
    if (marker.family == "pattern") {
      marker.pattern_file = resolve(base_folder, m.string("pattern_file"));
    } else if (m.has("pattern_file")) {
      m.error("pattern_file", "only markers of family \"pattern\" have a pattern file");
    }
    if (id_read && !marker_ids.insert(marker.id).second) {
      m.error("id", "marker id " + std::to_string(marker.id) + " is declared twice");
    }
    scene.markers.push_back(marker);
  }
  for (MarkerRole role : {MarkerRole::kBase, MarkerRole::kSensor}) {
    int count = 0;
    for (const Marker& marker : scene.markers) {
      count += marker.role == role ? 1 : 0;
    }
    if (count > 1) {
      root.error("markers", std::string("more than one marker has role \"") + to_string(role) + "\"");
    }
  }
  if (scene.mode == Mode::kInteractive && !scene.markers.empty() &&
      (scene.marker_with_role(MarkerRole::kBase) == nullptr ||
       scene.marker_with_role(MarkerRole::kSensor) == nullptr)) {
    root.error("markers", "interactive mode needs one marker with role \"base\" and one with role \"sensor\"");
  }

  for (const Reader& f : root.tables("frames")) {
    f.reject_unknown_keys({"name", "marker", "pose"});
    CommunicationFrame frame;
    frame.name = f.string("name");
    frame.marker_id = static_cast<int>(f.integer_in("marker", 0, 4095));
    if (!marker_ids.count(frame.marker_id) && f.has("marker")) {
      f.error("marker", "no [[markers]] entry has id " + std::to_string(frame.marker_id));
    }
    frame.T_marker_frame = f.has("pose") ? read_pose(f.table("pose")) : Pose3::identity();
    if (scene.frame_named(frame.name) != nullptr) {
      f.error("name", "frame \"" + frame.name + "\" is declared twice");
    }
    scene.frames.push_back(frame);
  }

  if (auto pen = root.optional_table("pen")) {
    pen->reject_unknown_keys({"marker", "tip", "pivot_rms_m", "pick_frame"});
    Pen p;
    p.marker_id = static_cast<int>(pen->integer_in("marker", 0, 4095));
    if (!marker_ids.count(p.marker_id) && pen->has("marker")) {
      pen->error("marker", "no [[markers]] entry has id " + std::to_string(p.marker_id));
    }
    const std::vector<double> tip = pen->numbers("tip", 3);
    p.tip_m = Eigen::Vector3d(tip[0], tip[1], tip[2]);
    if (p.tip_m.norm() > 1.0) {
      pen->error("tip",
                 "expected the tip within 1 m of the pen marker (metres), got " + std::to_string(p.tip_m.norm()));
    }
    p.pivot_rms_m = pen->number_in_or("pivot_rms_m", 0.0, 1.0, 0.0);
    p.pick_frame = pen->string_or("pick_frame", "");
    scene.pen = p;
  }

  const Reader robot = root.table("robot");
  robot.reject_unknown_keys({"model", "package_paths"});
  scene.robot_model = resolve(base_folder, robot.string("model"));
  if (robot.has("package_paths")) {
    for (const std::string& folder : robot.strings("package_paths")) {
      scene.robot_package_paths.push_back(resolve(base_folder, folder));
    }
  }

  if (auto replay = root.optional_table("replay")) {
    replay->reject_unknown_keys({"trajectory", "clamp", "mapping"});
    scene.trajectory = resolve(base_folder, replay->string("trajectory"));
    scene.trajectory_mapping = resolve(base_folder, replay->string_or("mapping", ""));
    scene.clamp_trajectory = replay->boolean_or("clamp", false);
  }
  if (scene.mode == Mode::kReplay && scene.trajectory.empty()) {
    root.error("replay", "replay mode needs [replay] trajectory = \"...csv\"");
  }

  for (const Reader& o : root.tables("obstacles")) {
    o.reject_unknown_keys({"name", "shape", "pose", "size", "radius", "height"});
    Obstacle obstacle;
    obstacle.name = o.string_or("name", "obstacle");
    obstacle.shape =
        o.one_of("shape", {"box", "cylinder"}) == "cylinder" ? ObstacleShape::kCylinder : ObstacleShape::kBox;
    obstacle.T_base_obstacle = o.has("pose") ? read_pose(o.table("pose")) : Pose3::identity();
    if (obstacle.shape == ObstacleShape::kBox) {
      const std::vector<double> size = o.numbers("size", 3);
      obstacle.size = Eigen::Vector3d(size[0], size[1], size[2]);
      if (obstacle.size.minCoeff() <= 0.0) {
        o.error("size", "expected three positive extents in metres");
      }
    } else {
      const double radius = o.positive_number("radius");
      obstacle.size = Eigen::Vector3d(radius, radius, o.positive_number("height"));
    }
    scene.obstacles.push_back(obstacle);
  }

  if (auto tracking = root.optional_table("tracking")) {
    tracking->reject_unknown_keys(
        {"max_hand_speed_mps", "max_hand_rate_dps", "base_hold_s", "detect_decimate", "detect_max_markers"});
    scene.tracking.max_hand_speed_mps = tracking->number_in_or("max_hand_speed_mps", 0.01, 50.0, 2.0);
    scene.tracking.max_hand_rate_dps = tracking->number_in_or("max_hand_rate_dps", 1.0, 10000.0, 720.0);
    scene.tracking.base_hold_s = tracking->number_in_or("base_hold_s", 0.0, 60.0, 1.0);
    scene.tracking.detect_decimate = static_cast<int>(tracking->integer_in_or("detect_decimate", 1, 2, 1));
    scene.tracking.detect_max_markers = static_cast<int>(tracking->integer_in_or(
        "detect_max_markers", 1, static_cast<std::int64_t>(arkin::limits::kMaxMarkers), Tracking{}.detect_max_markers));
  }

  if (auto can = root.optional_table("can")) {
    const bool inline_drives = can->has("drive");
    if (!inline_drives) {
      can->reject_unknown_keys({"enabled", "interface", "nodes", "drives", "period_ms", "heartbeat_timeout_ms",
                                "transition_timeout_ms", "boot_timeout_ms", "boot_grace_ms", "sdo_timeout_ms",
                                "drive_heartbeat_ms", "master_heartbeat_ms", "lost_tpdo_limit", "master_node_id",
                                "drive_master_timeout_ms"});
      hal::read_bus_timing(*can, scene.can.timing);
      scene.can.period_ns = scene.can.timing.gate.period_ns;
    }
    scene.can.enabled = can->boolean_or("enabled", true);
    scene.can.interface = can->string_or("interface", "loopback");
    if (can->has("nodes")) {
      if (inline_drives || can->has("drives"))
        can->error("nodes", "give nodes or the drives ([[can.drive]] or drives), not both");
      for (double node : can->numbers("nodes", 0)) {
        if (node < 1 || node > 127 || node != std::floor(node)) {
          char got[32];
          std::snprintf(got, sizeof(got), "%.15g", node);  // 200, not 200.000000
          can->error("nodes", std::string("expected node ids 1..127, got ") + got);
          break;
        }
        scene.can.nodes.push_back(static_cast<int>(node));
      }
      if (scene.can.nodes.empty()) can->error("nodes", "expected at least one node id (one per joint)");
    }
    if (can->has("drives")) {
      if (inline_drives) can->error("drives", "give a drives file or [[can.drive]] tables, not both");
      const std::string path = resolve(base_folder, can->string("drives"));
      hal::DriveSetup setup;
      if (std::string e = hal::load_drive_file(path, setup); !e.empty()) {
        std::size_t from = 0;
        while (from < e.size()) {
          const std::size_t eol = e.find('\n', from);
          can->error("drives", e.substr(from, eol == std::string::npos ? std::string::npos : eol - from));
          from = eol == std::string::npos ? e.size() : eol + 1;
        }
      } else {
        hal::read_bus_timing(*can, setup.bus);  // the scene's own timing keys over the file's
        scene.can.period_ns = setup.bus.gate.period_ns;
        scene.can.drives = std::move(setup);
      }
    } else if (inline_drives) {
      hal::DriveSetup setup;
      setup.source = root.file() + " [can]";
      hal::read_drive_setup(*can, base_folder, {"enabled", "interface", "nodes", "drives"}, setup);
      scene.can.period_ns = setup.bus.gate.period_ns;
      scene.can.drives = std::move(setup);
    }
    if (scene.can.enabled && !scene.can.drives && hal::needs_drive_file(scene.can.interface)) {
      can->error("interface", "\"" + scene.can.interface +
                                  "\" is a real bus: give the arm's drives ([[can.drive]] tables or drives = "
                                  "\"FILE\"; docs/CAN.md); the built-in scaling is arkin-arm's demo arm");
    }
  }

  if (auto budgets = root.optional_table("budgets")) {
    budgets->reject_unknown_keys({"detect_us", "ik_us", "render_us", "frame_us", "can_cycle_us"});
    scene.budgets.detect_ns = micros_to_ns(budgets->number_in_or("detect_us", 1.0, 1e6, 1000.0));
    scene.budgets.ik_ns = micros_to_ns(budgets->number_in_or("ik_us", 1.0, 1e6, 50.0));
    scene.budgets.render_ns = micros_to_ns(budgets->number_in_or("render_us", 1.0, 1e6, 1000.0));
    scene.budgets.frame_ns = micros_to_ns(budgets->number_in_or("frame_us", 1.0, 1e6, 2500.0));
    scene.budgets.can_cycle_ns = micros_to_ns(budgets->number_in_or("can_cycle_us", 1.0, 1e6, 50.0));
  }

  if (auto overlays = root.optional_table("overlays")) {
    overlays->reject_unknown_keys({"velocity", "acceleration", "links", "torques", "reactions", "effort", "legend"});
    Overlays& o = scene.overlays;
    o.velocity = overlays->boolean_or("velocity", o.velocity);
    o.acceleration = overlays->boolean_or("acceleration", o.acceleration);
    o.links = overlays->boolean_or("links", o.links);
    o.torques = overlays->boolean_or("torques", o.torques);
    o.reactions = overlays->boolean_or("reactions", o.reactions);
    o.effort = overlays->boolean_or("effort", o.effort);
    o.legend = overlays->boolean_or("legend", o.legend);
  }

  if (auto follower = root.optional_table("follower")) {
    follower->reject_unknown_keys({"enabled", "frequency_hz", "damping_ratio", "gravity_compensation"});
    Follower& f = scene.follower;
    f.enabled = follower->boolean_or("enabled", true);
    f.frequency_hz = follower->number_in_or("frequency_hz", 0.1, 50.0, f.frequency_hz);
    f.damping_ratio = follower->number_in_or("damping_ratio", 0.05, 5.0, f.damping_ratio);
    f.gravity_compensation = follower->boolean_or("gravity_compensation", f.gravity_compensation);
  }

  if (auto outputs = root.optional_table("outputs")) {
    outputs->reject_unknown_keys({"sinks", "summary", "frames_jsonl", "latency_png", "http", "http_fps", "http_quality",
                                  "http_max_clients", "http_token"});
    if (outputs->has("sinks")) {
      scene.outputs.sinks.clear();
      for (const std::string& sink : outputs->strings("sinks")) {
        scene.outputs.sinks.push_back(sink.rfind("mp4:", 0) == 0 || sink.rfind("png:", 0) == 0
                                          ? sink.substr(0, 4) + resolve(base_folder, sink.substr(4))
                                          : sink);
      }
    }
    scene.outputs.summary = resolve(base_folder, outputs->string_or("summary", "out/summary.json"));
    scene.outputs.frames_jsonl = resolve(base_folder, outputs->string_or("frames_jsonl", ""));
    scene.outputs.latency_png = resolve(base_folder, outputs->string_or("latency_png", "out/latency.png"));
    Outputs& o = scene.outputs;
    o.http = outputs->string_or("http", "");
    o.http_fps = outputs->number_in_or("http_fps", 0.1, 120.0, o.http_fps);
    o.http_quality = static_cast<int>(outputs->integer_in_or("http_quality", 1, 100, o.http_quality));
    o.http_max_clients = static_cast<int>(outputs->integer_in_or("http_max_clients", 1, 64, o.http_max_clients));
    o.http_token = outputs->string_or("http_token", "");
  }
  return scene;
}

}  // namespace

const Marker* Scene::marker_with_role(MarkerRole role) const {
  for (const Marker& marker : markers) {
    if (marker.role == role) {
      return &marker;
    }
  }
  return nullptr;
}

const CommunicationFrame* Scene::frame_named(const std::string& name) const {
  for (const CommunicationFrame& frame : frames) {
    if (frame.name == name) {
      return &frame;
    }
  }
  return nullptr;
}

std::optional<std::string> parse_overlay_list(std::string_view list, Overlays& overlays) {
  Overlays chosen{false, false, false, false, false, false, false};
  if (list == "all") {
    overlays = Overlays{true, true, true, true, true, true, true};
    return std::nullopt;
  }
  if (list == "none") {
    overlays = chosen;
    return std::nullopt;
  }
  for (;;) {
    const std::size_t comma = list.find(',');
    const std::string_view name = list.substr(0, comma);
    bool* flag = name == "velocity"       ? &chosen.velocity
                 : name == "acceleration" ? &chosen.acceleration
                 : name == "links"        ? &chosen.links
                 : name == "torques"      ? &chosen.torques
                 : name == "reactions"    ? &chosen.reactions
                 : name == "effort"       ? &chosen.effort
                 : name == "legend"       ? &chosen.legend
                                          : nullptr;
    if (flag == nullptr) {
      return "unknown overlay \"" + std::string(name) + "\" (expected " + kOverlayNames + ", all or none)";
    }
    *flag = true;
    if (comma == std::string_view::npos) break;
    list = list.substr(comma + 1);
  }
  overlays = chosen;
  return std::nullopt;
}

const char* to_string(Mode mode) noexcept {
  return mode == Mode::kReplay ? "replay" : "interactive";
}
const char* to_string(MarkerRole role) noexcept {
  switch (role) {
    case MarkerRole::kBase: return "base";
    case MarkerRole::kSensor: return "sensor";
    case MarkerRole::kWorld: return "world";
    case MarkerRole::kOther: return "other";
  }
  return "other";
}

LoadResult load_scene_from_string(const std::string& text, const std::string& display_name,
                                  const std::string& base_folder) {
  config::Loaded loaded = config::load_string(text, display_name);
  if (!loaded.reader) {
    return {std::nullopt, loaded.error};
  }
  Scene scene = read_scene(*loaded.reader, base_folder);
  if (!loaded.reader->ok()) {
    return {std::nullopt, loaded.reader->errors().text()};
  }
  return {std::move(scene), ""};
}

LoadResult load_scene(const std::string& path) {
  config::Loaded loaded = config::load_file(path);
  if (!loaded.reader) {
    return {std::nullopt, loaded.error};
  }
  const std::string folder = std::filesystem::path(path).parent_path().string();
  Scene scene = read_scene(*loaded.reader, folder.empty() ? "." : folder);
  if (!loaded.reader->ok()) {
    return {std::nullopt, loaded.reader->errors().text()};
  }
  return {std::move(scene), ""};
}

}  // namespace arkin::scene
