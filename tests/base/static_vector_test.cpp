#include "base/static_vector.hpp"

#include <gtest/gtest.h>

#include <string>

#include "base/heap_guard.hpp"

namespace {

TEST(StaticVector, PushUntilFullThenRefuses) {
  arkin::StaticVector<int, 3> v;
  EXPECT_TRUE(v.empty());
  EXPECT_TRUE(v.push_back(1));
  EXPECT_TRUE(v.push_back(2));
  EXPECT_NE(v.emplace_back(3), nullptr);
  EXPECT_TRUE(v.full());
  EXPECT_FALSE(v.push_back(4));
  EXPECT_EQ(v.emplace_back(5), nullptr);
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0] + v[1] + v[2], 6);
  EXPECT_EQ(v.back(), 3);
}

TEST(StaticVector, ResizeIsBounded) {
  arkin::StaticVector<double, 4> v;
  EXPECT_TRUE(v.resize(4));
  EXPECT_FALSE(v.resize(5));
  EXPECT_EQ(v.size(), 4u);
  EXPECT_TRUE(v.resize(1));
  EXPECT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0], 0.0);
}

TEST(StaticVector, DestroysElementsAndCopies) {
  static int live = 0;
  struct Counted {
    Counted() { ++live; }
    Counted(const Counted&) { ++live; }
    ~Counted() { --live; }
  };
  {
    arkin::StaticVector<Counted, 8> a;
    a.emplace_back();
    a.emplace_back();
    arkin::StaticVector<Counted, 8> b = a;
    EXPECT_EQ(live, 4);
    b.pop_back();
    EXPECT_EQ(live, 3);
    a = b;
    EXPECT_EQ(live, 2);
  }
  EXPECT_EQ(live, 0);
}

TEST(StaticVector, NeverAllocates) {
  arkin::heap_guard::Scope guard;
  arkin::StaticVector<int, 1000> v;
  for (int i = 0; i < 2000; ++i) {
    (void)v.push_back(i);
  }
  int sum = 0;
  for (int x : v) {
    sum += x;
  }
  EXPECT_EQ(v.size(), 1000u);
  EXPECT_EQ(sum, 999 * 1000 / 2);
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
