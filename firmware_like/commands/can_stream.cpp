// `arkin can-stream --can IF --nodes 1-6 (--trajectory traj.csv | --hold)`: bring CiA 402 drives up over
// CANopen and stream joint targets at a fixed SYNC period from a realtime thread, through the command gate;
// then report frames, SYNC period statistics, lost TPDOs, ENOBUFS and the final tracking error.
// `--can loopback` runs against an in-process virtual arm (no SocketCAN needed). `--drives FILE` gives a real
// arm's drives (hal/master/drive_file.hpp); SIGINT / SIGTERM end the stream with a quick stop and the safe end.
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "base/heap_guard.hpp"
#include "firmware_like/command_registry.hpp"
#include "firmware_like/commands/model_option.hpp"
#include "firmware_like/commands/number_checks.hpp"
#include "hal/can/loopback_bus.hpp"
#include "hal/can/socketcan_transport.hpp"
#include "hal/master/drive_file.hpp"
#include "hal/stream/stream_session.hpp"
#include "hal/virtual_arm/bus_arm.hpp"
#include "hal/virtual_arm/node_list.hpp"
#include "hal/virtual_arm/virtual_arm.hpp"
#include "kinematics/trajectory_mapping.hpp"

namespace arkin_can_stream_command {  // named: `arkin` is a unity build (CMakeLists.txt)

std::atomic<bool> g_stop{false};
void on_stop_signal(int /*signal*/) {
  g_stop.store(true);
}

struct Options {
  std::string can;
  std::string drives;
  std::string robot;
  std::vector<std::string> robot_package_paths;  // for a URDF --robot's package:// meshes
  std::string nodes = "1-6";
  std::string trajectory;
  std::string mapping;
  bool hold = false;
  bool clamp = false;
  long long cycles = 1000;
  long long settle = 100;
  int period_us = 4000;
  std::string report;
  std::string model = "default";
  int priority = 90;
  int cpu = -1;
  int heartbeat_timeout_ms = 250;
  int transition_timeout_ms = 0;  // 0: the drives file's, else 1000
  int lost_tpdo_limit = 0;        // 0: the drives file's, else the SYNCs in 100 ms
  bool period_given = false, heartbeat_given = false, nodes_given = false;
  bool verbose = false;
};

// The one trajectory reader, and the joints' limits (the drives' or the robot's, as the gate has them): a row
// outside them is refused, naming line and column, unless --clamp.
std::string read_trajectory(const Options& o, const arkin::hal::CanBusConfig& config, std::size_t joints,
                            arkin::hal::TargetTrajectory& trajectory, std::size_t& clamped) {
  arkin::TrajectoryTable table;
  std::string e = arkin::load_trajectory_table(o.trajectory, table);
  for (std::size_t j = 0; e.empty() && j < joints; ++j) {
    if (table.columns.size() > j + 1 && table.columns[j + 1] == "q" + std::to_string(j + 1)) {
      e = arkin::check_positions(table, j + 1, config.gate.limits[j].q_min, config.gate.limits[j].q_max, o.clamp,
                                 clamped);
    }
  }
  return e.empty() ? arkin::hal::from_table(table, joints, trajectory) : e;
}

// Another solver's log through a mapping (kinematics/trajectory_mapping.hpp): the model's limits first, then the
// drives' (as the gate has them), refused or --clamp'ed.
std::string read_mapped_trajectory(const Options& o, const arkin::kinematics::RobotModel& robot,
                                   const arkin::hal::CanBusConfig& config, std::size_t joints,
                                   arkin::hal::TargetTrajectory& trajectory, std::size_t& clamped) {
  arkin::kinematics::TrajectoryMapping mapping;
  if (std::string e = arkin::kinematics::load_trajectory_mapping(o.mapping, robot, mapping); !e.empty()) return e;
  const arkin::kinematics::Trajectory mapped =
      arkin::kinematics::load_mapped_trajectory(o.trajectory, mapping, robot, o.clamp);
  if (!mapped.errors.empty()) return mapped.errors.front();
  if (static_cast<std::size_t>(robot.dof) != joints) {
    return o.robot + " has " + std::to_string(robot.dof) + " joints, the bus " + std::to_string(joints);
  }
  clamped = mapped.clamped;
  trajectory.joints = joints;
  for (std::size_t r = 0; r < mapped.t.size(); ++r) {
    arkin::hal::JointArray q{};
    for (std::size_t j = 0; j < joints; ++j) {
      q[j] = mapped.q[r][static_cast<int>(j)];
      const double lo = config.gate.limits[j].q_min, hi = config.gate.limits[j].q_max;
      if (q[j] >= lo && q[j] <= hi) continue;
      if (!o.clamp) {
        return o.trajectory + ": row " + std::to_string(r + 1) + ": q" + std::to_string(j + 1) + " = " +
               std::to_string(q[j]) + " rad is outside the drive's limits (--clamp to clamp)";
      }
      q[j] = q[j] < lo ? lo : hi;
      ++clamped;
    }
    trajectory.t_s.push_back(mapped.t[r]);
    trajectory.q.push_back(q);
  }
  return {};
}

int run(const Options& o) {
  using namespace arkin::hal;
  if (o.hold == !o.trajectory.empty()) {
    std::fprintf(stderr, "arkin can-stream: give exactly one of --trajectory FILE or --hold\n");
    return 2;
  }
  // The drives: the arm's own file, or the demo arm's on --nodes (loopback and vcan only).
  DriveSetup setup;
  if (!o.drives.empty()) {
    if (o.nodes_given) {
      std::fprintf(stderr, "arkin can-stream: --nodes comes from --drives %s; give one of them\n", o.drives.c_str());
      return 2;
    }
    if (std::string e = load_drive_file(o.drives, setup); !e.empty()) {
      std::fprintf(stderr, "arkin can-stream: --drives %s\n%s", o.drives.c_str(), e.c_str());
      return 1;
    }
  } else {
    if (needs_drive_file(o.can)) {
      std::fprintf(stderr,
                   "arkin can-stream: %s is a real bus: give the arm's drives with --drives FILE (docs/CAN.md, "
                   "\"Drive configuration\"); the built-in scaling is arkin-arm's demo arm\n",
                   o.can.c_str());
      return 2;
    }
    std::vector<int> ids;
    if (std::string e = parse_node_list(o.nodes, limits::kMaxNodes, ids); !e.empty()) {
      std::fprintf(stderr, "arkin can-stream: %s\n", e.c_str());
      return 2;
    }
    setup = demo_drive_setup(ids, 4'000'000);
  }
  CanBusConfig& config = setup.bus;
  if (o.period_given || o.drives.empty()) config.gate.period_ns = std::int64_t{o.period_us} * 1000;
  if (o.heartbeat_given || o.drives.empty()) {
    config.heartbeat_timeout_ns = std::int64_t{o.heartbeat_timeout_ms} * 1'000'000;
    config.drive_master_timeout_ms = static_cast<std::uint16_t>(2 * o.heartbeat_timeout_ms);
  }
  if (o.transition_timeout_ms > 0) config.transition_timeout_ns = std::int64_t{o.transition_timeout_ms} * 1'000'000;
  if (o.lost_tpdo_limit > 0) config.lost_tpdo_limit = static_cast<std::uint32_t>(o.lost_tpdo_limit);
  std::vector<JointLimits> model_limits;
  std::optional<arkin::kinematics::RobotModel> robot_model;
  if (!o.mapping.empty() && o.robot.empty()) {
    std::fprintf(stderr, "arkin can-stream: --mapping needs --robot (the model whose joints the mapping names)\n");
    return 2;
  }
  if (!o.robot.empty()) {
    const arkin::kinematics::BuiltModel built = arkin::robot_description::load_model(o.robot, o.robot_package_paths);
    if (!built.model) {
      std::fprintf(stderr, "arkin can-stream: --robot %s\n%s\n", o.robot.c_str(), built.error_text().c_str());
      return 1;
    }
    for (int i = 0; i < built.model->dof; ++i) {
      const arkin::kinematics::DofLimits& l = built.model->dof_limits[static_cast<std::size_t>(i)];
      model_limits.push_back(JointLimits{l.lower, l.upper, l.velocity, l.acceleration});
    }
    robot_model = *built.model;
  }
  if (std::string e = finish_drive_setup(setup, o.robot.empty() ? nullptr : &model_limits); !e.empty()) {
    std::fprintf(stderr, "arkin can-stream: %s\n", e.c_str());
    return 1;
  }
  std::vector<int> ids;
  for (std::size_t j = 0; j < config.nodes; ++j) ids.push_back(config.drives[j].node_id);
  // The report is written at the end; a path that cannot be written fails now, before any drive moves.
  TargetTrajectory trajectory;
  if (!o.trajectory.empty()) {
    std::size_t clamped = 0;
    const std::string e = o.mapping.empty()
                              ? read_trajectory(o, config, ids.size(), trajectory, clamped)
                              : read_mapped_trajectory(o, *robot_model, config, ids.size(), trajectory, clamped);
    if (!e.empty()) {
      std::fprintf(stderr, "arkin can-stream: %s\n", e.c_str());
      return 1;
    }
    if (clamped > 0) {
      std::fprintf(stderr, "arkin can-stream: %s: %zu joint positions clamped into the limits (--clamp)\n",
                   o.trajectory.c_str(), clamped);
    }
  }
  std::FILE* report = nullptr;
  if (!o.report.empty() && (report = std::fopen(o.report.c_str(), "w")) == nullptr) {
    std::fprintf(stderr, "arkin can-stream: cannot write --report %s\n", o.report.c_str());
    return 1;
  }

  std::unique_ptr<LoopbackBus> loopback;
  std::unique_ptr<SocketCanTransport> socket;
  std::unique_ptr<VirtualArm> arm;
  CanTransport* bus = nullptr;
  std::function<void(std::int64_t)> peer;
  if (o.can == "loopback") {
    loopback = std::make_unique<LoopbackBus>(2);
    const auto mf = master_filters(config);
    (void)loopback->endpoint(0).set_filters(mf.data(), mf.size());
    ArmModel model;
    if (!o.drives.empty() && o.model == "default") {
      model = arm_model_for(config);  // a virtual arm with the file's scaling and limits
    } else if (std::string e = arm_model_by_name(o.model, ids.front(), ids.size(), model); !e.empty()) {
      const bool robot_file = o.model.size() > 5 && (o.model.compare(o.model.size() - 5, 5, ".toml") == 0 ||
                                                     o.model.compare(o.model.size() - 5, 5, ".urdf") == 0);
      if (robot_file) {
        e = "--model " + o.model +
            ": --model is the in-process virtual arm's behaviour (default or sluggish); a robot model goes in "
            "--robot";
      }
      std::fprintf(stderr, "arkin can-stream: %s\n", e.c_str());
      return 2;
    }
    for (std::size_t j = 0; j < ids.size(); ++j) model.node_ids[j] = ids[j];
    arm = std::make_unique<VirtualArm>(model, loopback->endpoint(1));
    bus = &loopback->endpoint(0);
    peer = [&arm](std::int64_t t) { arm->step(t); };
  } else {
    SocketCanOptions so;
    so.interface_name = o.can;
    so.filters = master_filters(config);
    so.receive_buffer_bytes = 4 << 20;
    std::string error;
    socket = SocketCanTransport::open(so, error);
    if (!socket) {
      std::fprintf(stderr, "arkin can-stream: %s\n", error.c_str());
      return 1;
    }
    bus = socket.get();
  }

  StreamOptions options;
  options.hold_cycles = o.hold ? o.cycles : 0;
  options.settle_cycles = o.settle;
  options.realtime.priority = o.priority;
  options.realtime.lock_memory = o.priority > 0;  // --rt-priority 0: no realtime setup at all
  options.realtime.cpu = o.cpu;
  std::uint64_t allocations = 0;
  options.on_freeze = [] { arkin::heap_guard::arm(); };
  options.on_unfreeze = [&allocations] {
    allocations = arkin::heap_guard::thread_allocations();
    arkin::heap_guard::disarm();
  };
  g_stop.store(false);
  options.stop_requested = &g_stop;
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  std::printf("arkin can-stream: %zu drives on %s, SYNC every %lld us, %s\n", ids.size(), o.can.c_str(),
              static_cast<long long>(config.gate.period_ns / 1000),
              o.hold ? "holding position" : ("trajectory " + o.trajectory).c_str());
  std::fflush(stdout);
  const StreamReport r = run_stream(config, *bus, o.hold ? nullptr : &trajectory, options, peer);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (o.verbose || !r.brought_up) {
    for (const std::string& line : r.bring_up.log) std::printf("  bring-up: %s\n", line.c_str());
  } else {
    for (const std::string& line : r.bring_up.warnings) std::printf("  bring-up: warning: %s\n", line.c_str());
    for (const NodeBringUpTime& t : r.bring_up.timing) {
      std::printf("  bring-up: node %d in %.1f ms\n", t.node, static_cast<double>(t.configure_ns + t.enable_ns) * 1e-6);
    }
  }
  std::printf("%s", format_report(r).c_str());
  if (r.brought_up) {
    std::printf("allocations after freeze %llu\n", static_cast<unsigned long long>(allocations));
    std::printf("final positions (rad):");
    for (std::size_t j = 0; j < r.joints; ++j) std::printf(" %.5f", r.final_positions[j]);
    std::printf("\n");
  }
  if (report != nullptr) {
    const std::string json = report_json(r);
    const bool written = std::fwrite(json.data(), 1, json.size(), report) == json.size();
    if (std::fclose(report) != 0 || !written) {
      std::fprintf(stderr, "arkin can-stream: writing --report %s failed\n", o.report.c_str());
      return 1;
    }
  }
  if (!r.brought_up) return 1;
  if (!r.ok() || !r.shut_down.ok) return 3;
  return allocations == 0 ? 0 : 4;
}

arkin::cli::Action setup(CLI::App& app) {
  auto o = std::make_shared<Options>();
  app.add_option("--can", o->can, "CAN interface (vcan0, can0) or 'loopback' for an in-process virtual arm")
      ->required();
  app.add_option(
      "--drives", o->drives,
      "the arm's drives (node, scaling, limits, EDS, timing per joint; docs/CAN.md): required on a real bus");
  app.add_option("--robot", o->robot,
                 "robot model (.toml or URDF) whose joint limits the drives' limits narrow (default: +-2.9 rad, "
                 "1.5 rad/s, 8 rad/s^2)");
  app.add_option("--package-path", o->robot_package_paths, arkin::cli::kPackagePathHelp)->allow_extra_args(false);
  app.add_option("--nodes", o->nodes, "drive node ids of the demo arm's drives, e.g. 1-6 or 1,3,5 (one per joint)")
      ->each([o](const std::string&) { o->nodes_given = true; });
  app.add_option("--trajectory", o->trajectory, "CSV with header t,q1..qn (rad), e.g. from arkin simulate");
  app.add_flag("--clamp", o->clamp, "clamp trajectory positions outside the joints' limits (else refused)");
  app.add_option("--mapping", o->mapping,
                 "read --trajectory (another solver's CSV log) through this mapping file, with --robot "
                 "(docs/KINEMATICS.md, \"Results from other solvers\")");
  app.add_flag("--hold", o->hold, "hold the present position for --cycles SYNC periods");
  app.add_option("--cycles", o->cycles, "cycles to hold with --hold")->check(arkin::cli::above(0));
  app.add_option("--settle", o->settle, "cycles to hold the trajectory's last target")->check(arkin::cli::at_least(0));
  app.add_option("--period-us", o->period_us, "SYNC period in microseconds (default 4000, or the drives file's)")
      ->check(arkin::cli::between(250, 100000))
      ->each([o](const std::string&) { o->period_given = true; });
  app.add_option("--report", o->report, "write the report as JSON to this file");
  app.add_option("--model", o->model, "virtual arm model with --can loopback: default or sluggish");
  app.add_option("--rt-priority", o->priority,
                 "SCHED_FIFO priority of the cycle thread (0: no SCHED_FIFO, no mlockall)")
      ->check(arkin::cli::between(0, 99));
  app.add_option("--cpu", o->cpu, "pin the cycle thread to this CPU");
  app.add_option("--heartbeat-timeout-ms", o->heartbeat_timeout_ms,
                 "a drive silent this long is lost (quick stop); drives give the master twice as long")
      ->check(arkin::cli::between(60, 30000))
      ->each([o](const std::string&) { o->heartbeat_given = true; });
  app.add_option("--transition-timeout-ms", o->transition_timeout_ms,
                 "how long a drive may take for one CiA 402 transition (default 1000, or the drives file's)")
      ->check(arkin::cli::between(1, 60000));
  app.add_option("--lost-tpdo-limit", o->lost_tpdo_limit,
                 "a drive whose TPDO is missing at this many SYNCs in a row is lost: quick stop (default: the SYNCs in "
                 "100 ms, at least 5)")
      ->check(arkin::cli::between(1, 1000));
  app.add_flag("--verbose", o->verbose, "print the bring-up steps");
  return [o] { return run(*o); };
}

const bool registered =
    arkin::cli::register_command({"can-stream", "bring up CiA 402 drives and stream joint targets over CAN", setup});

}  // namespace arkin_can_stream_command
