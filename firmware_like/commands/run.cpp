// `arkin run --scene S`: the realtime loop on a scene (firmware_like/loop/loop_runner.hpp).
// `arkin demo`: the same on scenes/demo.toml for one cycle of the scripted hand (24 s of frames).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "firmware_like/command_registry.hpp"
#include "firmware_like/commands/demo_scene.hpp"
#include "firmware_like/commands/number_checks.hpp"
#include "firmware_like/loop/loop_runner.hpp"
#include "firmware_like/scene/scene.hpp"
#include "firmware_like/synthetic/demo_script.hpp"
#include "firmware_like/version.hpp"

namespace arkin_run_command {  // named: `arkin` is a unity build (CMakeLists.txt)

using arkin::loop::RunOptions;

void add_common(CLI::App& app, RunOptions& o) {
  app.add_option("--frames", o.frames, "stop after N frames")->check(arkin::cli::at_least(0));
  app.add_option("--seconds", o.seconds, "stop after this many seconds")->check(arkin::cli::at_least(0));
  app.add_flag("--lockstep", o.lockstep,
               "process every frame in order on simulated time (deterministic; CAN loopback, or vcan with `arkin-arm "
               "--lockstep`); every frame "
               "reaches the sinks (in realtime a slow sink skips frames to keep the deadline)");
  app.add_option("--camera", o.camera, "camera source: synthetic, /dev/videoN, a video file or an image pattern");
  app.add_option("--trajectory", o.trajectory, "replay mode: the trajectory CSV of `arkin simulate`");
  app.add_flag("--clamp", o.clamp, "replay: clamp joint positions outside the model's limits (else refused)");
  app.add_option("--mapping", o.mapping,
                 "replay: read --trajectory (another solver's CSV log) through this mapping file "
                 "(docs/KINEMATICS.md, \"Results from other solvers\")");
  app.add_option("--can", o.can, "CAN interface: loopback (in-process arm), vcan0, can0, or off");
  app.add_option("--sink", o.sinks,
                 "frame sink(s): none, mp4:PATH[:FPS], png:PATTERN[:EVERY], window, fb:/dev/fbN, hash:PATH")
      ->expected(1, 8);
  app.add_option("--summary", o.summary, "telemetry summary JSON");
  app.add_option("--package-path", o.package_paths,
                 "folder searched for a URDF's package:// meshes (repeatable; before [robot] package_paths and "
                 "ROS_PACKAGE_PATH)")
      ->allow_extra_args(false);
  app.add_option("--overlays", o.overlays,
                 std::string("dynamics overlays instead of the scene's [overlays], comma-separated: ") +
                     arkin::scene::kOverlayNames + ", or all / none")
      ->check([](const std::string& list) {
        arkin::scene::Overlays unused;
        return arkin::scene::parse_overlay_list(list, unused).value_or(std::string());
      });
  app.add_option("--pick-frame", o.pick_frame,
                 "pick this communication frame live with the tracked pen (the scene's [pen]); written to the scene");
  app.add_flag("--follower", o.follower,
               "draw the arm as a simulated multibody driven to the IK target (PD + gravity, effort-limited; "
               "[follower] in the scene)");
  app.add_option("--latency-png", o.latency_png, "latency histogram PNG (\"\": none)");
  app.add_option("--frames-jsonl", o.frames_jsonl, "one JSON line per frame");
  app.add_flag("--quiet", o.quiet, "no live status line");
  app.add_option("--http", o.http,
                 "live view: serve the stream, telemetry and a page on HOST:PORT (e.g. 127.0.0.1:8080; :0 any free "
                 "port; off: none) over [outputs] http (docs/LIVE_VIEW.md)");
  app.add_option("--http-token", o.http_token, "live view: the access token (?token=T or Authorization: Bearer T)");
  app.add_flag("--http-control", o.http_control, "live view: allow pause / resume / re-pick (needs --http-token)");
  app.add_option("--http-linger", o.http_linger_s, "live view: keep serving this many seconds after the run ends")
      ->check(arkin::cli::between(0, 86400));
  app.add_option("--rt-priority", o.frame_realtime.priority,
                 "SCHED_FIFO priority of the frame thread (CAN gets +10; 0: no realtime setup)")
      ->check(arkin::cli::between(0, 89));
  // A CPU of this machine, or a usage error before anything starts.
  const double last_cpu = static_cast<double>(std::max(1L, sysconf(_SC_NPROCESSORS_CONF)) - 1);
  app.add_option("--can-cpu", o.can_realtime.cpu, "pin the CAN cycle thread to this CPU")
      ->check(arkin::cli::between(0, last_cpu));
  app.add_option("--frame-cpu", o.frame_realtime.cpu, "pin the frame thread to this CPU")
      ->check(arkin::cli::between(0, last_cpu));
}

void finish(RunOptions& o) {
  if (o.frame_realtime.priority == 0) {
    o.can_realtime.priority = 0;
    o.frame_realtime.lock_memory = o.can_realtime.lock_memory = false;
  } else {
    o.can_realtime.priority = o.frame_realtime.priority + 10;
  }
}

arkin::cli::Action setup_run(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  app.add_option("--scene", o->scene, "scene file (scenes/*.toml, docs/SCENE.md)")->required();
  add_common(app, *o);
  return [o] {
    finish(*o);
    return arkin::loop::run_loop(*o);
  };
}

arkin::cli::Action setup_demo(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  o->scene = arkin::cli::demo_scene_path();
  app.add_option("--scene", o->scene, "scene file")->capture_default_str();
  add_common(app, *o);
  return [o] {
    finish(*o);
    if (o->frames == 0 && o->seconds == 0.0) o->frames = static_cast<std::int64_t>(arkin::demo::kCycleSeconds * 60);
    // The demo writes where it is run (./out/), not next to the shipped scene (read-only when installed).
    // The firmware build (no OpenCV) has no MP4 writer nor latency plot: a PNG every 2 s instead of the video.
    if (o->sinks.empty()) o->sinks = {arkin::kFirmwareBuild ? "png:out/demo_%05d.png:60" : "mp4:out/demo.mp4"};
    if (o->summary.empty()) o->summary = "out/summary.json";
    if (!o->latency_png && !arkin::kFirmwareBuild) o->latency_png = "out/latency.png";
    return arkin::loop::run_loop(*o);
  };
}

const bool registered_run = arkin::cli::register_command({"run", "run the realtime AR loop on a scene", setup_run});
const bool registered_demo = arkin::cli::register_command(
    {"demo", "the realtime loop on the demo scene: synthetic camera, in-process virtual arm", setup_demo});

}  // namespace arkin_run_command
