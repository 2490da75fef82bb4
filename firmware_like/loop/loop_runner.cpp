#include "firmware_like/loop/loop_runner.hpp"

#include <pthread.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <ctime>
#include <memory>
#include <optional>
#include <thread>

#include "base/clock.hpp"
#include "base/heap_guard.hpp"
#include "base/output_path.hpp"
#include "base/spsc_ring.hpp"
#include "base/triple_buffer.hpp"
#include "firmware_like/loop/can_link.hpp"
#include "firmware_like/loop/frame_pipeline.hpp"
#include "firmware_like/loop/latency_plot.hpp"
#include "firmware_like/loop/loop_setup.hpp"
#include "firmware_like/loop/robot_description.hpp"
#include "firmware_like/loop/telemetry.hpp"
#include "firmware_like/scene/scene_edit.hpp"
#include "firmware_like/synthetic/synthetic_camera.hpp"
#if ARKIN_FIRMWARE_BUILD
#include "hal/camera/v4l2_camera.hpp"
#else
#include "hal/camera/opencv_camera.hpp"
#endif
#include "hal/cia402/drive_state.hpp"
#include "hal/http/live_view.hpp"
#include "hal/sink/frame_sink.hpp"

namespace arkin::loop {

namespace {

std::atomic<bool> g_stop_signal{false};

extern "C" void on_stop_signal(int /*signal*/) {
  g_stop_signal.store(true);
}

void sleep_ns(std::int64_t ns) noexcept {
  const timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
  nanosleep(&ts, nullptr);
}

struct OutputFrame {
  StaticImage<Rgb8, limits::kMaxFrameWidth, limits::kMaxFrameHeight> image;
  std::uint64_t sequence = 0;
};

// One per-frame JSON line's content, handed from the frame thread to the sink thread by value.
struct FrameLine {
  std::uint64_t sequence = 0;
  std::int64_t capture_ns = 0;
  std::array<std::int64_t, kStageCount> stage_ns{};
  std::uint8_t base_state = 0, sensor_state = 0, ik_status = 0;
  bool ik_ran = false, targets_valid = false, deadline_missed = false;
  int markers = 0;
  bool detect_capped = false;  // a detector cap was hit this frame (more markers or candidates than it keeps)
  int dof = 0;
  std::array<double, limits::kMaxJoints> q_target{}, q_shown{};
  double ik_position_error_m = 0.0;
  bool dynamics = false;
  TorqueSource tau_source = TorqueSource::kComputed;
  std::array<double, limits::kMaxJoints> tau{};
  std::size_t labels_dropped = 0;
  bool replay = false, switching = false;  // the mode in force, on the switch ramp
  double replay_t_s = 0.0;
};

// A frame the pen picked live: the frame thread hands it to the sink thread, which writes it into the scene.
struct PenPick {
  std::uint64_t sequence = 0;
  std::array<double, 12> T_marker0_frame{};  // R column by column, then t (the ring copies plain bytes)
};

// The CAN side's counters as the summary shows them, copied by the thread that owns them (the CAN thread, or the
// frame thread in lockstep) for the live view, and from the master at the end.
struct CanCounters {
  hal::MasterCounters counters;
  std::uint64_t tpdo_lost = 0, gate_clamped = 0, gate_velocity_limited = 0, gate_stale_hold = 0;
  hal::SafeStopReason safe_stop = hal::SafeStopReason::kNone;
  double tracking_error_rad = 0.0;
  std::size_t nodes = 0;
  std::array<CanNodeView, hal::limits::kMaxNodes> node{};
  StageCounter cycle_work;
  StageCounter wakeup;
};

// The frame thread's counters for the live view's summary, copied every few frames (only with the view on).
struct LiveStats {
  PipelineStats pipeline;
  std::uint64_t frames_dropped = 0, follower_steps_cut = 0, follower_restarts = 0, frame_allocations = 0;
};

void fill_can_counters(const CanLink& can, const StageCounter& wakeup, CanCounters& out) noexcept {
  const hal::MasterWorkspace& m = can.master();
  const hal::CanBusConfig& bus = can.bus_config();
  out.counters = m.counters;
  out.tpdo_lost = hal::tpdo_lost(bus, m);
  out.gate_clamped = m.gate.clamped;
  out.gate_velocity_limited = m.gate.velocity_limited;
  out.gate_stale_hold = m.gate.stale_hold;
  out.safe_stop = m.safe_stop;
  out.nodes = bus.nodes;
  double tracking_error = 0.0;
  for (std::size_t j = 0; j < bus.nodes; ++j) {
    tracking_error = std::max(tracking_error, std::fabs(m.gated[j] - hal::measured_position(bus, m, j)));
    const hal::NodeRuntime& n = m.nodes[j];
    out.node[j].id = n.id;
    out.node[j].drive_state = static_cast<std::uint8_t>(hal::cia402::decode_statusword(n.statusword));
    out.node[j].heartbeat_lost = n.heartbeat_lost;
    out.node[j].position_valid = n.position_valid;
  }
  out.tracking_error_rad = tracking_error;
  out.cycle_work = can.cycle_work();
  out.wakeup = wakeup;
}

struct LiveStatus {
  std::uint64_t frames = 0, deadline_misses = 0, dropped = 0;
  tracking::BaseState base = tracking::BaseState::kNeverSeen;
  tracking::SensorState sensor = tracking::SensorState::kNeverSeen;
  const char* ik = "";
  std::int64_t frame_ns = 0;
};

// Cameras other than the synthetic one: files and devices through OpenCV on the host; V4L2 devices directly in the
// firmware build (no OpenCV).
#if ARKIN_FIRMWARE_BUILD
using DeviceCamera = hal::V4l2Camera;
constexpr bool kFilesAsCameras = false;
#else
using DeviceCamera = hal::OpenCvCamera;
constexpr bool kFilesAsCameras = true;
#endif

// Where frames come from: the synthetic scene, or a file / device (capture thread only).
class FrameSource {
 public:
  std::unique_ptr<demo::SyntheticCamera> synthetic;
  std::unique_ptr<DeviceCamera> opencv;
  bool device = false;  // a V4L2 device paces itself

