// Lockstep across a bus (hal/can/lockstep_barrier.hpp): the barrier and its echo, what each side hands out, the
// probe, a peer that never answers, and a whole stream over the two ports equal to the in-process one.
#include "hal/can/lockstep_barrier.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <memory>
#include <thread>

#include "base/heap_guard.hpp"
#include "hal/can/loopback_bus.hpp"
#include "hal/master/bus_config.hpp"
#include "hal/stream/stream_session.hpp"
#include "hal/virtual_arm/virtual_arm.hpp"

namespace {

using namespace arkin::hal;

const CanFilter kEchoFilter{kLockstepEchoId | kFilterExtendedFlag, 0x1FFFFFFF};

TEST(LockstepBarrier, FramesCarryTheirTimeAndAre29Bit) {
  const CanFrame f = make_lockstep_frame(kLockstepBarrierId, 1'234'567'890'123);
  EXPECT_TRUE(f.flags & CanFrame::kExtended);
  std::int64_t t = 0;
  ASSERT_TRUE(is_lockstep_frame(f, kLockstepBarrierId, t));
  EXPECT_EQ(t, 1'234'567'890'123);
  EXPECT_FALSE(is_lockstep_frame(f, kLockstepEchoId, t));
  CanFrame standard = f;  // the same id without the 29-bit flag is a drive's frame, not a barrier
  standard.flags = 0;
  EXPECT_FALSE(is_lockstep_frame(standard, kLockstepBarrierId, t));
  ASSERT_TRUE(is_lockstep_frame(make_lockstep_frame(kLockstepBarrierId, -1), kLockstepBarrierId, t));
  EXPECT_EQ(t, -1);  // the probe
}

TEST(LockstepBarrier, AFilterTakesEither11Or29BitFrames) {
  LoopbackBus bus(2);
  ASSERT_TRUE(bus.endpoint(1).set_filters(&kEchoFilter, 1));
  CanFrame same_low_bits = make_frame(kLockstepEchoId & 0x7FF, {1});
  ASSERT_TRUE(bus.endpoint(0).send(same_low_bits));
  ASSERT_TRUE(bus.endpoint(0).send(make_lockstep_frame(kLockstepEchoId, 7)));
  CanFrame got;
  ASSERT_TRUE(bus.endpoint(1).receive(got));
  std::int64_t t = 0;
  EXPECT_TRUE(is_lockstep_frame(got, kLockstepEchoId, t));
  EXPECT_FALSE(bus.endpoint(1).receive(got));
  EXPECT_EQ(bus.endpoint(1).filtered(), 1u);

  const CanFilter standard{0x181, 0x7FF};  // an 11-bit filter refuses a 29-bit frame with the same low bits
  ASSERT_TRUE(bus.endpoint(1).set_filters(&standard, 1));
  CanFrame extended = make_frame(0x181, {1});
  extended.flags = CanFrame::kExtended;
  ASSERT_TRUE(bus.endpoint(0).send(extended));
  ASSERT_TRUE(bus.endpoint(0).send(make_frame(0x181, {2})));
  ASSERT_TRUE(bus.endpoint(1).receive(got));
  EXPECT_EQ(got.data[0], 2);
  EXPECT_FALSE(bus.endpoint(1).receive(got));
}

TEST(LockstepBarrier, TheArmSeesTheFramesBeforeEachBarrierOnly) {
  LoopbackBus bus(2);
  LockstepArmPort arm(bus.endpoint(1));
  LoopbackEndpoint& master = bus.endpoint(0);
  ASSERT_TRUE(master.send(make_frame(0x601, {1})));
  ASSERT_TRUE(master.send(make_frame(0x602, {2})));
  ASSERT_TRUE(master.send(make_lockstep_frame(kLockstepBarrierId, 100)));
  ASSERT_TRUE(master.send(make_frame(0x603, {3})));
  ASSERT_TRUE(master.send(make_lockstep_frame(kLockstepBarrierId, 200)));

  CanFrame f;
  EXPECT_FALSE(arm.receive(f));  // nothing before a barrier is known
  std::int64_t t = 0;
  ASSERT_TRUE(arm.next_barrier(t));
  EXPECT_EQ(t, 100);
  ASSERT_TRUE(arm.receive(f));
  EXPECT_EQ(f.id, 0x601u);
  ASSERT_TRUE(arm.receive(f));
  EXPECT_EQ(f.id, 0x602u);
  EXPECT_FALSE(arm.receive(f));      // 0x603 comes after the barrier: the next step's
  ASSERT_TRUE(arm.next_barrier(t));  // still the same barrier until it is echoed
  EXPECT_EQ(t, 100);
  ASSERT_TRUE(arm.echo(100));
  ASSERT_TRUE(arm.next_barrier(t));
  EXPECT_EQ(t, 200);
  ASSERT_TRUE(arm.receive(f));
  EXPECT_EQ(f.id, 0x603u);
  EXPECT_FALSE(arm.receive(f));
  ASSERT_TRUE(arm.echo(200));
  EXPECT_FALSE(arm.next_barrier(t));

  CanFrame echo;
  ASSERT_TRUE(master.receive(echo));
  ASSERT_TRUE(is_lockstep_frame(echo, kLockstepEchoId, t));
  EXPECT_EQ(t, 100);
}

// A peer on its own thread: steps the arm at every barrier, echoes the probe without a step.
struct LockstepPeer {
  LockstepArmPort port;
  VirtualArm arm;
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> steps{0}, probes{0};
  std::thread thread;
  explicit LockstepPeer(CanTransport& bus) : port(bus), arm(default_arm_model(1, 6), port) {
    thread = std::thread([this] {
      while (!done.load()) {
        std::int64_t t = 0;
        if (!port.next_barrier(t)) {
          std::this_thread::yield();
          continue;
        }
        if (t >= 0) {
          arm.step(t);
          ++steps;
        } else {
          ++probes;
        }
        (void)port.echo(t);
      }
    });
  }
  ~LockstepPeer() {
    done.store(true);
    thread.join();
  }
};

TEST(LockstepBarrier, TheMasterTakesTheAnswersBeforeTheEchoAndCountsNoBarrier) {
  LoopbackBus bus(2);
  const CanFilter filters[] = {kEchoFilter, {0x580, 0x780}};  // the echo and SDO replies
  ASSERT_TRUE(bus.endpoint(0).set_filters(filters, 2));
  LockstepMasterPort master(bus.endpoint(0));
  // A hand-made peer: answers twice, echoes a stale step first, then this one.
  ASSERT_TRUE(master.send(make_frame(0x601, {1})));
  std::thread peer([&] {
    LockstepArmPort arm(bus.endpoint(1));
    std::int64_t t = 0;
    while (!arm.next_barrier(t)) std::this_thread::yield();
    CanFrame f;
    while (arm.receive(f)) {
    }
    (void)bus.endpoint(1).send(make_frame(0x581, {1}));
    (void)bus.endpoint(1).send(make_frame(0x582, {2}));
    (void)bus.endpoint(1).send(make_lockstep_frame(kLockstepEchoId, t - 4));
    (void)arm.echo(t);
  });
  master.step_peer(4'000'000);
  peer.join();
  EXPECT_FALSE(master.lost());
  CanFrame f;
  ASSERT_TRUE(master.receive(f));
  EXPECT_EQ(f.id, 0x581u);
  ASSERT_TRUE(master.receive(f));
  EXPECT_EQ(f.id, 0x582u);
  EXPECT_FALSE(master.receive(f));            // neither echo is handed out
  EXPECT_EQ(master.counters().sent, 1u);      // the barrier is not the master's traffic
  EXPECT_EQ(master.counters().received, 2u);  // nor the echoes
}

TEST(LockstepBarrier, WhatCameBeforeTheProbesEchoIsNotPartOfTheRun) {
  LoopbackBus bus(2);
  const CanFilter filters[] = {kEchoFilter, {0x700, 0x780}};  // the echo and heartbeats
  ASSERT_TRUE(bus.endpoint(0).set_filters(filters, 2));
  LockstepMasterPort master(bus.endpoint(0));
  std::thread peer([&] {
    LockstepArmPort arm(bus.endpoint(1));
    std::int64_t t = 0;
    while (!arm.next_barrier(t)) std::this_thread::yield();
    (void)bus.endpoint(1).send(make_frame(0x701, {0x05}));  // an earlier arm's heartbeat, still on the bus
    (void)arm.echo(t);
  });
  ASSERT_TRUE(master.probe());
  peer.join();
  CanFrame f;
  EXPECT_FALSE(master.receive(f));
  EXPECT_EQ(master.counters().received, 0u);
}

TEST(LockstepBarrier, APeerThatNeverEchoesIsLostAfterTheProbe) {
  LoopbackBus bus(2);
  LockstepMasterPort master(bus.endpoint(0), 20'000'000);
  EXPECT_FALSE(master.probe(250'000'000));  // re-sent every 100 ms: an arm that binds its socket late still answers
  EXPECT_TRUE(master.lost());
  master.step_peer(1'000'000);  // returns at once: nothing more is sent
  EXPECT_EQ(master.steps(), 0u);
  CanFrame f;
  int barriers = 0;
  std::int64_t t = 0;
  while (bus.endpoint(1).receive(f)) barriers += is_lockstep_frame(f, kLockstepBarrierId, t) && t < 0 ? 1 : 0;
  EXPECT_GE(barriers, 2);
  EXPECT_LE(barriers, 4);
}

TEST(LockstepBarrier, AStreamOverTheTwoPortsEqualsTheInProcessOne) {
  const CanBusConfig config = default_bus_config(1, 6, 2'000'000);
  StreamOptions options;
  options.simulated_time = true;
  options.hold_cycles = 50;

  LoopbackBus direct_bus(2);
  const auto filters = master_filters(config);
  ASSERT_TRUE(direct_bus.endpoint(0).set_filters(filters.data(), filters.size()));
  VirtualArm direct_arm(default_arm_model(1, 6), direct_bus.endpoint(1));
  const StreamReport direct =
      run_stream(config, direct_bus.endpoint(0), nullptr, options, [&](std::int64_t t) { direct_arm.step(t); });
  ASSERT_TRUE(direct.ok()) << direct.bring_up.error;

  auto bus = std::make_unique<LoopbackBus>(2);
  auto with_echo = filters;
  ASSERT_TRUE(with_echo.push_back(kEchoFilter));
  ASSERT_TRUE(bus->endpoint(0).set_filters(with_echo.data(), with_echo.size()));
  auto master = std::make_unique<LockstepMasterPort>(bus->endpoint(0));
  StreamReport stepped;
  std::uint64_t arm_steps = 0, probes = 0;
  {
    auto peer = std::make_unique<LockstepPeer>(bus->endpoint(1));
    ASSERT_TRUE(master->probe());
    stepped = run_stream(config, *master, nullptr, options, [&](std::int64_t t) { master->step_peer(t); });
    arm_steps = peer->steps;
    probes = peer->probes;
  }
  ASSERT_TRUE(stepped.ok()) << stepped.bring_up.error;
  EXPECT_FALSE(master->lost());
  EXPECT_EQ(probes, 1u);
  EXPECT_EQ(arm_steps, master->steps());
  EXPECT_EQ(stepped.cycles, direct.cycles);
  EXPECT_EQ(stepped.tpdo_lost, direct.tpdo_lost);
  EXPECT_EQ(stepped.transport.sent, direct.transport.sent);
  EXPECT_EQ(stepped.transport.received, direct.transport.received);
  for (std::size_t j = 0; j < 6; ++j) {
    EXPECT_EQ(stepped.final_positions[j], direct.final_positions[j]) << "joint " << j;
    EXPECT_EQ(stepped.final_targets[j], direct.final_targets[j]) << "joint " << j;
  }
  EXPECT_EQ(stepped.shut_down.log, direct.shut_down.log);
  EXPECT_EQ(stepped.bring_up.log, direct.bring_up.log);
  ASSERT_EQ(stepped.bring_up.timing.size(), direct.bring_up.timing.size());
  for (std::size_t i = 0; i < direct.bring_up.timing.size(); ++i) {
    EXPECT_EQ(stepped.bring_up.timing[i].configure_ns, direct.bring_up.timing[i].configure_ns);
  }
}

TEST(LockstepBarrier, AStepAllocatesNothing) {
  auto bus = std::make_unique<LoopbackBus>(2);
  ASSERT_TRUE(bus->endpoint(0).set_filters(&kEchoFilter, 1));
  auto master = std::make_unique<LockstepMasterPort>(bus->endpoint(0));
  auto peer = std::make_unique<LockstepPeer>(bus->endpoint(1));
  ASSERT_TRUE(master->probe());
  arkin::heap_guard::arm();
  for (int k = 1; k <= 20; ++k) {
    (void)master->send(make_frame(0x080, {}));
    master->step_peer(k * 1'000'000);
    CanFrame f;
    while (master->receive(f)) {
    }
  }
  const std::uint64_t allocations = arkin::heap_guard::thread_allocations();
  arkin::heap_guard::disarm();
  EXPECT_EQ(allocations, 0u);
  EXPECT_FALSE(master->lost());
}

}  // namespace
