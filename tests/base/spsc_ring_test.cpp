#include "base/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <thread>

#include "base/heap_guard.hpp"

namespace {

TEST(SpscRing, FifoAndFullEmpty) {
  arkin::SpscRing<int, 4> ring;
  int out = 0;
  EXPECT_FALSE(ring.try_pop(out));
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(ring.try_push(i));
  }
  EXPECT_FALSE(ring.try_push(99));
  EXPECT_EQ(ring.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.try_pop(out));
    EXPECT_EQ(out, i);
  }
  EXPECT_FALSE(ring.try_pop(out));
}

TEST(SpscRing, TwoThreadsKeepOrderWithoutLossOrHeap) {
  static arkin::SpscRing<std::uint64_t, 64> ring;
  constexpr std::uint64_t kCount = 50000;
  std::uint64_t consumer_allocations = 1;
  bool in_order = true;
  std::uint64_t received = 0;
  std::thread consumer([&] {
    arkin::heap_guard::Scope guard;
    std::uint64_t expected = 0;
    while (expected < kCount) {
      std::uint64_t value = 0;
      if (ring.try_pop(value)) {
        in_order = in_order && value == expected;
        ++expected;
        ++received;
      } else {
        std::this_thread::yield();  // two cores shared with the producer: let it run
      }
    }
    consumer_allocations = guard.allocations();
  });
  {
    arkin::heap_guard::Scope guard;
    for (std::uint64_t i = 0; i < kCount;) {
      if (ring.try_push(i)) {
        ++i;
      } else {
        std::this_thread::yield();
      }
    }
    EXPECT_EQ(guard.allocations(), 0u);
  }
  consumer.join();
  EXPECT_TRUE(in_order);
  EXPECT_EQ(received, kCount);
  EXPECT_EQ(consumer_allocations, 0u);
}

}  // namespace
