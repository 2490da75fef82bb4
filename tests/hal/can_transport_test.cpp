#include <gtest/gtest.h>
#include <linux/can/error.h>

#include <memory>

#include "base/heap_guard.hpp"
#include "hal/can/loopback_bus.hpp"

namespace {

using arkin::hal::CanFilter;
using arkin::hal::CanFrame;
using arkin::hal::LoopbackBus;
using arkin::hal::make_frame;

TEST(LoopbackBus, DeliversToEveryOtherEndpointButNotTheSender) {
  auto bus = std::make_unique<LoopbackBus>(3);
  ASSERT_TRUE(bus->endpoint(0).send(make_frame(0x181, {1, 2, 3})).is_ok());
  CanFrame f;
  EXPECT_FALSE(bus->endpoint(0).receive(f));
  for (int e : {1, 2}) {
    ASSERT_TRUE(bus->endpoint(e).receive(f));
    EXPECT_EQ(f.id, 0x181u);
    ASSERT_EQ(f.len, 3);
    EXPECT_EQ(f.data[2], 3);
    EXPECT_FALSE(bus->endpoint(e).receive(f));
  }
  EXPECT_EQ(bus->endpoint(0).counters().sent, 1u);
  EXPECT_EQ(bus->endpoint(1).counters().received, 1u);
}

TEST(LoopbackBus, KeepsOrderFromOneSender) {
  auto bus = std::make_unique<LoopbackBus>(2);
  for (std::uint8_t i = 0; i < 100; ++i) ASSERT_TRUE(bus->endpoint(0).send(make_frame(0x80, {i})).is_ok());
  CanFrame f;
  for (std::uint8_t i = 0; i < 100; ++i) {
    ASSERT_TRUE(bus->endpoint(1).receive(f));
    EXPECT_EQ(f.data[0], i);
  }
}

TEST(LoopbackBus, FiltersDropAndCountOtherIds) {
  auto bus = std::make_unique<LoopbackBus>(2);
  const CanFilter filters[] = {{0x181, 0x7FF}, {0x700, 0x780}};
  ASSERT_TRUE(bus->endpoint(1).set_filters(filters, 2).is_ok());
  ASSERT_TRUE(bus->endpoint(0).send(make_frame(0x123, {0})).is_ok());
  ASSERT_TRUE(bus->endpoint(0).send(make_frame(0x181, {1})).is_ok());
  ASSERT_TRUE(bus->endpoint(0).send(make_frame(0x705, {5})).is_ok());
  CanFrame f;
  ASSERT_TRUE(bus->endpoint(1).receive(f));
  EXPECT_EQ(f.id, 0x181u);
  ASSERT_TRUE(bus->endpoint(1).receive(f));
  EXPECT_EQ(f.id, 0x705u);
  EXPECT_FALSE(bus->endpoint(1).receive(f));
  EXPECT_EQ(bus->endpoint(1).filtered(), 1u);
}

TEST(LoopbackBus, FullReceiverLosesFramesWithoutBlockingTheSender) {
  auto bus = std::make_unique<LoopbackBus>(3);
  for (std::size_t i = 0; i < arkin::hal::limits::kRxQueue + 10; ++i) {
    ASSERT_TRUE(bus->endpoint(0).send(make_frame(0x80, {static_cast<std::uint8_t>(i)})).is_ok());
    CanFrame f;
    ASSERT_TRUE(bus->endpoint(2).receive(f));  // endpoint 2 keeps reading, endpoint 1 does not
  }
  EXPECT_EQ(bus->endpoint(1).overflows(), 10u);
  EXPECT_EQ(bus->endpoint(2).overflows(), 0u);
  EXPECT_EQ(bus->endpoint(0).counters().sent, arkin::hal::limits::kRxQueue + 10);
  CanFrame f;
  ASSERT_TRUE(bus->endpoint(1).receive(f));
  EXPECT_EQ(f.data[0], 0);  // the oldest frames are kept, the newest lost
}

TEST(LoopbackBus, RejectsOverlongClassicFrames) {
  auto bus = std::make_unique<LoopbackBus>(2);
  CanFrame f;
  f.id = 0x100;
  f.len = 12;
  EXPECT_EQ(bus->endpoint(0).send(f).code(), arkin::StatusCode::kInvalidArgument);
  f.flags = CanFrame::kFd;
  EXPECT_TRUE(bus->endpoint(0).send(f).is_ok());
}

TEST(BusStatus, ErrorFramesDecodeIntoStatusAndAreNotReturned) {
  auto bus = std::make_unique<LoopbackBus>(2);
  bus->inject_error(0, CAN_ERR_CRTL, {0, CAN_ERR_CRTL_TX_PASSIVE, 0, 0, 0, 0, 0, 0});
  bus->inject_error(0, CAN_ERR_LOSTARB, {3, 0, 0, 0, 0, 0, 0, 0});
  bus->inject_error(0, CAN_ERR_BUSOFF | CAN_ERR_CNT, {0, 0, 0, 0, 0, 0, 255, 12});
  ASSERT_TRUE(bus->endpoint(0).send(make_frame(0x181, {1})).is_ok());
  CanFrame f;
  ASSERT_TRUE(bus->endpoint(1).receive(f));
  EXPECT_EQ(f.id, 0x181u);
  const auto& st = bus->endpoint(1).bus_status();
  EXPECT_TRUE(st.error_passive);
  EXPECT_TRUE(st.bus_off);
  EXPECT_EQ(st.lost_arbitration, 1u);
  EXPECT_EQ(st.controller_problems, 1u);
  EXPECT_EQ(st.tx_error_counter, 255);
  EXPECT_EQ(st.rx_error_counter, 12);
  EXPECT_EQ(bus->endpoint(1).counters().error_frames, 3u);
  bus->inject_error(0, CAN_ERR_RESTARTED, {});
  EXPECT_FALSE(bus->endpoint(1).receive(f));
  EXPECT_FALSE(bus->endpoint(1).bus_status().bus_off);
  EXPECT_TRUE(bus->endpoint(1).bus_status().restarted);
}

TEST(LoopbackBus, SendAndReceiveDoNotAllocate) {
  ASSERT_TRUE(arkin::heap_guard::active());
  auto bus = std::make_unique<LoopbackBus>(2);
  CanFrame f;
  arkin::heap_guard::Scope guard;
  for (int i = 0; i < 1000; ++i) {
    ASSERT_TRUE(bus->endpoint(0).send(make_frame(0x200, {1, 2, 3, 4, 5, 6})).is_ok());
    ASSERT_TRUE(bus->endpoint(1).receive(f));
  }
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
