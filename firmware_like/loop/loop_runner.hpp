// The realtime loop as a program (`arkin run`, `arkin demo`): start-up from a scene, then four threads —
//   capture  camera source -> TripleBuffer<CameraFrame>          (synthetic: paced at the camera's fps)
//   frame    latest frame -> process_frame() -> TripleBuffer<OutputFrame>, joint targets -> CAN
//   CAN      SYNC period (absolute deadlines): interpolate, gate, stream (firmware_like/loop/can_link.hpp)
//   sink     latest rendered frame -> MP4 / PNG / window / framebuffer; per-frame JSON lines
// and the main thread printing a one-line live status. Frame and CAN threads are the realtime ones:
// SCHED_FIFO + mlockall + affinity where permitted, heap guard armed after start-up.
//
// Lockstep (--lockstep): every frame is processed in order on simulated time (frame k at k / fps), the CAN
// cycles run on the same clock, the sink takes every frame: deterministic output, for tests and videos.
//
// SIGINT / SIGTERM: the arm is quick-stopped (the gate decelerates it), outputs are flushed, exit 0.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hal/realtime/realtime_thread.hpp"

namespace arkin::loop {

struct RunOptions {
  std::string scene;
  std::int64_t frames = 0;  // stop after this many frames (0: no limit)
  double seconds = 0.0;     // stop after this long (0: no limit)
  bool lockstep = false;
  std::string camera;                      // overrides camera.source
  std::string trajectory;                  // overrides [replay] trajectory
  bool clamp = false;                      // replay: clamp positions outside the limits (else an error)
  std::string mapping;                     // replay: another solver's log through this mapping (over [replay])
  std::string can;                         // overrides can.interface ("off": no CAN)
  std::vector<std::string> sinks;          // override outputs.sinks
  std::string summary;                     // override outputs.summary
  std::optional<std::string> latency_png;  // override outputs.latency_png; "" writes none
  std::string frames_jsonl;                // override outputs.frames_jsonl
  std::string overlays;                    // replaces [overlays]: scene::parse_overlay_list's form
  bool follower = false;                   // the dynamic follower on ([follower] enabled)
  std::string pick_frame;                  // the pen picks this [[frames]] entry live ([pen] pick_frame)
  std::vector<std::string> package_paths;  // searched for package:// before the scene's [robot] package_paths
  bool quiet = false;                      // no live status line
  std::string http;                        // the live view on HOST:PORT (over [outputs] http; "off": none)
  std::string http_token;                  // over [outputs] http_token
  bool http_control = false;               // pause / resume through the live view (needs a token)
  double http_linger_s = 0.0;              // the live view stays up this long after the run (Ctrl-C ends it)
  hal::RealtimeRequest frame_realtime{80, -1, true};
  hal::RealtimeRequest can_realtime{90, -1, true};
};

// The run's numbers for programs that drive the loop (`arkin bench latency`): the summary's stages (ns).
struct LoopNumbers {
  struct Stage {
    std::string name;
    std::int64_t p50_ns = 0, p99_ns = 0, p999_ns = 0, max_ns = 0;
    std::uint64_t count = 0, overruns = 0;
  };
  std::vector<Stage> stages;  // the frame stages, then can_cycle and can_wakeup (real time with CAN)
  std::uint64_t frames = 0, deadline_misses = 0, frames_dropped = 0, allocations_after_freeze = 0;
  double fps = 0.0;
  int width = 0, height = 0;
  std::int64_t can_period_ns = 0;  // 0: no CAN
};

// Exit status: 0 ok (also after SIGINT/SIGTERM), 1 start-up error, 3 the CAN side stopped on a fault,
// 4 allocations on a realtime thread after start-up. `numbers` (optional) is filled once the loop ran.
int run_loop(const RunOptions& options, LoopNumbers* numbers = nullptr);

}  // namespace arkin::loop
