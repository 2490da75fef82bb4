#include "base/heap_guard.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

namespace {

using arkin::heap_guard::Scope;

// The optimiser may drop an allocation whose result is never used; this makes every pointer "used".
template <typename T>
T* escape(T* p) {
  asm volatile("" : : "g"(p) : "memory");
  return p;
}

TEST(HeapGuard, InterposerIsLive) {
  ASSERT_TRUE(arkin::heap_guard::active());
}

TEST(HeapGuard, CountsVectorGrowth) {
  std::vector<int> values;
  Scope guard;
  for (int i = 0; i < 100; ++i) {
    values.push_back(i);  // NOLINT(performance-inefficient-vector-operation): it must grow, several times
  }
  EXPECT_GE(guard.allocations(), 5u);
}

TEST(HeapGuard, CountsNewAndMalloc) {
  Scope guard;
  auto* p = escape(new int(7));
  EXPECT_EQ(guard.allocations(), 1u);
  void* m = escape(std::malloc(32));
  EXPECT_EQ(guard.allocations(), 2u);
  void* c = escape(std::calloc(4, 8));
  EXPECT_EQ(guard.allocations(), 3u);
  auto array = std::make_unique<double[]>(16);
  escape(array.get());
  EXPECT_EQ(guard.allocations(), 4u);
  std::free(c);
  std::free(m);
  delete p;
  EXPECT_EQ(guard.allocations(), 4u);  // frees are not allocations
}

TEST(HeapGuard, NothingCountedWhileDisarmed) {
  arkin::heap_guard::arm();
  arkin::heap_guard::disarm();
  std::vector<int> values(1000, 1);
  EXPECT_EQ(arkin::heap_guard::thread_allocations(), 0u);
  EXPECT_FALSE(arkin::heap_guard::armed());
}

TEST(HeapGuard, StackOnlyCodeCountsZero) {
  Scope guard;
  int sum = 0;
  int values[64];
  for (int i = 0; i < 64; ++i) {
    values[i] = i;
    sum += values[i];
  }
  EXPECT_EQ(sum, 2016);
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(HeapGuard, CountsOnTheArmedThreadOnly) {
  const std::uint64_t total_before = arkin::heap_guard::total_allocations();
  // The other thread allocates a lot while this one is armed: none of it may be counted here.
  Scope guard;
  std::uint64_t other_thread_count = 99;
  bool other_thread_armed = true;
  {
    arkin::heap_guard::disarm();  // creating std::thread allocates; keep that out of the count
    std::thread other([&] {
      std::vector<std::unique_ptr<int>> many;
      for (int i = 0; i < 1000; ++i) {
        many.push_back(std::make_unique<int>(i));
        escape(many.back().get());
      }
      other_thread_armed = arkin::heap_guard::armed();
      other_thread_count = arkin::heap_guard::thread_allocations();
    });
    arkin::heap_guard::arm();
    other.join();
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_FALSE(other_thread_armed);
  EXPECT_EQ(other_thread_count, 0u);
  EXPECT_EQ(arkin::heap_guard::total_allocations(), total_before);

  // And an armed worker thread is counted on its own.
  std::uint64_t worker_count = 0;
  arkin::heap_guard::disarm();
  std::thread worker([&] {
    Scope worker_guard;
    auto p = std::make_unique<int>(1);
    auto q = std::make_unique<int>(2);
    escape(p.get());
    escape(q.get());
    worker_count = worker_guard.allocations();
  });
  worker.join();
  EXPECT_EQ(worker_count, 2u);
  EXPECT_EQ(arkin::heap_guard::total_allocations(), total_before + 2);
}

}  // namespace
