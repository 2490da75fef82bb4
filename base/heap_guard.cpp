// Interposition: a definition of malloc & co. in the executable wins over glibc's at dynamic link time,
// so every allocation in the process (libstdc++ included) passes through here and forwards to glibc's
// __libc_* entry points. No allocation, lock or libc call happens on the counting path itself.
#include "base/heap_guard.hpp"

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(ARKIN_SANITIZER)
// Part of every sanitizer runtime's public interface (clang's <sanitizer/allocator_interface.h>); GCC's
// runtime exports it too but ships no header for it, so it is declared here.
extern "C" int __sanitizer_install_malloc_and_free_hooks(  // NOLINT(bugprone-reserved-identifier)
    void (*malloc_hook)(const volatile void*, std::size_t), void (*free_hook)(const volatile void*));
#endif

namespace arkin::heap_guard {
namespace {

struct ThreadState {
  bool armed;
  std::uint64_t count;
};
// initial-exec TLS: reading it never calls into the allocator (no lazy TLS allocation).
__attribute__((tls_model("initial-exec"))) thread_local ThreadState tls_state = {false, 0};
std::atomic<std::uint64_t> g_total{0};
std::atomic<std::uint64_t> g_seen{0};  // every allocation, armed or not: proves the hook is live

inline void on_allocation() noexcept {
  g_seen.fetch_add(1, std::memory_order_relaxed);
  ThreadState& state = tls_state;
  if (state.armed) {
    ++state.count;
    g_total.fetch_add(1, std::memory_order_relaxed);
  }
}

}  // namespace

void arm() noexcept {
  tls_state.count = 0;
  tls_state.armed = true;
}
void disarm() noexcept {
  tls_state.armed = false;
}
bool armed() noexcept {
  return tls_state.armed;
}
std::uint64_t thread_allocations() noexcept {
  return tls_state.count;
}
std::uint64_t total_allocations() noexcept {
  return g_total.load(std::memory_order_relaxed);
}

bool active() noexcept {
  const std::uint64_t before = g_seen.load(std::memory_order_relaxed);
  void* volatile probe = std::malloc(16);
  std::free(probe);
  return g_seen.load(std::memory_order_relaxed) != before;
}

}  // namespace arkin::heap_guard

#if defined(ARKIN_SANITIZER)

// The sanitizer runtime owns malloc; it calls this hook for every allocation it serves.
namespace {
void sanitizer_malloc_hook(const volatile void* /*ptr*/, std::size_t /*size*/) {
  arkin::heap_guard::on_allocation();
}
void sanitizer_free_hook(const volatile void* /*ptr*/) {}
struct HookInstaller {
  HookInstaller() { __sanitizer_install_malloc_and_free_hooks(sanitizer_malloc_hook, sanitizer_free_hook); }
} hook_installer;
}  // namespace

#else

// glibc's own allocator entry points (reserved names by design: they are glibc's public back door).
// NOLINTBEGIN(bugprone-reserved-identifier)
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* ptr, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void* __libc_valloc(std::size_t size);
void* __libc_pvalloc(std::size_t size);
void __libc_free(void* ptr);
// NOLINTEND(bugprone-reserved-identifier)

void* malloc(std::size_t size) {
  arkin::heap_guard::on_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  arkin::heap_guard::on_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* ptr, std::size_t size) {
  arkin::heap_guard::on_allocation();
  return __libc_realloc(ptr, size);
}
void free(void* ptr) {
  __libc_free(ptr);
}
void* memalign(std::size_t alignment, std::size_t size) {
  arkin::heap_guard::on_allocation();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  arkin::heap_guard::on_allocation();
  return __libc_memalign(alignment, size);
}
void* valloc(std::size_t size) {
  arkin::heap_guard::on_allocation();
  return __libc_valloc(size);
}
void* pvalloc(std::size_t size) {
  arkin::heap_guard::on_allocation();
  return __libc_pvalloc(size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) {
    return EINVAL;
  }
  arkin::heap_guard::on_allocation();
  void* ptr = __libc_memalign(alignment, size);
  if (ptr == nullptr) {
    return ENOMEM;
  }
  *out = ptr;
  return 0;
}
}  // extern "C"

// operator new/delete: routed to the counted malloc/free so a statically linked libstdc++ is covered too.
namespace {
void* allocate_or_throw(std::size_t size) {
  for (;;) {
    if (void* ptr = malloc(size == 0 ? 1 : size)) {
      return ptr;
    }
    std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) {
      throw std::bad_alloc();
    }
    handler();
  }
}
void* allocate_aligned_or_throw(std::size_t size, std::align_val_t alignment) {
  void* ptr = nullptr;
  const std::size_t align =
      static_cast<std::size_t>(alignment) < sizeof(void*) ? sizeof(void*) : static_cast<std::size_t>(alignment);
  if (posix_memalign(&ptr, align, size == 0 ? 1 : size) != 0) {
    throw std::bad_alloc();
  }
  return ptr;
}
}  // namespace

void* operator new(std::size_t size) {
  return allocate_or_throw(size);
}
void* operator new[](std::size_t size) {
  return allocate_or_throw(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return malloc(size == 0 ? 1 : size);
}
void* operator new(std::size_t size, std::align_val_t alignment) {
  return allocate_aligned_or_throw(size, alignment);
}
void* operator new[](std::size_t size, std::align_val_t alignment) {
  return allocate_aligned_or_throw(size, alignment);
}
void operator delete(void* ptr) noexcept {
  free(ptr);
}
void operator delete[](void* ptr) noexcept {
  free(ptr);
}
void operator delete(void* ptr, std::size_t) noexcept {
  free(ptr);
}
void operator delete[](void* ptr, std::size_t) noexcept {
  free(ptr);
}
void operator delete(void* ptr, std::align_val_t) noexcept {
  free(ptr);
}
void operator delete[](void* ptr, std::align_val_t) noexcept {
  free(ptr);
}
void operator delete(void* ptr, std::size_t, std::align_val_t) noexcept {
  free(ptr);
}
void operator delete[](void* ptr, std::size_t, std::align_val_t) noexcept {
  free(ptr);
}

#endif