  Status read(std::uint64_t sequence, hal::CameraFrame& frame) {
    if (synthetic) return synthetic->capture(sequence, frame);
    return opencv->read(frame);
  }
};

struct Shared {
  std::unique_ptr<TripleBuffer<hal::CameraFrame>> frames = std::make_unique<TripleBuffer<hal::CameraFrame>>();
  std::unique_ptr<TripleBuffer<OutputFrame>> outputs = std::make_unique<TripleBuffer<OutputFrame>>();
  std::unique_ptr<SpscRing<FrameLine, 1024>> lines = std::make_unique<SpscRing<FrameLine, 1024>>();
  std::unique_ptr<SpscRing<PenPick, 16>> pen_picks = std::make_unique<SpscRing<PenPick, 16>>();
  std::uint64_t pen_written = 0, pen_write_failures = 0;
  TripleBuffer<LiveStatus> live;
  std::atomic<bool> stop{false};          // capture + frame threads
  std::atomic<bool> source_ended{false};  // the file / sequence ran out
  std::atomic<bool> frames_done{false};   // the frame thread has exited
  std::atomic<bool> stop_can{false};
  std::atomic<int> can_ready{0};  // 0 pending, 1 streaming, 2 bring-up failed
  std::atomic<std::uint64_t> frames_taken{0}, outputs_taken{0};
  std::atomic<std::uint64_t> capture_errors{0}, lines_dropped{0};
  std::uint64_t frame_allocations = 0, can_allocations = 0, capture_allocations = 0;
  std::uint64_t frames_dropped = 0;
  std::string frame_realtime, can_realtime, can_error;
  hal::ShutDownResult can_shut_down;  // the CAN side's safe end (written by the CAN thread before it ends)
  StageCounter can_wakeup{"can_wakeup", 0, {}, 0};
  std::int64_t lockstep_start_ns = 0;
  // The live view's copies (allocated only with the view on).
  std::unique_ptr<TripleBuffer<LiveStats>> live_stats;
  std::unique_ptr<TripleBuffer<CanCounters>> live_can;
};

// printf into a fixed buffer, clipped at its end (no heap).
struct LineBuffer {
  char* text;
  std::size_t capacity;
  std::size_t size = 0;
  __attribute__((format(printf, 2, 3))) void add(const char* format, ...) noexcept {
    if (size + 1 >= capacity) return;
    va_list args;
    va_start(args, format);
    const int n = std::vsnprintf(text + size, capacity - size, format, args);
    va_end(args);
    if (n > 0) size = std::min(capacity - 1, size + static_cast<std::size_t>(n));
  }
};

// One per-frame JSON line (no newline) into `text`; returns its length.
std::size_t format_frame_line(char* text, std::size_t capacity, const FrameLine& l) noexcept {
  LineBuffer b{text, capacity};
  b.add(
      "{\"frame\": %llu, \"capture_ns\": %lld, \"markers\": %d, \"detect_capped\": %s, \"base\": \"%s\", "
      "\"sensor\": \"%s\", "
      "\"ik\": \"%s\", \"targets_valid\": %s, \"deadline_missed\": %s, \"ik_position_error_m\": %.6g, "
      "\"stages_us\": {",
      static_cast<unsigned long long>(l.sequence), static_cast<long long>(l.capture_ns), l.markers,
      l.detect_capped ? "true" : "false", tracking::to_string(static_cast<tracking::BaseState>(l.base_state)),
      tracking::to_string(static_cast<tracking::SensorState>(l.sensor_state)),
      l.ik_ran ? kinematics::to_string(static_cast<kinematics::IkStatus>(l.ik_status)) : "none",
      l.targets_valid ? "true" : "false", l.deadline_missed ? "true" : "false", l.ik_position_error_m);
  for (std::size_t s = 0; s < kStageCount; ++s) {
    b.add("%s\"%s\": %.1f", s ? ", " : "", stage_name(static_cast<Stage>(s)),
          static_cast<double>(l.stage_ns[s]) * 1e-3);
  }
  b.add("}, \"q_target\": [");
  for (int i = 0; i < l.dof; ++i) b.add("%s%.5f", i ? ", " : "", l.q_target[static_cast<std::size_t>(i)]);
  b.add("], \"q_shown\": [");
  for (int i = 0; i < l.dof; ++i) b.add("%s%.5f", i ? ", " : "", l.q_shown[static_cast<std::size_t>(i)]);
  // Joint torques: the trajectory's, the follower's or computed (RNEA) from the joint motion; null when none.
  b.add("], \"tau_source\": \"%s\", \"tau\": ", l.dynamics ? to_string(l.tau_source) : "none");
  if (l.dynamics) {
    b.add("[");
    for (int i = 0; i < l.dof; ++i) b.add("%s%.4f", i ? ", " : "", l.tau[static_cast<std::size_t>(i)]);
    b.add("]");
  } else {
    b.add("null");
  }
  b.add(", \"labels_dropped\": %zu, \"mode\": \"%s\", \"switching\": %s, \"replay_t_s\": ", l.labels_dropped,
        l.replay ? "replay" : "interactive", l.switching ? "true" : "false");
  if (l.replay) {
    b.add("%.6f}", l.replay_t_s);
  } else {
    b.add("null}");
  }
  return b.size;
}

constexpr std::size_t kFrameLineBytes = 4096;

std::string with_fps(const std::string& sink, double fps) {
  if (sink.rfind("mp4:", 0) != 0) return sink;
  const std::size_t colon = sink.rfind(':');
  if (colon > 3) {
    const std::string tail = sink.substr(colon + 1);
    if (!tail.empty() && tail.find_first_not_of("0123456789.") == std::string::npos) return sink;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, ":%g", fps);
  return sink + buf;
}

}  // namespace

int run_loop(const RunOptions& options, LoopNumbers* numbers) {
  // ---- Start-up: everything that allocates, reads files or may fail.
  scene::LoadResult loaded = scene::load_scene(options.scene);
  if (!loaded.scene) {
    std::fprintf(stderr, "%s", loaded.errors.c_str());
    return 1;
  }
  scene::Scene scene = *loaded.scene;
  if (!options.camera.empty()) scene.camera.source = options.camera;
  if (!options.trajectory.empty()) scene.trajectory = options.trajectory;
  if (options.clamp) scene.clamp_trajectory = true;
  if (!options.mapping.empty()) scene.trajectory_mapping = options.mapping;
  if (options.follower) scene.follower.enabled = true;
  if (!options.pick_frame.empty()) {
    if (!scene.pen) {
      std::fprintf(stderr, "arkin: --pick-frame: %s has no [pen] table (`arkin pen calibrate` writes it)\n",
                   scene.file.c_str());
      return 1;
    }
    scene.pen->pick_frame = options.pick_frame;
  }
  if (!options.overlays.empty()) {
    if (const std::optional<std::string> error = scene::parse_overlay_list(options.overlays, scene.overlays)) {
      std::fprintf(stderr, "arkin: --overlays: %s\n", error->c_str());
      return 2;
    }
  }
  if (!options.can.empty()) {
    scene.can.enabled = options.can != "off";
    if (scene.can.enabled) scene.can.interface = options.can;
  }
  if (!options.sinks.empty()) scene.outputs.sinks = options.sinks;
  if (!options.summary.empty()) scene.outputs.summary = options.summary;
  if (options.latency_png) scene.outputs.latency_png = *options.latency_png;
  if (!scene.outputs.latency_png.empty() && !telemetry::latency_plot_in_build()) {
    std::fprintf(stderr, "arkin: the latency plot is not in this build (firmware build); %s not written\n",
                 scene.outputs.latency_png.c_str());
    scene.outputs.latency_png.clear();
  }
  if (!options.frames_jsonl.empty()) scene.outputs.frames_jsonl = options.frames_jsonl;
  if (!options.http.empty()) scene.outputs.http = options.http == "off" ? "" : options.http;
  if (!options.http_token.empty()) scene.outputs.http_token = options.http_token;

  scene.robot_package_paths.insert(scene.robot_package_paths.begin(), options.package_paths.begin(),
                                   options.package_paths.end());
  SetupResult setup = build_pipeline(scene, robot_description::host_loaders());
  for (const std::string& w : setup.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (!setup.resources) {
    std::fprintf(stderr, "arkin: %s\n", setup.error.c_str());
    return 1;
  }
  LoopResources& res = *setup.resources;
  const PipelineModel& model = res.model;
  const int width = model.camera.width, height = model.camera.height;
  const double fps = scene.camera.fps > 0 ? scene.camera.fps : 30.0;
  const auto frame_period_ns = static_cast<std::int64_t>(1e9 / fps);

  FrameSource source;
  if (scene.camera.source == "synthetic") {
    if (res.base_family == nullptr || (res.sensor_family != nullptr && res.sensor_family != res.base_family)) {
      std::fprintf(stderr,
                   "arkin: %s: the synthetic camera draws one marker family: give the base and sensor "
                   "markers the same family\n",
                   scene.file.c_str());
      return 1;
    }
    demo::SyntheticCameraConfig sc;
    sc.camera = model.camera;
    sc.family = res.base_family;
    const MarkerSpec& base = model.markers[static_cast<std::size_t>(model.base_marker)];
    sc.base_marker_id = base.code;
    sc.base_marker_side_m = base.side_m;
    if (model.sensor_marker >= 0) {
      const MarkerSpec& sensor = model.markers[static_cast<std::size_t>(model.sensor_marker)];
      sc.sensor_marker_id = sensor.code;
      sc.sensor_marker_side_m = sensor.side_m;
    } else {
      sc.sensor_marker_id = -1;
    }
    sc.reach_m = res.reach_m;
    sc.fps = fps;
    if (model.pen_marker >= 0) {  // the pen's world: the table, marker 0 and the pen touching its three points
      const MarkerSpec& pen = model.markers[static_cast<std::size_t>(model.pen_marker)];
      sc.pen_id = pen.code;
      sc.pen_side_m = pen.side_m;
    }
    source.synthetic = std::make_unique<demo::SyntheticCamera>(sc);
  } else {
    if (!kFilesAsCameras && scene.camera.source.rfind("/dev/video", 0) != 0) {
      std::fprintf(stderr,
                   "arkin: camera source %s: video files and image sequences are not in this build (firmware build "
                   "without OpenCV: synthetic or a V4L2 device /dev/videoN)\n",
                   scene.camera.source.c_str());
      return 1;
    }
    source.opencv = std::make_unique<DeviceCamera>();
    const hal::CameraOpenResult opened = source.opencv->open(scene.camera.source, width, height);
    if (!opened.ok) {
      std::fprintf(stderr, "arkin: %s\n", opened.error.c_str());
      return 1;
    }
    if (opened.width != width || opened.height != height) {
      std::fprintf(stderr,
                   "arkin: %s gives %dx%d frames but the camera model is %dx%d (camera.width/height or the "
                   "calibration)\n",
                   scene.camera.source.c_str(), opened.width, opened.height, width, height);
      return 1;
    }
    source.device = scene.camera.source.rfind("/dev/video", 0) == 0;
  }

  // Every output is proved writable before the first frame (not found out after the run).
  for (const auto& [path, what] : {std::pair{scene.outputs.summary, "the telemetry summary"},
                                   std::pair{scene.outputs.latency_png, "the latency plot"}}) {
    if (path.empty()) continue;
    if (std::string error = prepare_output_file(path, what); !error.empty()) {
      std::fprintf(stderr, "arkin: %s\n", error.c_str());
      return 1;
    }
  }
  std::vector<std::unique_ptr<hal::FrameSink>> sinks;
  for (const std::string& description : scene.outputs.sinks) {
    hal::SinkOpenResult opened = hal::open_sink(with_fps(description, fps), width, height);
    if (!opened.sink) {
      std::fprintf(stderr, "arkin: sink %s: %s\n", description.c_str(), opened.error.c_str());
      return 1;
    }
    sinks.push_back(std::move(opened.sink));
  }
  std::FILE* jsonl = nullptr;
  if (!scene.outputs.frames_jsonl.empty()) {
    if (std::string error = prepare_output_file(scene.outputs.frames_jsonl, "the per-frame telemetry");
        !error.empty()) {
      std::fprintf(stderr, "arkin: %s\n", error.c_str());
      return 1;
    }
    jsonl = std::fopen(scene.outputs.frames_jsonl.c_str(), "w");
    if (jsonl == nullptr) {
      std::fprintf(stderr, "arkin: cannot write %s\n", scene.outputs.frames_jsonl.c_str());
      return 1;
    }
  }

  // The live view: bound before the first frame (a taken port is a start-up error, not found out later).
  std::unique_ptr<hal::LiveView> live;
  if (!scene.outputs.http.empty()) {
    hal::LiveViewConfig lc;
    if (std::string error = hal::parse_http_address(scene.outputs.http, lc.host, lc.port); !error.empty()) {
      std::fprintf(stderr, "arkin: %s\n", error.c_str());
      return 1;
    }
    lc.fps = scene.outputs.http_fps;
    lc.quality = scene.outputs.http_quality;
    lc.max_clients = scene.outputs.http_max_clients;
    lc.token = scene.outputs.http_token;
    lc.control = options.http_control;
    lc.width = width;
    lc.height = height;
    lc.start_mode = model.start_mode == scene::Mode::kReplay ? hal::kLiveModeReplay : hal::kLiveModeInteractive;
    lc.interactive_available = mode_available(model, scene::Mode::kInteractive);
    lc.replay_available = mode_available(model, scene::Mode::kReplay);
    lc.info_json = "{\"scene\": " + telemetry::Section::quote(scene.file) +
                   ", \"mode\": " + telemetry::Section::quote(scene::to_string(model.start_mode)) +
                   ", \"pace\": " + telemetry::Section::quote(options.lockstep ? "lockstep" : "realtime") + "}";
    std::string error;
    live = hal::LiveView::start(lc, error);
    if (!live) {
      std::fprintf(stderr, "arkin: %s\n", error.c_str());
      return 1;
    }
    std::printf("arkin: live view at %s%s\n", live->url().c_str(),
                lc.token.empty() ? "" : " (open it with ?token=<the token>)");
    std::fflush(stdout);
  }

  std::unique_ptr<CanLink> can;
  if (scene.can.enabled) {
    CanLinkConfig cc;
    cc.interface = scene.can.interface;
    cc.drives = scene.can.drives;
    cc.timing = scene.can.timing;
    cc.node_ids = scene.can.nodes;
    if (cc.node_ids.empty()) {
      for (int i = 0; i < res.robot.dof; ++i) cc.node_ids.push_back(i + 1);
    }
    cc.period_ns = scene.can.period_ns;
    cc.joint_limits = res.joint_limits;
    cc.frame_period_ns = frame_period_ns;
    cc.lockstep = options.lockstep;
    std::string error;
    can = CanLink::open(cc, error);
    if (!can) {
      std::fprintf(stderr, "arkin: %s: %s\n", scene.file.c_str(), error.c_str());
      return 1;
    }
    restrict_to_bus_limits(res, can->bus_config());
    if (options.lockstep && !can->loopback() && hal::needs_drive_file(scene.can.interface)) {
      std::fprintf(stderr,
                   "arkin: --lockstep runs on simulated time: it needs can.interface = \"loopback\", a vcan "
                   "interface with `arkin-arm --lockstep` on it, or --can off\n");
      return 1;
    }
  }

  std::unique_ptr<PipelineWorkspace> ws = make_workspace(model);
  Shared shared;
  if (live) {
    shared.live_stats = std::make_unique<TripleBuffer<LiveStats>>();
    shared.live_can = std::make_unique<TripleBuffer<CanCounters>>();
  }
  const bool want_lines = jsonl != nullptr || live != nullptr;
  const std::int64_t run_started_ns = monotonic_ns();
  g_stop_signal.store(false);
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  // Worker threads inherit a mask without SIGINT/SIGTERM: the main thread takes them.
  sigset_t stop_signals, previous_mask;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, &previous_mask);

  std::printf("arkin: %s, %s, %s %dx%d @ %g fps, %s, CAN %s%s\n", scene.file.c_str(),
              scene::to_string(model.start_mode), scene.camera.source.c_str(), width, height, fps,
              res.robot.name.c_str(), can ? scene.can.interface.c_str() : "off", options.lockstep ? ", lockstep" : "");
  std::fflush(stdout);

  // Realtime runs keep the CPUs out of deep idle states for the whole run (released at return): the frame and
  // CAN threads sleep most of each period, and waking a halted CPU is the largest part of their jitter.
  std::optional<hal::CpuWakeupLatencyHold> wakeup_hold;
  if (!options.lockstep && options.frame_realtime.priority > 0) wakeup_hold.emplace(0);

  // ---- CAN: bring-up, then the cycle thread (real time) or inline cycles (lockstep).
  std::thread can_thread;
  if (can && options.lockstep) {
    std::int64_t end_ns = 0;
    std::string error;
    if (!can->bring_up(1'000'000'000, end_ns, error)) {
      std::fprintf(stderr, "arkin: %s\n", error.c_str());
      return 1;
    }
    shared.lockstep_start_ns = end_ns;
  } else if (can) {
    can_thread = std::thread([&] {
      shared.can_realtime = hal::make_thread_realtime(options.can_realtime).message;
      std::int64_t end_ns = 0;
      if (!can->bring_up(-1, end_ns, shared.can_error)) {
        shared.can_ready.store(2);
        return;
      }
      shared.can_ready.store(1);
      heap_guard::arm();
      std::uint64_t can_cycles = 0;
      hal::PeriodicTimer timer(can->period_ns());
      timer.start(monotonic_ns() + can->period_ns());
      while (!can->stopped()) {
        const std::int64_t deadline = timer.deadline_ns();
        const std::int64_t now = timer.wait();
        shared.can_wakeup.record(now - deadline);
        can->cycle(now, shared.stop_can.load(std::memory_order_relaxed));
        if (shared.live_can && ++can_cycles % 25 == 0) {  // the live view's copy, 10 per second at 4 ms
          fill_can_counters(*can, shared.can_wakeup, shared.live_can->write_slot());
          shared.live_can->publish();
        }
      }
      shared.can_allocations = heap_guard::thread_allocations();
      heap_guard::disarm();
      shared.can_shut_down = can->shut_down(-1);
    });
    while (shared.can_ready.load() == 0) sleep_ns(1'000'000);
    if (shared.can_ready.load() == 2) {
      can_thread.join();
      std::fprintf(stderr, "arkin: %s\n", shared.can_error.c_str());
      return 1;
    }
  }
  if (can) {
    for (const std::string& w : can->bring_up_result().warnings)
      std::fprintf(stderr, "arkin: CAN: warning: %s\n", w.c_str());
  }
  if (options.lockstep) shared.lockstep_start_ns = std::max<std::int64_t>(shared.lockstep_start_ns, 1'000'000'000);

  // ---- Capture.
  std::thread capture_thread([&] {
    const bool count_heap = source.synthetic != nullptr;  // OpenCV allocates on its own thread: not realtime
    if (count_heap) heap_guard::arm();
    hal::PeriodicTimer timer(frame_period_ns);
    timer.start(monotonic_ns() + frame_period_ns);
    const std::atomic<bool>* paused = live ? &live->pause_flag() : nullptr;
    for (std::uint64_t sequence = 1; !shared.stop.load(std::memory_order_relaxed); ++sequence) {
      if (paused != nullptr && paused->load(std::memory_order_relaxed)) {  // the live view's pause: no new frames
        while (paused->load(std::memory_order_relaxed) && !shared.stop.load(std::memory_order_relaxed)) {
          sleep_ns(20'000'000);
        }
        timer.start(monotonic_ns() + frame_period_ns);
      }
      std::int64_t now = 0;
      if (options.lockstep) {
        while (shared.frames_taken.load(std::memory_order_acquire) + 1 < sequence &&
               !shared.stop.load(std::memory_order_relaxed)) {
          sleep_ns(100'000);
        }
        now = shared.lockstep_start_ns + static_cast<std::int64_t>(sequence - 1) * frame_period_ns;
      } else if (!source.device) {
        now = timer.wait();
      }
      hal::CameraFrame& frame = shared.frames->write_slot();
      const Status s = source.read(sequence, frame);
      if (!s) {
        if (s.code() == StatusCode::kNotFound) break;  // end of the file / sequence
        shared.capture_errors.fetch_add(1);
        --sequence;
        if (shared.capture_errors.load() > 100) break;
        continue;
      }
      frame.sequence = sequence;
      frame.capture_ns = now != 0 ? now : monotonic_ns();
      shared.frames->publish();
    }
    shared.source_ended.store(true);
    if (count_heap) {
      shared.capture_allocations = heap_guard::thread_allocations();
      heap_guard::disarm();
    }
  });

  // ---- Frames.
  std::thread frame_thread([&] {
    shared.frame_realtime = hal::make_thread_realtime(options.frame_realtime).message;
    heap_guard::arm();
    std::uint64_t last_sequence = 0, processed = 0;
    JointTargets no_can_targets;
    CanSnapshot snapshot;
    const std::atomic<std::uint64_t>* repick_requests = live ? &live->repick_requests() : nullptr;
    std::uint64_t repicks_taken = 0;
    const std::atomic<int>* mode_request = live ? &live->mode_request() : nullptr;
    while (!shared.stop.load(std::memory_order_relaxed)) {
      if (!shared.frames->acquire()) {
        if (shared.source_ended.load()) break;
        sleep_ns(200'000);
        continue;
      }
      const hal::CameraFrame& frame = shared.frames->read_slot();
      shared.frames_taken.store(frame.sequence, std::memory_order_release);
      if (frame.sequence <= last_sequence) continue;
      shared.frames_dropped += frame.sequence - last_sequence - 1;
      last_sequence = frame.sequence;
      if (can && can->snapshots().acquire()) snapshot = can->snapshots().read_slot();
      OutputFrame& out = shared.outputs->write_slot();
      (void)out.image.reshape(width, height);
      JointTargets* targets = can ? &can->targets().write_slot() : &no_can_targets;
      FrameInput input;
      input.gray = frame.gray.view();
      input.colour = frame.rgb.view();
      input.capture_ns = frame.capture_ns;
      input.sequence = frame.sequence;
      input.can = can ? &snapshot : nullptr;
      input.measured_timings = !options.lockstep;
      if (repick_requests != nullptr) {  // the live view's re-pick control (a lock-free counter)
        const std::uint64_t asked = repick_requests->load(std::memory_order_relaxed);
        input.restart_pick = asked != repicks_taken;
        repicks_taken = asked;
      }
      if (mode_request != nullptr) {  // the live view's mode control (a lock-free atomic, read once per frame)
        input.mode = mode_request->load(std::memory_order_relaxed) == hal::kLiveModeReplay ? scene::Mode::kReplay
                                                                                           : scene::Mode::kInteractive;
      }
      const FrameReport& r = process_frame(model, *ws, input, out.image.view(), *targets);
      if (can) can->targets().publish();
      out.sequence = frame.sequence;
      if (options.lockstep) {
        // Every frame reaches the sink: wait until it took the previous one.
        while (shared.outputs_taken.load(std::memory_order_acquire) + 1 < out.sequence && processed > 0 &&
               !g_stop_signal.load()) {
          sleep_ns(100'000);
        }
      }
      shared.outputs->publish();
      if (options.lockstep && can) can->advance_to(frame.capture_ns + frame_period_ns - 1, false);

      FrameLine line;
      line.sequence = r.sequence;
      line.capture_ns = r.capture_ns;
      line.stage_ns = r.stage_ns;
      line.base_state = static_cast<std::uint8_t>(r.base_state);
      line.sensor_state = static_cast<std::uint8_t>(r.sensor_state);
      line.ik_status = static_cast<std::uint8_t>(r.ik.status);
      line.ik_ran = r.ik_ran;
      line.targets_valid = r.targets_valid;
      line.deadline_missed = r.deadline_missed;
      line.markers = r.markers_detected;
      line.detect_capped = r.detect_status.code() == StatusCode::kCapacityExceeded;
      line.dof = model.robot->dof;
      line.ik_position_error_m = r.ik_ran ? r.ik.position_error_m : 0.0;
      for (int i = 0; i < model.robot->dof; ++i) {
        line.q_target[static_cast<std::size_t>(i)] = r.q_target[i];
        line.q_shown[static_cast<std::size_t>(i)] = r.q_shown[i];
      }
      line.dynamics = ws->dynamics.valid;
      line.tau_source = ws->dynamics.tau_source;
      for (int i = 0; line.dynamics && i < model.robot->dof; ++i)
        line.tau[static_cast<std::size_t>(i)] = ws->dynamics.tau[i];
      line.labels_dropped = r.labels_dropped;
      line.replay = r.mode == scene::Mode::kReplay;
      line.switching = r.switching;
      line.replay_t_s = r.replay_t_s;
      if (want_lines && !shared.lines->try_push(line)) shared.lines_dropped.fetch_add(1);
      if (shared.live_stats && (processed % 15 == 0 || processed < 2)) {  // the live view's copy, every 15 frames
        LiveStats& ls = shared.live_stats->write_slot();
        ls.pipeline = ws->stats;
        ls.frames_dropped = shared.frames_dropped;
        ls.follower_steps_cut = ws->follower.steps_cut();
        ls.follower_restarts = ws->follower.restarts();
        ls.frame_allocations = heap_guard::thread_allocations();
        shared.live_stats->publish();
        if (options.lockstep && can) {  // lockstep: the CAN cycles ran on this thread
          fill_can_counters(*can, shared.can_wakeup, shared.live_can->write_slot());
          shared.live_can->publish();
        }
      }
      if (r.pen_picked && r.pen_frame.ok()) {
        PenPick pick{r.sequence, {}};
        std::copy_n(r.pen_frame.T_ref_frame.R.data(), 9, pick.T_marker0_frame.begin());
        std::copy_n(r.pen_frame.T_ref_frame.t.data(), 3, pick.T_marker0_frame.begin() + 9);
        (void)shared.pen_picks->try_push(pick);
      }

      LiveStatus& live = shared.live.write_slot();
      live.frames = ws->stats.frames;
      live.deadline_misses = ws->stats.deadline_misses;
      live.dropped = shared.frames_dropped;
      live.base = r.base_state;
      live.sensor = r.sensor_state;
      live.ik = r.mode == scene::Mode::kReplay ? "replay" : r.ik_ran ? kinematics::to_string(r.ik.status) : "holding";
      live.frame_ns = r.stage_ns[kStageFrame];
      shared.live.publish();
      ++processed;
      if (options.frames > 0 && static_cast<std::int64_t>(processed) >= options.frames) break;
    }
    shared.frame_allocations = heap_guard::thread_allocations();
    heap_guard::disarm();
    shared.frames_done.store(true);
  });

  // The summary (summary.json, and the live view's /api/summary while running): `st`, `extra` and `cc` are
  // copies the sink thread owns, or the final counters at the end (`ended`).
  auto make_summary = [&](const PipelineStats& st, const LiveStats& extra, const CanCounters* cc,
                          std::uint64_t allocations, std::int64_t elapsed, bool ended, telemetry::Summary& summary) {
    summary.frames = st.frames;
    summary.deadline_misses = st.deadline_misses;
    summary.allocations_after_freeze = allocations;
    for (const StageCounter& s : st.stages) summary.stages.push_back(&s);
    if (can) {
      summary.stages.push_back(&cc->cycle_work);
      if (!options.lockstep) summary.stages.push_back(&cc->wakeup);
    }
    summary.detection.integer("frames_with_base", static_cast<std::int64_t>(st.base_seen));
    summary.detection.integer("frames_with_sensor", static_cast<std::int64_t>(st.sensor_seen));
    summary.detection.integer("markers_detected", static_cast<std::int64_t>(st.markers_detected));
    summary.detection.integer("frames_capped", static_cast<std::int64_t>(st.detect_capped));
    summary.detection.integer("frames_dropped", static_cast<std::int64_t>(extra.frames_dropped));
    summary.detection.integer("base_lost_frames", static_cast<std::int64_t>(st.base_lost_frames));
    summary.detection.integer("sensor_held_frames", static_cast<std::int64_t>(st.sensor_held_frames));
    summary.detection.integer("jumps_rejected", static_cast<std::int64_t>(st.jumps_rejected));
    summary.ik.integer("solves", static_cast<std::int64_t>(st.ik_solves));
    summary.ik.integer("ok", static_cast<std::int64_t>(st.ik_ok));
    summary.ik.integer("out_of_reach", static_cast<std::int64_t>(st.ik_out_of_reach));
    summary.ik.integer("all_outside_limits", static_cast<std::int64_t>(st.ik_outside_limits));
    summary.ik.integer("invalid_target", static_cast<std::int64_t>(st.ik_invalid));
    summary.ik.integer("not_converged", static_cast<std::int64_t>(st.ik_not_converged));
    summary.ik.integer("singular", static_cast<std::int64_t>(st.ik_singular));
    summary.ik.integer("near_singular", static_cast<std::int64_t>(st.ik_near_singular));
    summary.ik.integer("iterations_max", static_cast<std::int64_t>(st.ik_iterations_max));
    if (model.interference != nullptr) {
      telemetry::Section& in = summary.interference;
      in.integer("collision_frames", static_cast<std::int64_t>(st.collision_frames));
      in.integer("max_colliding_links", st.max_colliding_links);
      in.number("min_clearance_m", st.min_clearance_m);
    }
    if (model.pen_marker >= 0) {
      telemetry::Section& p = summary.pen;
      p.text("frame", model.pen_frame_name);
      p.integer("picked", static_cast<std::int64_t>(st.pen_picks));
      p.integer("refused", static_cast<std::int64_t>(st.pen_refused));
      p.integer("restarted", static_cast<std::int64_t>(st.pen_restarts));
      p.integer("written", static_cast<std::int64_t>(shared.pen_written));
    }
    if (model.follower.enabled) {
      telemetry::Section& f = summary.follower;
      f.number("frequency_hz", model.follower.frequency_hz);
      f.number("damping_ratio", model.follower.damping_ratio);
      f.number("step_ms", static_cast<double>(model.follower.step_ns) * 1e-6);
      f.integer("saturated_frames", static_cast<std::int64_t>(st.follower_saturated_frames));
      f.number("max_joint_error", st.follower_max_error);
      f.integer("steps_cut", static_cast<std::int64_t>(extra.follower_steps_cut));
      f.integer("restarts", static_cast<std::int64_t>(extra.follower_restarts));
    }
    summary.can.text("interface", can ? scene.can.interface : "off");
    if (can) {
      const hal::CanBusConfig& bus = can->bus_config();
      summary.can.integer("nodes", static_cast<std::int64_t>(cc->nodes));
      summary.can.number("period_ms", static_cast<double>(bus.gate.period_ns) * 1e-6);
      summary.can.integer("cycles", static_cast<std::int64_t>(cc->counters.cycles));
      summary.can.integer("sync_sent", static_cast<std::int64_t>(cc->counters.sync_sent));
      summary.can.integer("frames_sent", static_cast<std::int64_t>(cc->counters.frames_sent));
      summary.can.integer("frames_received", static_cast<std::int64_t>(cc->counters.frames_received));
      summary.can.integer("tpdo_lost", static_cast<std::int64_t>(cc->tpdo_lost));
      summary.can.integer("tpdo_late", static_cast<std::int64_t>(cc->counters.tpdo_late));
      summary.can.integer("malformed", static_cast<std::int64_t>(cc->counters.malformed));
      summary.can.integer("send_failures", static_cast<std::int64_t>(cc->counters.send_failures));
      summary.can.integer("gate_clamped", static_cast<std::int64_t>(cc->gate_clamped));
      summary.can.integer("gate_velocity_limited", static_cast<std::int64_t>(cc->gate_velocity_limited));
      summary.can.integer("gate_stale_hold", static_cast<std::int64_t>(cc->gate_stale_hold));
      summary.can.text("safe_stop", hal::to_string(cc->safe_stop));
      // The safe end: 1 when every drive was confirmed out of operation enabled, consumer off, pre-operational.
      summary.can.integer("safe_end_ok", ended && shared.can_shut_down.ok ? 1 : 0);
      summary.can.integer("bring_up_warnings", static_cast<std::int64_t>(can->bring_up_result().warnings.size()));
      summary.can.number("final_tracking_error_rad", cc->tracking_error_rad);
      // Each drive's CiA 402 state and heartbeat (the live view's node table).
      std::string nodes = "[";
      for (std::size_t j = 0; j < cc->nodes; ++j) {
        const CanNodeView& n = cc->node[j];
        nodes +=
            (j ? ", " : "") + std::string("{\"id\": ") + std::to_string(n.id) + ", \"state\": " +
            telemetry::Section::quote(hal::cia402::to_string(static_cast<hal::cia402::DriveState>(n.drive_state))) +
            ", \"heartbeat_lost\": " + (n.heartbeat_lost ? "true" : "false") + "}";
      }
      summary.can.raw("node_states", nodes + "]");
      if (!options.lockstep) {
        summary.can.number("wakeup_p99_us", static_cast<double>(cc->wakeup.elapsed.percentile(0.99)) * 1e-3);
        summary.can.number("wakeup_max_us", static_cast<double>(cc->wakeup.elapsed.max()) * 1e-3);
      }
    }
    summary.config.text("scene", scene.file);
    // The mode the run started in; the switches taken (the live view's mode control), the frames on their ramps,
    // and the mode in force (at the end, in summary.json).
    summary.config.text("mode", scene::to_string(model.start_mode));
    summary.config.integer("mode_switches", static_cast<std::int64_t>(st.mode_switches));
    summary.config.integer("mode_ramp_frames", static_cast<std::int64_t>(st.mode_ramp_frames));
    summary.config.integer("replay_returns", static_cast<std::int64_t>(st.replay_returns));
    summary.config.text("mode_in_force", scene::to_string(st.mode));
    summary.config.text("camera", scene.camera.source);
    summary.config.integer("width", width);
    summary.config.integer("height", height);
    summary.config.number("fps", fps);
    summary.config.text("robot", res.robot.name);
    summary.config.text("pace", options.lockstep ? "lockstep" : "realtime");
    summary.config.number("elapsed_s", static_cast<double>(elapsed) * 1e-9);
    summary.config.text("frame_thread", shared.frame_realtime);
    if (!shared.can_realtime.empty()) summary.config.text("can_thread", shared.can_realtime);
    if (wakeup_hold) summary.config.text("cpu_wakeup_latency", wakeup_hold->message());
    summary.config.integer("frames_jsonl_dropped", static_cast<std::int64_t>(shared.lines_dropped.load()));
  };

  // ---- Sink.
  std::vector<std::uint64_t> sink_failures(sinks.size(), 0);
  std::uint64_t frames_to_sinks = 0;
  // The pen's live picks into the scene file, as `arkin pen pick-frame` writes them (relative to marker 0).
  auto write_pen_picks = [&] {
    PenPick pick;
    while (shared.pen_picks->try_pop(pick)) {
      scene::CommunicationFrame frame;
      frame.name = model.pen_frame_name;
      frame.marker_id = model.markers[static_cast<std::size_t>(model.base_marker)].id;
      std::copy_n(pick.T_marker0_frame.begin(), 9, frame.T_marker_frame.R.data());
      std::copy_n(pick.T_marker0_frame.begin() + 9, 3, frame.T_marker_frame.t.data());
      if (const std::string e = scene::write_frame(scene.file, frame); !e.empty()) {
        if (shared.pen_write_failures++ == 0) std::fprintf(stderr, "arkin: pen: %s\n", e.c_str());
        continue;
      }
      ++shared.pen_written;
      const Eigen::Vector3d& t = frame.T_marker_frame.t;
      std::fprintf(stderr,
                   "arkin: pen: frame %llu: picked [[frames]] \"%s\" at (%.4f, %.4f, %.4f) m in marker %d, "
                   "wrote %s\n",
                   static_cast<unsigned long long>(pick.sequence), frame.name.c_str(), t.x(), t.y(), t.z(),
                   frame.marker_id, scene.file.c_str());
    }
  };
  // The live view's copies of the counters, owned by the sink thread (allocated here, before the threads run).
  auto live_copy = live ? std::make_unique<LiveStats>() : nullptr;
  auto live_can_copy = live ? std::make_unique<CanCounters>() : nullptr;
  std::int64_t next_live_summary = 0;
  bool live_can_seen = false;
  auto drain_lines = [&] {
    FrameLine line;
    char text[kFrameLineBytes];
    while (want_lines && shared.lines->try_pop(line)) {
      const std::size_t n = format_frame_line(text, sizeof text, line);
      if (jsonl != nullptr) {
        std::fwrite(text, 1, n, jsonl);
        std::fputc('\n', jsonl);
      }
      if (live) live->push_line(std::string_view(text, n), line.sequence);
    }
  };
  // Twice a second: the summary as it stands, for /api/summary (the sink thread allocates; it is not realtime).
  auto publish_live_summary = [&] {
    const std::int64_t now = monotonic_ns();
    if (!live || now < next_live_summary) return;
    next_live_summary = now + 500'000'000;
    bool fresh = shared.live_stats->acquire();
    if (shared.live_can->acquire()) {
      fresh = true;
      live_can_seen = true;
    }
    if (!fresh || (can && !live_can_seen)) return;  // the CAN side's first copy not there yet
    *live_copy = shared.live_stats->read_slot();
    *live_can_copy = shared.live_can->read_slot();
    telemetry::Summary summary;
    make_summary(live_copy->pipeline, *live_copy, live_can_copy.get(), live_copy->frame_allocations,
                 now - run_started_ns, false, summary);
    live->set_summary(telemetry::to_json(summary), false);
  };
  std::thread sink_thread([&] {
    for (;;) {
      const bool done = shared.frames_done.load();
      if (shared.outputs->acquire()) {
        const OutputFrame& out = shared.outputs->read_slot();
        ++frames_to_sinks;
        for (std::size_t i = 0; i < sinks.size(); ++i) {
          if (const Status s = sinks[i]->write(out.image.view(), out.sequence); !s) {
            // The first failure of a sink is said; the count comes at the end (a full disk must not flood).
            if (sink_failures[i]++ == 0) {
              std::fprintf(stderr, "arkin: sink %s: %s\n", sinks[i]->describe().c_str(), s.message());
            }
          }
        }
        shared.outputs_taken.store(out.sequence, std::memory_order_release);
        // The slot stays this thread's until the next acquire(): encoded after the hand-off, the lockstep frame
        // thread does not wait for the JPEG.
        if (live) live->offer_frame(out.image.view(), out.sequence, monotonic_ns());
      } else if (done) {
        break;
      } else {
        sleep_ns(500'000);
      }
      drain_lines();
      publish_live_summary();
      write_pen_picks();
    }
    write_pen_picks();
    drain_lines();
    for (auto& sink : sinks) sink->close();
  });

  pthread_sigmask(SIG_SETMASK, &previous_mask, nullptr);

  // ---- Main: live status, end conditions.
  const std::int64_t started = monotonic_ns();
  const bool tty = isatty(STDOUT_FILENO) != 0 && !options.quiet;
  std::int64_t next_status = started + 500'000'000;
  bool signalled = false;
  while (!shared.frames_done.load()) {
    sleep_ns(20'000'000);
    const std::int64_t now = monotonic_ns();
    if (g_stop_signal.load()) {
      signalled = true;
      shared.stop.store(true);
    }
    if (options.seconds > 0 && now - started > static_cast<std::int64_t>(options.seconds * 1e9)) {
      shared.stop.store(true);
    }
    if (tty && now >= next_status) {
      next_status = now + 500'000'000;
      shared.live.acquire();
      const LiveStatus& s = shared.live.read_slot();
      std::printf("\rframe %6llu  base %-10s sensor %-14s IK %-18s frame %5.2f ms  misses %llu  dropped %llu   ",
                  static_cast<unsigned long long>(s.frames), tracking::to_string(s.base), tracking::to_string(s.sensor),
                  s.ik, static_cast<double>(s.frame_ns) * 1e-6, static_cast<unsigned long long>(s.deadline_misses),
                  static_cast<unsigned long long>(s.dropped));
      std::fflush(stdout);
    }
  }
  if (tty) std::printf("\n");
  shared.stop.store(true);
  frame_thread.join();
  capture_thread.join();
  // The arm: quick stop (decelerate to rest, drives in quick stop), then the CAN side ends.
  if (can && options.lockstep) {
    for (int k = 0; k < 2000 && !can->stopped(); ++k) {
      can->advance_to(can->next_cycle_ns(), true);
    }
    shared.can_shut_down = can->shut_down(can->next_cycle_ns());
  } else if (can) {
    shared.stop_can.store(true);
    can_thread.join();
  }
  if (can) {
    // The safe end: every drive out of operation enabled, its heartbeat consumer off, NMT pre-operational.
    std::printf("arkin: CAN safe end: %zu drive(s) disabled and pre-operational%s\n", shared.can_shut_down.log.size(),
                shared.can_shut_down.ok ? "" : ", NOT ALL CONFIRMED:");
    if (!shared.can_shut_down.ok) {
      for (const std::string& line : shared.can_shut_down.log) std::printf("  %s\n", line.c_str());
    }
  }
  sink_thread.join();
  if (jsonl != nullptr) std::fclose(jsonl);
  const std::int64_t elapsed = monotonic_ns() - started;

  // ---- Telemetry.
  const PipelineStats& st = ws->stats;
  LiveStats final_extra;
  final_extra.frames_dropped = shared.frames_dropped;
  final_extra.follower_steps_cut = ws->follower.steps_cut();
  final_extra.follower_restarts = ws->follower.restarts();
  auto final_can = std::make_unique<CanCounters>();
  if (can) fill_can_counters(*can, shared.can_wakeup, *final_can);
  telemetry::Summary summary;
  make_summary(st, final_extra, final_can.get(),
               shared.frame_allocations + shared.can_allocations + shared.capture_allocations, elapsed, true, summary);
  if (live) {
    live->set_summary(telemetry::to_json(summary), true);
    if (options.http_linger_s > 0 && !g_stop_signal.load()) {
      std::printf("arkin: the run ended; the live view stays at %s for %g s (Ctrl-C ends it)\n", live->url().c_str(),
                  options.http_linger_s);
      std::fflush(stdout);
      const std::int64_t until = monotonic_ns() + static_cast<std::int64_t>(options.http_linger_s * 1e9);
      while (monotonic_ns() < until && !g_stop_signal.load()) sleep_ns(20'000'000);
    }
    std::printf("live view: %llu frames encoded, %llu clients refused\n",
                static_cast<unsigned long long>(live->frames_encoded()),
                static_cast<unsigned long long>(live->refusals()));
    live->stop();
  }

  if (numbers != nullptr) {  // for `arkin bench latency`
    for (const StageCounter* s : summary.stages) {
      numbers->stages.push_back({s->name, s->elapsed.percentile(0.5), s->elapsed.percentile(0.99),
                                 s->elapsed.percentile(0.999), s->elapsed.max(), s->elapsed.count(), s->overruns});
    }
    numbers->frames = st.frames;
    numbers->deadline_misses = st.deadline_misses;
    numbers->frames_dropped = shared.frames_dropped;
    numbers->allocations_after_freeze = summary.allocations_after_freeze;
    numbers->fps = fps;
    numbers->width = width;
    numbers->height = height;
    numbers->can_period_ns = can ? can->period_ns() : 0;
  }

  int status = 0;
  std::string error;
  bool summary_written = false, plot_written = false;
  if (!scene.outputs.summary.empty()) {
    summary_written = telemetry::write_summary(scene.outputs.summary, summary, error);
    if (!summary_written) {
      std::fprintf(stderr, "arkin: %s\n", error.c_str());
      status = 1;
    }
  }
  if (!scene.outputs.latency_png.empty()) {
    std::vector<const StageCounter*> plotted(summary.stages.begin(), summary.stages.end());
    plot_written = telemetry::write_latency_plot(scene.outputs.latency_png, plotted, error);
    if (!plot_written) {
      std::fprintf(stderr, "arkin: %s\n", error.c_str());
      status = 1;
    }
  }

  // What the OS granted the realtime threads (SCHED_FIFO, mlockall, affinity), once.
  std::printf("frame thread %s%s%s%s%s\n", shared.frame_realtime.c_str(),
              shared.can_realtime.empty() ? "" : "; CAN thread ", shared.can_realtime.c_str(), wakeup_hold ? "; " : "",
              wakeup_hold ? wakeup_hold->message().c_str() : "");
  const StageCounter& whole = st.stages[kStageFrame];
  std::printf(
      "%llu frames in %.1f s%s: frame p50 %.2f ms, p99 %.2f ms, p99.9 %.2f ms, max %.2f ms; "
      "deadline misses %llu; dropped %llu; allocations after start-up %llu\n",
      static_cast<unsigned long long>(st.frames), static_cast<double>(elapsed) * 1e-9,
      signalled ? " (stopped by signal)" : "", static_cast<double>(whole.elapsed.percentile(0.5)) * 1e-6,
      static_cast<double>(whole.elapsed.percentile(0.99)) * 1e-6,
      static_cast<double>(whole.elapsed.percentile(0.999)) * 1e-6, static_cast<double>(whole.elapsed.max()) * 1e-6,
      static_cast<unsigned long long>(st.deadline_misses), static_cast<unsigned long long>(shared.frames_dropped),
      static_cast<unsigned long long>(summary.allocations_after_freeze));
  std::printf(
      "IK: %llu solves, %llu ok, %llu out of reach, %llu singular, %llu near singular; base lost %llu frames, sensor "
      "held %llu "
      "frames, %llu jumps rejected\n",
      static_cast<unsigned long long>(st.ik_solves), static_cast<unsigned long long>(st.ik_ok),
      static_cast<unsigned long long>(st.ik_out_of_reach), static_cast<unsigned long long>(st.ik_singular),
      static_cast<unsigned long long>(st.ik_near_singular), static_cast<unsigned long long>(st.base_lost_frames),
      static_cast<unsigned long long>(st.sensor_held_frames), static_cast<unsigned long long>(st.jumps_rejected));
  if (can) {
    const hal::MasterWorkspace& m = can->master();
    std::printf("CAN %s: %llu cycles, %llu TPDOs late, %llu lost, safe stop: %s\n", scene.can.interface.c_str(),
                static_cast<unsigned long long>(m.counters.cycles),
                static_cast<unsigned long long>(m.counters.tpdo_late),
                static_cast<unsigned long long>(hal::tpdo_lost(can->bus_config(), m)), hal::to_string(m.safe_stop));
  }
  for (std::size_t i = 0; i < sinks.size(); ++i) {
    std::printf("wrote %s (%llu frames)\n", sinks[i]->describe().c_str(),
                static_cast<unsigned long long>(sinks[i]->frames_written()));
    if (sink_failures[i] > 0) {
      std::fprintf(stderr, "arkin: sink %s: %llu frames not written\n", sinks[i]->describe().c_str(),
                   static_cast<unsigned long long>(sink_failures[i]));
      status = 1;
    }
  }
  // The sink thread takes the newest frame: in realtime a slow sink (an encoder) skips frames so that the loop
  // keeps its deadline. Said, with the way to keep them all.
  if (!sinks.empty() && frames_to_sinks < st.frames) {
    std::printf(
        "sinks: %llu of %llu frames reached the sinks, %llu skipped to keep the frame deadline (--lockstep "
        "keeps every frame)\n",
        static_cast<unsigned long long>(frames_to_sinks), static_cast<unsigned long long>(st.frames),
        static_cast<unsigned long long>(st.frames - frames_to_sinks));
  }
  if (!scene.outputs.summary.empty() && summary_written) std::printf("wrote %s\n", scene.outputs.summary.c_str());
  if (!scene.outputs.latency_png.empty() && plot_written) std::printf("wrote %s\n", scene.outputs.latency_png.c_str());
  if (status != 0) return status;
  if (can && can->master().safe_stop != hal::SafeStopReason::kNone &&
      can->master().safe_stop != hal::SafeStopReason::kOperatorStop) {
    return 3;
  }
  return summary.allocations_after_freeze == 0 ? 0 : 4;
}

}  // namespace arkin::loop
