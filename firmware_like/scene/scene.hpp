// The scene file (scenes/*.toml): everything the realtime loop needs to know about the world, read and
// validated once at start-up. Units: metres, radians (angles in the file are degrees where the key says
// `_deg`), seconds in the file, nanoseconds inside. See docs/SCENE.md for every key.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/pose.hpp"
#include "hal/master/drive_file.hpp"

namespace arkin::scene {

enum class Mode { kInteractive, kReplay };
enum class MarkerRole { kBase, kSensor, kWorld, kOther };
enum class ObstacleShape { kBox, kCylinder };

struct Camera {
  std::string source = "synthetic";  // "synthetic", a video/image pattern, or /dev/videoN
  std::string calibration;           // OpenCV FileStorage / ROS camera_info YAML; empty: from width/height/fov
  int width = 640;
  int height = 480;
  double fps = 60.0;
  double horizontal_fov_deg = 60.0;  // used only without a calibration file
  bool size_given = false;           // width or height written in the scene: must agree with the calibration
};

struct Marker {
  std::string family;  // tag36h11, tag25h9, aruco_4x4_50, aruco_5x5_100, aruco_6x6_250, aruco_mip_36h12, pattern
  int id = 0;
  double size_m = 0.05;  // side of the black square
  MarkerRole role = MarkerRole::kOther;
  std::string pattern_file;  // pattern markers only
};

// A named frame fixed to a marker: T_marker_frame maps frame coordinates into the marker's.
struct CommunicationFrame {
  std::string name;
  int marker_id = 0;
  Pose3 T_marker_frame;
};

// The tracked pen (arkin pen calibrate writes it): its marker and the tip found by pivot calibration.
struct Pen {
  int marker_id = 0;
  Eigen::Vector3d tip_m{0.0, 0.0, 0.0};  // tip in the pen marker's frame, metres
  double pivot_rms_m = 0.0;              // the calibration's RMS residual, metres (informative)
  std::string pick_frame;                // `arkin run` picks this [[frames]] entry live (empty: no pick)
};

struct Obstacle {
  std::string name;
  ObstacleShape shape = ObstacleShape::kBox;
  Pose3 T_base_obstacle;          // relative to the robot base (marker 0's communication frame)
  Eigen::Vector3d size{0, 0, 0};  // box: full extents x, y, z; cylinder: radius, radius, height (along z)
};

struct Tracking {
  double max_hand_speed_mps = 2.0;   // marker 1 moving faster than this is a jump: rejected
  double max_hand_rate_dps = 720.0;  // ... or turning faster than this
  double base_hold_s = 1.0;          // marker 0 lost: keep its last pose this long, then invalid
  int detect_decimate = 1;           // 2: quads found at half resolution (detect ~2x faster; markers under ~24 px lost)
  int detect_max_markers = 128;      // markers one family reports per frame (more: the frame counts as capped)
};

struct Can {
  bool enabled = true;
  std::string interface = "loopback";  // "loopback" (in-process virtual arm), "vcan0", "can0"
  std::vector<int> nodes;              // one CiA 402 node id per joint, in joint order (the demo arm's drives)
  std::int64_t period_ns = 4'000'000;  // SYNC period
  // The arm's own drives: [[can.drive]] tables or `drives = "FILE"` (hal/master/drive_file.hpp). Absent: the
  // demo arm's drives on `nodes` (loopback and vcan only).
  std::optional<hal::DriveSetup> drives;
  hal::CanBusConfig timing;  // the [can] table's timing keys (heartbeat, transition, lost_tpdo_limit, ...)
};

struct Budgets {  // per stage, nanoseconds
  std::int64_t detect_ns = 1'000'000;
  std::int64_t ik_ns = 50'000;
  std::int64_t render_ns = 1'000'000;
  std::int64_t frame_ns = 2'500'000;
  std::int64_t can_cycle_ns = 50'000;
};

struct Outputs {
  std::vector<std::string> sinks{"mp4:out/demo.mp4"};  // see hal/sink/frame_sink.hpp for the forms
  std::string summary = "out/summary.json";
  std::string frames_jsonl;  // empty: no per-frame lines
  std::string latency_png = "out/latency.png";
  // The live view (docs/LIVE_VIEW.md): "HOST:PORT" (empty: off), JPEG rate and quality, streaming clients of each
  // kind at most, access token (empty: none).
  std::string http;
  double http_fps = 10.0;
  int http_quality = 80;
  int http_max_clients = 8;
  std::string http_token;
};

// What the frame's dynamics overlays show ([overlays]; `arkin run --overlays LIST` replaces it).
struct Overlays {
  bool velocity = true;       // velocity arrows at the tool (and the links' centres of mass with `links`)
  bool acceleration = false;  // acceleration arrows at the same points
  bool links = false;         // the arrows at every link's centre of mass too, not only at the tool
  bool torques = true;        // an arc about each joint axis with its torque
  bool reactions = false;     // reaction force and moment arrows at every joint and at the mount
  bool effort = true;         // |torque| against the model's effort limit in each joint's gauge
  bool legend = true;         // the arrows' scales and units
};
// The names `arkin run --overlays` takes, comma-separated, or "all" / "none".
inline constexpr const char* kOverlayNames = "velocity, acceleration, links, torques, reactions, effort, legend";
// Sets `overlays` to exactly the listed ones; an unknown name gives an error naming it.
std::optional<std::string> parse_overlay_list(std::string_view list, Overlays& overlays);

// [follower]: the arm as a simulated multibody driven to the IK target (firmware_like/loop/dynamic_follower.hpp).
struct Follower {
  bool enabled = false;
  double frequency_hz = 3.0;
  double damping_ratio = 0.7;
  bool gravity_compensation = true;
};

struct Scene {
  std::string file;
  Mode mode = Mode::kInteractive;
  Camera camera;
  std::vector<Marker> markers;
  std::vector<CommunicationFrame> frames;
  std::optional<Pen> pen;
  std::string robot_model;  // path, relative paths resolved against the scene file's folder
  // [robot] package_paths: folders searched for a URDF's package:// meshes before ROS_PACKAGE_PATH (resolved
  // like robot_model).
  std::vector<std::string> robot_package_paths;
  std::string trajectory;          // replay mode: CSV from `arkin simulate`
  bool clamp_trajectory = false;   // [replay] clamp: positions outside the limits clamped (else an error)
  std::string trajectory_mapping;  // [replay] mapping: another solver's log read through this (resolved like model)
  std::vector<Obstacle> obstacles;
  Tracking tracking;
  Can can;
  Budgets budgets;
  Outputs outputs;
  Overlays overlays;
  Follower follower;

  [[nodiscard]] const Marker* marker_with_role(MarkerRole role) const;
  [[nodiscard]] const CommunicationFrame* frame_named(const std::string& name) const;
};

struct LoadResult {
  std::optional<Scene> scene;
  std::string errors;  // one line per problem, each "file:line: key: problem"
};

LoadResult load_scene(const std::string& path);
LoadResult load_scene_from_string(const std::string& text, const std::string& display_name,
                                  const std::string& base_folder = ".");

const char* to_string(Mode mode) noexcept;
const char* to_string(MarkerRole role) noexcept;

}  // namespace arkin::scene
