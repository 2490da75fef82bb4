// The heap guard: counts heap allocations made by a thread while it is armed.
//
// Link arkin::heap_guard into a program (every test binary does) and it interposes malloc, calloc,
// realloc, the aligned allocators and operator new/delete. In sanitizer builds, where the sanitizer
// owns malloc, it counts through the sanitizer's allocation hooks instead. Counting is per thread:
// only allocations made on an armed thread are counted, and arming one thread never counts another's.
//
// Realtime code arms its thread after start-up ("freeze"); tests assert the count stays zero.
#pragma once

#include <cstdint>

namespace arkin::heap_guard {

// Starts counting this thread's allocations (and resets this thread's count).
void arm() noexcept;
// Stops counting on this thread; the count is kept until the next arm().
void disarm() noexcept;
[[nodiscard]] bool armed() noexcept;

// Allocations this thread made while armed since its last arm().
[[nodiscard]] std::uint64_t thread_allocations() noexcept;
// Allocations made by all threads while armed, since the program started.
[[nodiscard]] std::uint64_t total_allocations() noexcept;

// True when the interposer is really in place (a probe allocation was seen). A test that relies on the
// guard checks this first, so a broken interposer fails loudly instead of reporting zero forever.
[[nodiscard]] bool active() noexcept;

// Arms for the scope's lifetime; allocations() reads the count so far.
class Scope {
 public:
  Scope() noexcept { arm(); }
  ~Scope() { disarm(); }
  Scope(const Scope&) = delete;
  Scope& operator=(const Scope&) = delete;
  [[nodiscard]] std::uint64_t allocations() const noexcept { return thread_allocations(); }
};

}  // namespace arkin::heap_guard
