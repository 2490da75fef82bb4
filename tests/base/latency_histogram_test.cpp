#include "base/latency_histogram.hpp"

#include <gtest/gtest.h>

#include "base/heap_guard.hpp"

namespace {

using arkin::LatencyHistogram;

TEST(LatencyHistogram, BinsAreContiguousAndMonotonic) {
  for (int bin = 1; bin < LatencyHistogram::kBins; ++bin) {
    const std::uint64_t lower = LatencyHistogram::upper_edge(bin - 1) + 1;
    EXPECT_EQ(LatencyHistogram::bin_of(lower), bin) << "bin " << bin;
    EXPECT_EQ(LatencyHistogram::bin_of(LatencyHistogram::upper_edge(bin)), bin) << "bin " << bin;
  }
  EXPECT_EQ(LatencyHistogram::bin_of(std::uint64_t{1} << 50), LatencyHistogram::kBins - 1);
}

TEST(LatencyHistogram, PercentilesWithinRelativeError) {
  static LatencyHistogram h;
  h.reset();
  arkin::heap_guard::Scope guard;
  for (std::int64_t i = 1; i <= 100000; ++i) {
    h.record(i * 100);  // 100 ns .. 10 ms, uniform
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(h.count(), 100000u);
  EXPECT_EQ(h.min(), 100);
  EXPECT_EQ(h.max(), 10'000'000);
  EXPECT_NEAR(h.mean(), 5'000'050.0, 1e-6);
  const double tolerance = 1.0 / LatencyHistogram::kSubBins;
  EXPECT_NEAR(static_cast<double>(h.percentile(0.5)), 5'000'000.0, 5'000'000.0 * tolerance);
  EXPECT_NEAR(static_cast<double>(h.percentile(0.99)), 9'900'000.0, 9'900'000.0 * tolerance);
  EXPECT_GE(h.percentile(0.5), 5'000'000);  // an upper edge: never below the true quantile
  EXPECT_EQ(h.percentile(1.0), 10'000'000);
  EXPECT_EQ(h.percentile(0.0), 100);
}

TEST(LatencyHistogram, EmptyNegativeAndHuge) {
  LatencyHistogram h;
  EXPECT_EQ(h.percentile(0.99), 0);
  EXPECT_EQ(h.min(), 0);
  h.record(-5);
  h.record(std::int64_t{1} << 55);
  EXPECT_EQ(h.min(), 0);
  EXPECT_EQ(h.max(), std::int64_t{1} << 55);
  EXPECT_EQ(h.percentile(1.0), std::int64_t{1} << 55);
  EXPECT_EQ(h.bin_count(LatencyHistogram::kBins - 1), 1u);
}

TEST(StageCounter, CountsOverrunsAgainstBudget) {
  arkin::StageCounter stage{"detect", 1'000'000, {}, 0};
  stage.record(900'000);
  stage.record(1'000'000);
  stage.record(1'000'001);
  stage.record(3'000'000);
  EXPECT_EQ(stage.overruns, 2u);
  EXPECT_EQ(stage.elapsed.count(), 4u);
  arkin::StageCounter unbudgeted{"sink", 0, {}, 0};
  unbudgeted.record(1'000'000'000);
  EXPECT_EQ(unbudgeted.overruns, 0u);
}

}  // namespace
