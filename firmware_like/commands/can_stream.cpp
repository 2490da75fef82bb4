// `arkin can-stream --can IF --nodes 1-6 (--trajectory traj.csv | --hold)`: bring CiA 402 drives up over
// CANopen and stream joint targets at a fixed SYNC period from a realtime thread, through the command gate;
// then report frames, SYNC period statistics, lost TPDOs, ENOBUFS and the final tracking error.
// `--can loopback` runs against an in-process virtual arm (no SocketCAN needed).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "base/heap_guard.hpp"
#include "firmware_like/command_registry.hpp"
#include "hal/can/loopback_bus.hpp"
#include "hal/can/socketcan_transport.hpp"
#include "hal/stream/stream_session.hpp"
#include "hal/virtual_arm/node_list.hpp"
#include "hal/virtual_arm/virtual_arm.hpp"

namespace arkin_can_stream_command {  // named: `arkin` is a unity build (CMakeLists.txt)

struct Options {
  std::string can;
  std::string nodes = "1-6";
  std::string trajectory;
  bool hold = false;
  long long cycles = 1000;
  long long settle = 100;
  int period_us = 4000;
  std::string report;
  std::string model = "default";
  int priority = 90;
  int cpu = -1;
  int heartbeat_timeout_ms = 250;
  bool verbose = false;
};

int run(const Options& o) {
  using namespace arkin::hal;
  if (o.hold == !o.trajectory.empty()) {
    std::fprintf(stderr, "arkin can-stream: give exactly one of --trajectory FILE or --hold\n");
    return 2;
  }
  std::vector<int> ids;
  if (std::string e = parse_node_list(o.nodes, limits::kMaxNodes, ids); !e.empty()) {
    std::fprintf(stderr, "arkin can-stream: %s\n", e.c_str());
    return 2;
  }
  CanBusConfig config = default_bus_config(ids.front(), ids.size(), std::int64_t{o.period_us} * 1000);
  for (std::size_t j = 0; j < ids.size(); ++j) config.drives[j].node_id = ids[j];
  config.heartbeat_timeout_ns = std::int64_t{o.heartbeat_timeout_ms} * 1'000'000;
  config.drive_master_timeout_ms = static_cast<std::uint16_t>(2 * o.heartbeat_timeout_ms);
  if (std::string e = validate(config); !e.empty()) {
    std::fprintf(stderr, "arkin can-stream: %s\n", e.c_str());
    return 2;
  }
  TargetTrajectory trajectory;
  if (!o.trajectory.empty()) {
    if (std::string e = load_target_csv(o.trajectory, ids.size(), trajectory); !e.empty()) {
      std::fprintf(stderr, "arkin can-stream: %s\n", e.c_str());
      return 2;
    }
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
    if (std::string e = arm_model_by_name(o.model, ids.front(), ids.size(), model); !e.empty()) {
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
  std::printf("arkin can-stream: %zu drives on %s, SYNC every %d us, %s\n", ids.size(), o.can.c_str(), o.period_us,
              o.hold ? "holding position" : ("trajectory " + o.trajectory).c_str());
  std::fflush(stdout);
  const StreamReport r = run_stream(config, *bus, o.hold ? nullptr : &trajectory, options, peer);
  if (o.verbose || !r.brought_up) {
    for (const std::string& line : r.bring_up.log) std::printf("  bring-up: %s\n", line.c_str());
  }
  std::printf("%s", format_report(r).c_str());
  if (r.brought_up) {
    std::printf("allocations after freeze %llu\n", static_cast<unsigned long long>(allocations));
    std::printf("final positions (rad):");
    for (std::size_t j = 0; j < r.joints; ++j) std::printf(" %.5f", r.final_positions[j]);
    std::printf("\n");
  }
  if (!o.report.empty()) {
    if (FILE* f = std::fopen(o.report.c_str(), "w")) {
      const std::string json = report_json(r);
      std::fwrite(json.data(), 1, json.size(), f);
      std::fclose(f);
    } else {
      std::fprintf(stderr, "arkin can-stream: cannot write --report %s\n", o.report.c_str());
    }
  }
  if (!r.brought_up) return 1;
  if (r.safe_stop != SafeStopReason::kNone) return 3;
  return allocations == 0 ? 0 : 4;
}

arkin::cli::Action setup(CLI::App& app) {
  auto o = std::make_shared<Options>();
  app.add_option("--can", o->can, "CAN interface (vcan0, can0) or 'loopback' for an in-process virtual arm")
      ->required();
  app.add_option("--nodes", o->nodes, "drive node ids, e.g. 1-6 or 1,3,5 (one per joint)");
  app.add_option("--trajectory", o->trajectory, "CSV with header t,q1..qn (rad), e.g. from arkin simulate");
  app.add_flag("--hold", o->hold, "hold the present position for --cycles SYNC periods");
  app.add_option("--cycles", o->cycles, "cycles to hold with --hold")->check(CLI::PositiveNumber);
  app.add_option("--settle", o->settle, "cycles to hold the trajectory's last target")->check(CLI::NonNegativeNumber);
  app.add_option("--period-us", o->period_us, "SYNC period in microseconds")->check(CLI::Range(250, 100000));
  app.add_option("--report", o->report, "write the report as JSON to this file");
  app.add_option("--model", o->model, "virtual arm model with --can loopback: default or sluggish");
  app.add_option("--rt-priority", o->priority,
                 "SCHED_FIFO priority of the cycle thread (0: no SCHED_FIFO, no mlockall)")
      ->check(CLI::Range(0, 99));
  app.add_option("--cpu", o->cpu, "pin the cycle thread to this CPU");
  app.add_option("--heartbeat-timeout-ms", o->heartbeat_timeout_ms,
                 "a drive silent this long is lost (quick stop); drives give the master twice as long")
      ->check(CLI::Range(60, 30000));
  app.add_flag("--verbose", o->verbose, "print the bring-up steps");
  return [o] { return run(*o); };
}

const bool registered =
    arkin::cli::register_command({"can-stream", "bring up CiA 402 drives and stream joint targets over CAN", setup});

}  // namespace arkin_can_stream_command
