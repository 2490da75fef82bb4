// TripleBuffer<T>: hands the latest value from one writer thread to one reader thread without locks.
// The writer fills write_slot() and publish()es; the reader calls acquire() and reads read_slot().
// Neither side ever waits for the other; the reader always sees the most recent complete value.
#pragma once

#include <atomic>
#include <cstdint>

namespace arkin {

template <typename T>
class TripleBuffer {
 public:
  // Writer side: the slot being filled. Stays valid until publish().
  T& write_slot() noexcept { return slots_[write_]; }

  // Writer side: makes write_slot() the latest value and takes a fresh slot to fill.
  void publish() noexcept {
    const std::uint8_t previous =
        middle_.exchange(static_cast<std::uint8_t>(write_ | kFreshBit), std::memory_order_acq_rel);
    write_ = previous & kIndexMask;
  }

  // Reader side: true when a value newer than the last acquire() arrived (read_slot() now shows it).
  bool acquire() noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFreshBit) == 0) {
      return false;
    }
    const std::uint8_t previous = middle_.exchange(read_, std::memory_order_acq_rel);
    read_ = previous & kIndexMask;
    return true;
  }

  // Reader side: the last acquired value (value-initialised before the first publish).
  const T& read_slot() const noexcept { return slots_[read_]; }

 private:
  static constexpr std::uint8_t kIndexMask = 0x3;
  static constexpr std::uint8_t kFreshBit = 0x4;

  T slots_[3]{};
  std::uint8_t write_ = 0;               // owned by the writer
  std::uint8_t read_ = 1;                // owned by the reader
  std::atomic<std::uint8_t> middle_{2};  // the slot in between, plus "fresh" flag
};

}  // namespace arkin
