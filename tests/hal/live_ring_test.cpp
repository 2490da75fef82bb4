// The live view's bounded parts: the byte ring (drop-oldest per reader), the client cap, the token.
#include "hal/http/live_ring.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "hal/http/live_view.hpp"

namespace arkin::hal {
namespace {

std::string text_of(const std::vector<unsigned char>& bytes) {
  return {bytes.begin(), bytes.end()};
}

TEST(ByteRing, ReaderGetsEveryEntryInOrderWhenItKeepsUp) {
  ByteRing ring(4, 16);
  std::uint64_t cursor = 0;
  std::vector<unsigned char> out;
  for (std::uint64_t k = 1; k <= 10; ++k) {
    const std::string entry = "frame " + std::to_string(k);
    ASSERT_TRUE(ring.push(entry.data(), entry.size(), k));
    const ByteRing::Read r = ring.next(cursor, out, 0);
    ASSERT_TRUE(r.got);
    EXPECT_EQ(r.sequence, k);
    EXPECT_EQ(r.skipped, 0u);
    EXPECT_EQ(text_of(out), entry);
  }
  EXPECT_FALSE(ring.next(cursor, out, 0).got);  // nothing newer
}

TEST(ByteRing, SlowReaderLosesTheOldestAndCountsThem) {
  ByteRing ring(4, 8);
  for (std::uint64_t k = 1; k <= 11; ++k) ASSERT_TRUE(ring.push(&k, sizeof k, k));
  std::uint64_t cursor = 0;  // a reader that read nothing of the 11
  std::vector<unsigned char> out;
  ByteRing::Read r = ring.next(cursor, out, 0);
  ASSERT_TRUE(r.got);
  EXPECT_EQ(r.skipped, 7u);   // 11 pushed, 4 held: 1..7 lost
  EXPECT_EQ(r.sequence, 8u);  // the oldest still held
  std::uint64_t value = 0;
  std::memcpy(&value, out.data(), sizeof value);
  EXPECT_EQ(value, 8u);
  for (std::uint64_t k = 9; k <= 11; ++k) {
    r = ring.next(cursor, out, 0);
    ASSERT_TRUE(r.got);
    EXPECT_EQ(r.sequence, k);
    EXPECT_EQ(r.skipped, 0u);
  }
  EXPECT_FALSE(ring.next(cursor, out, 0).got);
}

TEST(ByteRing, TwoReadersHaveTheirOwnCursors) {
  ByteRing ring(3, 8);
  std::uint64_t fast = 0, slow = 0;
  std::vector<unsigned char> out;
  std::uint64_t fast_skipped = 0;
  for (std::uint64_t k = 1; k <= 9; ++k) {
    ring.push(&k, sizeof k, k);
    fast_skipped += ring.next(fast, out, 0).skipped;
  }
  EXPECT_EQ(fast_skipped, 0u);
  const ByteRing::Read r = ring.next(slow, out, 0);
  EXPECT_EQ(r.skipped, 6u);
  EXPECT_EQ(r.sequence, 7u);
}

TEST(ByteRing, NewestCursorReadsOnlyTheLastEntry) {
  ByteRing ring(4, 8);
  std::vector<unsigned char> out;
  std::uint64_t cursor = ring.newest_cursor();
  EXPECT_EQ(cursor, 0u);
  for (std::uint64_t k = 1; k <= 6; ++k) ring.push(&k, sizeof k, k);
  cursor = ring.newest_cursor();
  const ByteRing::Read r = ring.next(cursor, out, 0);
  ASSERT_TRUE(r.got);
  EXPECT_EQ(r.sequence, 6u);
  EXPECT_FALSE(ring.next(cursor, out, 0).got);
}

TEST(ByteRing, RefusesEntriesLargerThanASlot) {
  ByteRing ring(2, 4);
  const char big[5] = {1, 2, 3, 4, 5};
  EXPECT_FALSE(ring.push(big, sizeof big, 1));
  EXPECT_EQ(ring.refused(), 1u);
  EXPECT_EQ(ring.pushed(), 0u);
  std::uint64_t cursor = 0;
  std::vector<unsigned char> out;
  EXPECT_FALSE(ring.next(cursor, out, 0).got);
}

TEST(ByteRing, WaitingReaderWakesOnPushAndOnClose) {
  ByteRing ring(2, 8);
  std::atomic<int> got{-1};
  std::thread reader([&] {
    std::uint64_t cursor = 0;
    std::vector<unsigned char> out;
    got = ring.next(cursor, out, 5000).got ? 1 : 0;
  });
  const std::uint64_t one = 1;
  ring.push(&one, sizeof one, 1);
  reader.join();
  EXPECT_EQ(got.load(), 1);

  std::thread closed_reader([&] {
    std::uint64_t cursor = ring.pushed();
    std::vector<unsigned char> out;
    got = ring.next(cursor, out, 5000).got ? 1 : 0;
  });
  ring.close();
  closed_reader.join();
  EXPECT_EQ(got.load(), 0);
}

TEST(ClientSlots, RefusesPastCapacityAndCountsRefusals) {
  ClientSlots slots(8);
  for (int i = 0; i < 8; ++i) EXPECT_TRUE(slots.try_acquire());
  EXPECT_EQ(slots.in_use(), 8);
  EXPECT_FALSE(slots.try_acquire());  // the 9th
  EXPECT_EQ(slots.refusals(), 1u);
  slots.release();
  EXPECT_TRUE(slots.try_acquire());
  EXPECT_EQ(slots.in_use(), 8);
}

TEST(ClientSlots, ConcurrentAcquiresNeverExceedCapacity) {
  ClientSlots slots(8);
  std::atomic<int> granted{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 10; ++i) {
        if (slots.try_acquire()) granted.fetch_add(1);
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(granted.load(), 8);
  EXPECT_EQ(slots.refusals(), 32u);
}

TEST(Token, MatchesOnlyTheExactToken) {
  EXPECT_TRUE(token_matches("", "anything"));  // no token configured
  EXPECT_TRUE(token_matches("s3cret", "s3cret"));
  EXPECT_FALSE(token_matches("s3cret", ""));
  EXPECT_FALSE(token_matches("s3cret", "s3cre"));
  EXPECT_FALSE(token_matches("s3cret", "s3cret!"));
  EXPECT_FALSE(token_matches("s3cret", "S3cret"));
}

TEST(Token, BearerHeaderWinsOverTheQueryParameter) {
  EXPECT_EQ(request_token("Bearer abc", "xyz"), "abc");
  EXPECT_EQ(request_token("", "xyz"), "xyz");
  EXPECT_EQ(request_token("Basic abc", "xyz"), "xyz");
}

TEST(HostHeader, ALoopbackViewAnswersOnlyLoopbackNames) {
  EXPECT_TRUE(host_header_allowed("127.0.0.1", "127.0.0.1:8080"));
  EXPECT_TRUE(host_header_allowed("127.0.0.1", "localhost:8080"));
  EXPECT_TRUE(host_header_allowed("127.0.0.1", "localhost"));
  EXPECT_TRUE(host_header_allowed("::1", "[::1]:8080"));
  EXPECT_FALSE(host_header_allowed("127.0.0.1", "evil.example:8080"));  // a rebound name
  EXPECT_FALSE(host_header_allowed("127.0.0.1", ""));
  EXPECT_FALSE(host_header_allowed("127.0.0.1", "[::1"));
  EXPECT_FALSE(host_header_allowed("localhost", "127.0.0.1.evil.example"));
  EXPECT_TRUE(host_header_allowed("0.0.0.0", "robot-cell.local:8080"));  // served to the network on purpose
  EXPECT_TRUE(host_header_allowed("192.168.1.20", "192.168.1.20:8080"));
}

TEST(HttpAddress, ParsesHostPortForms) {
  std::string host;
  int port = -1;
  EXPECT_EQ(parse_http_address("127.0.0.1:8080", host, port), "");
  EXPECT_EQ(host, "127.0.0.1");
  EXPECT_EQ(port, 8080);
  if (!live_view_in_build()) return;
  EXPECT_EQ(parse_http_address(":9000", host, port), "");
  EXPECT_EQ(host, "127.0.0.1");  // localhost unless told otherwise
  EXPECT_EQ(port, 9000);
  EXPECT_EQ(parse_http_address("0.0.0.0:80", host, port), "");
  EXPECT_EQ(host, "0.0.0.0");
  EXPECT_NE(parse_http_address("127.0.0.1:http", host, port), "");
  EXPECT_NE(parse_http_address("127.0.0.1:70000", host, port), "");
  EXPECT_NE(parse_http_address("", host, port), "");
}

}  // namespace
}  // namespace arkin::hal
