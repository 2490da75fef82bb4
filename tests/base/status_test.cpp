#include "base/status.hpp"

#include <gtest/gtest.h>

#include <string>

#include "base/heap_guard.hpp"

namespace {

arkin::Expected<int> parse_digit(char c) {
  if (c < '0' || c > '9') {
    return arkin::Status(arkin::StatusCode::kInvalidArgument, "not a digit");
  }
  return c - '0';
}

TEST(Status, OkAndErrors) {
  EXPECT_TRUE(arkin::Status::ok().is_ok());
  const arkin::Status s(arkin::StatusCode::kCapacityExceeded, "too many quads");
  EXPECT_FALSE(s);
  EXPECT_EQ(s.code(), arkin::StatusCode::kCapacityExceeded);
  EXPECT_STREQ(s.message(), "too many quads");
  EXPECT_STREQ(arkin::to_string(s.code()), "capacity exceeded");
}

TEST(Expected, ValueOrStatusWithoutHeap) {
  arkin::heap_guard::Scope guard;
  auto good = parse_digit('7');
  auto bad = parse_digit('x');
  ASSERT_TRUE(good);
  EXPECT_EQ(*good, 7);
  EXPECT_TRUE(good.status().is_ok());
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.status().code(), arkin::StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.value_or(-1), -1);
  bad = good;
  EXPECT_EQ(*bad, 7);
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(Expected, AnOkStatusIsNotAValue) {
  arkin::Expected<int> e = arkin::Status::ok();
  EXPECT_FALSE(e);
  EXPECT_FALSE(e.status().is_ok());
}

TEST(Expected, HoldsNonTrivialTypes) {
  arkin::Expected<std::string> e = std::string("a long string that does not fit the small buffer");
  arkin::Expected<std::string> f = e;
  EXPECT_EQ(*f, *e);
  f = arkin::Status(arkin::StatusCode::kNotFound, "gone");
  EXPECT_FALSE(f);
}

}  // namespace
