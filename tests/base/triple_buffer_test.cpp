#include "base/triple_buffer.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace {

struct Frame {
  std::uint64_t sequence = 0;
  std::uint64_t payload[32] = {};  // every word equals sequence: a torn read shows as a mismatch
};

TEST(TripleBuffer, ReaderSeesLatestOnly) {
  arkin::TripleBuffer<int> buffer;
  EXPECT_FALSE(buffer.acquire());
  buffer.write_slot() = 1;
  buffer.publish();
  buffer.write_slot() = 2;
  buffer.publish();
  ASSERT_TRUE(buffer.acquire());
  EXPECT_EQ(buffer.read_slot(), 2);
  EXPECT_FALSE(buffer.acquire());
  EXPECT_EQ(buffer.read_slot(), 2);
  buffer.write_slot() = 3;
  buffer.publish();
  ASSERT_TRUE(buffer.acquire());
  EXPECT_EQ(buffer.read_slot(), 3);
}

TEST(TripleBuffer, ConcurrentReadsAreNeverTornAndNeverGoBack) {
  static arkin::TripleBuffer<Frame> buffer;
  constexpr std::uint64_t kFrames = 100000;
  std::atomic<bool> done{false};
  bool consistent = true;
  bool monotonic = true;
  std::uint64_t acquired = 0;
  std::thread reader([&] {
    std::uint64_t last = 0;
    for (;;) {
      // Read `done` before trying: a failed acquire after the writer finished means nothing is left.
      const bool finished = done.load(std::memory_order_acquire);
      if (buffer.acquire()) {
        const Frame& f = buffer.read_slot();
        for (std::uint64_t word : f.payload) {
          consistent = consistent && word == f.sequence;
        }
        monotonic = monotonic && f.sequence > last;
        last = f.sequence;
        ++acquired;
      } else if (finished) {
        break;
      } else {
        std::this_thread::yield();
      }
    }
  });
  for (std::uint64_t s = 1; s <= kFrames; ++s) {
    Frame& f = buffer.write_slot();
    f.sequence = s;
    for (std::uint64_t& word : f.payload) {
      word = s;
    }
    buffer.publish();
  }
  done.store(true, std::memory_order_release);
  reader.join();
  EXPECT_TRUE(consistent);
  EXPECT_TRUE(monotonic);
  EXPECT_GT(acquired, 0u);
  EXPECT_EQ(buffer.read_slot().sequence, kFrames);
}

}  // namespace
