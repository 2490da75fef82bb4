// The live view's bounded parts, free of any HTTP library (unit-tested on their own, tests/hal/live_ring_test.cpp):
//   ByteRing     a fixed number of preallocated byte slots (encoded JPEG frames, per-frame JSON lines); one writer
//                (the sink thread) and any number of readers (HTTP worker threads), each with its own cursor.
//                A reader that falls behind loses its oldest unread entries, never the writer's time (drop-oldest
//                per client): the writer overwrites the oldest slot and never waits for a reader.
//   ClientSlots  a fixed number of streaming clients; past it, try_acquire() says no (the server answers 503).
//   token_matches  the access token in constant time.
// Both the sink thread and the HTTP threads are non-realtime: a mutex between them is fine. The frame and CAN
// threads never touch these.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string_view>
#include <vector>

namespace arkin::hal {

class ByteRing {
 public:
  // Allocates `slots` slots of `slot_bytes` each, once (start-up).
  ByteRing(std::size_t slots, std::size_t slot_bytes);

  // Writer: copies `size` bytes into the oldest slot and tags it with `sequence` (the frame number). False (and
  // nothing stored) when `size` exceeds the slot size.
  bool push(const void* data, std::size_t size, std::uint64_t sequence);

  struct Read {
    bool got = false;            // false: nothing newer than the cursor (or the ring was closed)
    std::uint64_t sequence = 0;  // the entry's frame number
    std::uint64_t skipped = 0;   // entries this reader lost because it fell behind (drop-oldest)
  };
  // Reader: the entry after `cursor` (a count of pushes; start at 0 for "everything still held" or at
  // newest_cursor() for "from now on"), copied into `out` (resized up to the slot size: the caller's buffer,
  // reserved once). Waits up to `timeout_ms` for one to arrive; advances `cursor`.
  Read next(std::uint64_t& cursor, std::vector<unsigned char>& out, int timeout_ms);
  // The cursor that reads only the newest entry next (the last one pushed), or 0 when empty.
  [[nodiscard]] std::uint64_t newest_cursor() const;
  // Wakes every waiting reader; next() returns got == false from now on.
  void close();

  [[nodiscard]] std::size_t slots() const noexcept { return slots_.size(); }
  [[nodiscard]] std::size_t slot_bytes() const noexcept { return slot_bytes_; }
  [[nodiscard]] std::uint64_t pushed() const;
  [[nodiscard]] std::uint64_t refused() const;  // pushes larger than a slot

 private:
  struct Slot {
    std::vector<unsigned char> bytes;
    std::size_t size = 0;
    std::uint64_t sequence = 0;
  };
  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  std::vector<Slot> slots_;
  std::size_t slot_bytes_;
  std::uint64_t head_ = 0;  // pushes so far; slot (head_ - 1) % slots is the newest
  std::uint64_t refused_ = 0;
  bool closed_ = false;
};

class ClientSlots {
 public:
  explicit ClientSlots(int capacity) : capacity_(capacity) {}
  // True and one slot taken, or false when all `capacity` are in use (counted in refusals()).
  bool try_acquire() noexcept;
  void release() noexcept;
  [[nodiscard]] int in_use() const noexcept { return in_use_.load(); }
  [[nodiscard]] int capacity() const noexcept { return capacity_; }
  [[nodiscard]] std::uint64_t refusals() const noexcept { return refusals_.load(); }

 private:
  int capacity_;
  std::atomic<int> in_use_{0};
  std::atomic<std::uint64_t> refusals_{0};
};

// True when `expected` is empty (no token configured) or `given` equals it; compares every byte (no early exit).
bool token_matches(std::string_view expected, std::string_view given) noexcept;

// The token a request carries: "Authorization: Bearer T" wins over "?token=T"; empty when neither.
std::string_view request_token(std::string_view authorization_header, std::string_view token_param) noexcept;

// Whether a request's Host header may be served by a view bound to `bound_host`. Bound to a loopback address, only
// loopback names are (localhost, 127.x.y.z, [::1], with or without a port): a web page the browser loaded from
// elsewhere cannot reach the view through a name of its own that resolves to 127.0.0.1 (DNS rebinding). Bound to
// another address, any Host is (the operator chose to serve the network; the token guards it).
bool host_header_allowed(std::string_view bound_host, std::string_view host_header) noexcept;

}  // namespace arkin::hal
