// A master, the virtual arm and a spy on one in-process loopback bus, on simulated time.
#pragma once

#include <memory>
#include <vector>

#include "hal/can/loopback_bus.hpp"
#include "hal/master/bring_up.hpp"
#include "hal/master/can_cycle.hpp"
#include "hal/virtual_arm/virtual_arm.hpp"

namespace arkin::hal::testing {

struct LoopbackRig {
  static constexpr std::int64_t kPeriod = 4'000'000;
  std::unique_ptr<LoopbackBus> bus = std::make_unique<LoopbackBus>(3);
  CanBusConfig config = default_bus_config(1, 6, kPeriod);
  ArmModel model = default_arm_model(1, 6);
  std::unique_ptr<VirtualArm> arm;
  MasterWorkspace ws;
  std::int64_t now = 1'000'000'000;
  bool arm_alive = true;
  std::vector<CanFrame> seen;  // what an independent observer (endpoint 2) saw

  explicit LoopbackRig(const ArmModel* custom = nullptr) {
    if (custom) model = *custom;
    const auto mf = master_filters(config);
    (void)master().set_filters(mf.data(), mf.size());
    restart_arm();
  }
  LoopbackEndpoint& master() { return bus->endpoint(0); }
  LoopbackEndpoint& spy() { return bus->endpoint(2); }
  void restart_arm() {
    CanFrame f;
    while (bus->endpoint(1).receive(f)) {
    }
    arm = std::make_unique<VirtualArm>(model, bus->endpoint(1));
    const auto af = arm->filters(config.master_node_id);
    (void)bus->endpoint(1).set_filters(af.data(), af.size());
    arm_alive = true;
  }
  void step_arm(std::int64_t t) {
    if (arm_alive) arm->step(t);
    observe();
  }
  void observe() {
    CanFrame f;
    while (spy().receive(f)) seen.push_back(f);
  }
  BringUpResult up() {
    SteppedWaiter waiter(now, 1'000'000, [this](std::int64_t t) { step_arm(t); });
    BringUpResult r = bring_up(config, ws, master(), waiter);
    now = waiter.now_ns();
    return r;
  }
  CycleResult cycle(const JointArray& request) {
    now += kPeriod;
    const CycleResult r = run_can_cycle(config, ws, master(), request, now, now);
    step_arm(now);
    return r;
  }
  // Takes in what the master has not read yet (the answers to the last SYNC).
  void drain() {
    CanFrame f;
    while (master().receive(f)) master_handle_frame(config, ws, f, now);
  }
  JointArray measured() const {
    JointArray q{};
    for (std::size_t j = 0; j < config.nodes; ++j) q[j] = measured_position(config, ws, j);
    return q;
  }
};

}  // namespace arkin::hal::testing
