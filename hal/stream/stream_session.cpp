#include "hal/stream/stream_session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>

namespace arkin::hal {

namespace {

struct Loop {
  const CanBusConfig& config;
  MasterWorkspace& ws;
  CanTransport& bus;
  const TargetTrajectory* trajectory;
  const StreamOptions& options;
  const std::function<void(std::int64_t)>& peer;
  StreamReport& report;
  std::int64_t end_ns = 0;  // the last cycle's time

  void run(std::int64_t start_ns) {
    PeriodicTimer timer(config.gate.period_ns);
    timer.start(start_ns + config.gate.period_ns);
    const std::size_t n = config.nodes;
    JointArray request = ws.gated;
    JointArray first{};
    TrajectoryCursor cursor;
    if (trajectory) sample_trajectory(*trajectory, cursor, trajectory->t_s.front(), first);
    enum class Phase { kLeadIn, kTrajectory, kSettle, kHold } phase = trajectory ? Phase::kLeadIn : Phase::kHold;
    std::int64_t phase_cycles = 0, stop_cycles = 0;
    std::int64_t previous_wake = start_ns, sum_period = 0, periods = 0;
    report.period_min_ns = INT64_MAX;
    const double period_s = static_cast<double>(config.gate.period_ns) * 1e-9;
    if (options.on_freeze) options.on_freeze();
    for (std::int64_t k = 0;; ++k) {
      const std::int64_t now = options.simulated_time ? start_ns + (k + 1) * config.gate.period_ns : timer.wait();
      if (k > 0) {
        const std::int64_t p = now - previous_wake;
        report.period_min_ns = p < report.period_min_ns ? p : report.period_min_ns;
        report.period_max_ns = p > report.period_max_ns ? p : report.period_max_ns;
        sum_period += p;
        ++periods;
      }
      previous_wake = now;
      bool done = false;
      switch (phase) {
        case Phase::kLeadIn: {
          request = first;
          bool there = true;
          for (std::size_t j = 0; j < n; ++j) there = there && std::fabs(ws.gated[j] - first[j]) < 1e-6;
          if (there || phase_cycles >= options.lead_in_max_cycles) {
            phase = Phase::kTrajectory;
            phase_cycles = 0;
          }
          break;
        }
        case Phase::kTrajectory: {
          const double t = trajectory->t_s.front() + static_cast<double>(phase_cycles) * period_s;
          sample_trajectory(*trajectory, cursor, t, request);
          if (t >= trajectory->t_s.back()) {
            phase = Phase::kSettle;
            phase_cycles = 0;
          }
          break;
        }
        case Phase::kSettle: done = phase_cycles >= options.settle_cycles; break;
        case Phase::kHold: done = phase_cycles >= options.hold_cycles; break;
      }
      if (done) break;
      ++phase_cycles;
      if (options.stop_requested != nullptr && options.stop_requested->load(std::memory_order_relaxed)) {
        master_safe_stop(ws, SafeStopReason::kOperatorStop, 0, 0);
      }
      const std::int64_t work_start = options.simulated_time ? 0 : monotonic_now_ns();
      (void)cycle_with_peer(config, ws, bus, request, now, now, peer);
      if (!options.simulated_time) {
        const std::int64_t work = monotonic_now_ns() - work_start;
        if (work > report.cycle_work_max_ns) report.cycle_work_max_ns = work;
      }
      ++report.cycles;
      if (ws.safe_stop != SafeStopReason::kNone && ++stop_cycles > options.stop_cycles) break;
    }
    end_ns = previous_wake;
    if (options.on_unfreeze) options.on_unfreeze();
    report.timer_overruns = timer.overruns();
    report.period_mean_ns = periods > 0 ? static_cast<double>(sum_period) / static_cast<double>(periods) : 0.0;
    if (periods == 0) report.period_min_ns = 0;
  }
};

}  // namespace

CycleResult cycle_with_peer(const CanBusConfig& config, MasterWorkspace& ws, CanTransport& bus,
                            const JointArray& request, std::int64_t request_stamp_ns, std::int64_t now_ns,
                            const std::function<void(std::int64_t)>& peer) noexcept {
  if (peer) peer(now_ns);
  const CycleResult r = run_can_cycle(config, ws, bus, request, request_stamp_ns, now_ns);
  if (peer) peer(now_ns);
  return r;
}

StreamReport run_stream(const CanBusConfig& config, CanTransport& bus, const TargetTrajectory* trajectory,
                        const StreamOptions& options, const std::function<void(std::int64_t)>& peer) {
  StreamReport report;
  report.joints = config.nodes;
  report.bits_per_cycle = cycle_bits_on_wire(config.nodes);
  if (trajectory && trajectory->joints != config.nodes) {
    report.bring_up.error =
        "trajectory has " + std::to_string(trajectory->joints) + " joints, the bus " + std::to_string(config.nodes);
    return report;
  }
  MasterWorkspace ws;
  // Start-up and the safe end wait the same way: simulated time stepping the peer, or real time.
  const auto make_waiter = [&](std::int64_t simulated_now) {
    return make_startup_waiter(options.simulated_time ? simulated_now : -1, peer, bus);
  };
  {
    // One thread from bring-up to the safe end, made realtime first: the drives watch the master heartbeat from
    // bring-up on, and a pause between bring-up and the first cycle (mlockall, a new thread) would starve them.
    Loop loop{config, ws, bus, trajectory, options, peer, report};
    const auto session = [&] {
      std::unique_ptr<StartupWaiter> waiter = make_waiter(1'000'000'000);
      report.bring_up = bring_up(config, ws, bus, *waiter);
      report.brought_up = report.bring_up.ok;
      if (!report.brought_up) return;
      loop.run(options.simulated_time ? waiter->now_ns() : monotonic_now_ns());
      // The TPDOs answering the last SYNCs (a late one is not lost), with the master heartbeat still going, then
      // the safe end: every drive disabled, its heartbeat consumer off, NMT pre-operational.
      waiter = make_waiter(loop.end_ns);
      await_late_tpdos(config, ws, bus, *waiter);
      report.master = ws.counters;
      report.tpdo_lost = tpdo_lost(config, ws);
      report.shut_down = shut_down(config, ws, bus, *waiter);
      report.master.sdo_stale = ws.counters.sdo_stale;  // the safe end's late replies too
    };
    if (options.simulated_time) {
      session();
    } else {
      std::thread cycle([&] {
        report.realtime_message = make_thread_realtime(options.realtime).message;
        session();
      });
      cycle.join();
    }
    if (!report.brought_up) return report;
  }
  report.transport = bus.counters();
  report.bus = bus.bus_status();
  report.safe_stop = ws.safe_stop;
  report.safe_stop_node = ws.safe_stop_node;
  report.safe_stop_code = ws.safe_stop_code;
  report.gate_clamped = ws.gate.clamped;
  report.gate_non_finite = ws.gate.non_finite;
  double worst = 0.0;
  for (std::size_t j = 0; j < config.nodes; ++j) {
    report.final_targets[j] = ws.gated[j];
    report.final_positions[j] = measured_position(config, ws, j);
    worst = std::max(worst, std::fabs(report.final_targets[j] - report.final_positions[j]));
  }
  report.final_tracking_error_rad = worst;
  return report;
}

std::string format_report(const StreamReport& r) {
  char buf[512];
  std::string s;
  if (!r.brought_up) {
    s = "bring-up failed: " + r.bring_up.error + "\n";
    for (const std::string& line : r.bring_up.shut_down.log) s += "safe end: " + line + "\n";
    return s;
  }
  std::snprintf(
      buf, sizeof(buf),
      "cycles %llu  frames sent %llu received %llu  SYNC %llu  RPDO %llu\n"
      "SYNC period min/mean/max %.3f / %.3f / %.3f ms  timer overruns %llu  cycle work max %.1f us\n"
      "lost TPDOs %llu (late %llu)  malformed %llu  unexpected %llu  stale SDO replies %llu  ENOBUFS %llu  EAGAIN %llu "
      " send failures %llu\n"
      "error frames %llu  bus-off %s  error-passive %s  gate clamped %llu non-finite %llu\n"
      "bus load per cycle %u bits: %.1f%% at 1 Mbit/s, %.1f%% at 500 kbit/s\n"
      "final tracking error %.6f rad\n",
      static_cast<unsigned long long>(r.cycles), static_cast<unsigned long long>(r.master.frames_sent),
      static_cast<unsigned long long>(r.master.frames_received), static_cast<unsigned long long>(r.master.sync_sent),
      static_cast<unsigned long long>(r.master.rpdo_sent), static_cast<double>(r.period_min_ns) * 1e-6,
      r.period_mean_ns * 1e-6, static_cast<double>(r.period_max_ns) * 1e-6,
      static_cast<unsigned long long>(r.timer_overruns), static_cast<double>(r.cycle_work_max_ns) * 1e-3,
      static_cast<unsigned long long>(r.tpdo_lost), static_cast<unsigned long long>(r.master.tpdo_late),
      static_cast<unsigned long long>(r.master.malformed), static_cast<unsigned long long>(r.master.unexpected),
      static_cast<unsigned long long>(r.master.sdo_stale), static_cast<unsigned long long>(r.transport.enobufs),
      static_cast<unsigned long long>(r.transport.eagain), static_cast<unsigned long long>(r.transport.send_failures),
      static_cast<unsigned long long>(r.transport.error_frames), r.bus.bus_off ? "yes" : "no",
      r.bus.error_passive ? "yes" : "no", static_cast<unsigned long long>(r.gate_clamped),
      static_cast<unsigned long long>(r.gate_non_finite), r.bits_per_cycle,
      r.period_mean_ns > 0 ? 100.0 * r.bits_per_cycle / (r.period_mean_ns * 1e-9 * 1e6) : 0.0,
      r.period_mean_ns > 0 ? 100.0 * r.bits_per_cycle / (r.period_mean_ns * 1e-9 * 5e5) : 0.0,
      r.final_tracking_error_rad);
  s += buf;
  if (!r.realtime_message.empty()) s += r.realtime_message + "\n";
  if (r.safe_stop == SafeStopReason::kOperatorStop) {
    s += "stopped on request: quick stop, then the safe end\n";
  } else if (r.safe_stop != SafeStopReason::kNone) {
    std::snprintf(buf, sizeof(buf),
                  "SAFE STOP: %s, node %d, code 0x%04X (recover: restart the drive, then run "
                  "can-stream again: NMT reset + CiA 402 bring-up)\n",
                  to_string(r.safe_stop), r.safe_stop_node, r.safe_stop_code);
    s += buf;
  }
  for (const std::string& line : r.shut_down.log) s += "safe end: " + line + "\n";
  if (!r.shut_down.ok) s += "SAFE END INCOMPLETE: a drive could not be confirmed out of operation enabled\n";
  return s;
}

std::string report_json(const StreamReport& r) {
  char buf[1024];
  std::snprintf(
      buf, sizeof(buf),
      "{\"brought_up\": %s, \"cycles\": %llu, \"frames_sent\": %llu, \"frames_received\": %llu, "
      "\"sync_sent\": %llu, \"tpdo_lost\": %llu, \"tpdo_late\": %llu, \"malformed\": %llu, \"unexpected\": %llu, "
      "\"sdo_stale\": %llu, "
      "\"enobufs\": %llu, \"eagain\": %llu, \"send_failures\": %llu, \"error_frames\": %llu, "
      "\"period_min_ns\": %lld, \"period_mean_ns\": %.0f, \"period_max_ns\": %lld, "
      "\"final_tracking_error_rad\": %.9f, \"safe_stop\": \"%s\", \"safe_stop_node\": %d, "
      "\"safe_stop_code\": %u, \"gate_clamped\": %llu, \"bits_per_cycle\": %u, \"final_positions\": [",
      r.brought_up ? "true" : "false", static_cast<unsigned long long>(r.cycles),
      static_cast<unsigned long long>(r.master.frames_sent), static_cast<unsigned long long>(r.master.frames_received),
      static_cast<unsigned long long>(r.master.sync_sent), static_cast<unsigned long long>(r.tpdo_lost),
      static_cast<unsigned long long>(r.master.tpdo_late), static_cast<unsigned long long>(r.master.malformed),
      static_cast<unsigned long long>(r.master.unexpected), static_cast<unsigned long long>(r.master.sdo_stale),
      static_cast<unsigned long long>(r.transport.enobufs), static_cast<unsigned long long>(r.transport.eagain),
      static_cast<unsigned long long>(r.transport.send_failures),
      static_cast<unsigned long long>(r.transport.error_frames), static_cast<long long>(r.period_min_ns),
      r.period_mean_ns, static_cast<long long>(r.period_max_ns), r.final_tracking_error_rad, to_string(r.safe_stop),
      r.safe_stop_node, r.safe_stop_code, static_cast<unsigned long long>(r.gate_clamped), r.bits_per_cycle);
  std::string s = buf;
  for (std::size_t j = 0; j < r.joints; ++j) {
    std::snprintf(buf, sizeof(buf), "%s%.9f", j ? ", " : "", r.final_positions[j]);
    s += buf;
  }
  s += "], \"final_targets\": [";
  for (std::size_t j = 0; j < r.joints; ++j) {
    std::snprintf(buf, sizeof(buf), "%s%.9f", j ? ", " : "", r.final_targets[j]);
    s += buf;
  }
  s += "], \"bring_up_ms\": [";
  for (std::size_t j = 0; j < r.bring_up.timing.size(); ++j) {
    const NodeBringUpTime& t = r.bring_up.timing[j];
    std::snprintf(buf, sizeof(buf), "%s{\"node\": %d, \"configure\": %.3f, \"enable\": %.3f}", j ? ", " : "", t.node,
                  static_cast<double>(t.configure_ns) * 1e-6, static_cast<double>(t.enable_ns) * 1e-6);
    s += buf;
  }
  s += "], \"warnings\": " + std::to_string(r.bring_up.warnings.size());
  s += ", \"shut_down_ok\": " +
       std::string((r.brought_up ? r.shut_down.ok : r.bring_up.shut_down.ok) ? "true" : "false");
  if (!r.brought_up) {
    std::string e;
    for (char c : r.bring_up.error) {
      if (c == '"' || c == '\\') e += '\\';
      e += c;
    }
    s += ", \"error\": \"" + e + "\"";
  }
  return s + "}\n";
}

}  // namespace arkin::hal
