// LatencyHistogram: fixed-bin, log-linear histogram of durations in nanoseconds (PX4-perf-counter style).
// Values below 2^kLinearBits ns are exact; above, each power of two is split into kSubBins bins, so a
// percentile is reported with at most 1/kSubBins (3 %) relative error. Recording is O(1), never
// allocates, and never fails: values beyond the range land in the last bin (max() stays exact).
#pragma once

#include <array>
#include <bit>
#include <cstdint>
#include <limits>

namespace arkin {

class LatencyHistogram {
 public:
  static constexpr int kLinearBits = 6;  // 0..63 ns exact
  static constexpr int kSubBinBits = 5;  // 32 bins per octave
  static constexpr int kSubBins = 1 << kSubBinBits;
  static constexpr int kMaxBits = 40;  // 2^40 ns = 18 min; beyond: the last bin
  static constexpr int kBins = (1 << kLinearBits) + (kMaxBits - kLinearBits) * kSubBins;

  void record(std::int64_t ns) noexcept {
    const std::uint64_t v = ns < 0 ? 0 : static_cast<std::uint64_t>(ns);
    ++bins_[bin_of(v)];
    ++count_;
    sum_ += v;
    min_ = v < min_ ? v : min_;
    max_ = v > max_ ? v : max_;
  }

  void reset() noexcept { *this = LatencyHistogram{}; }

  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] std::int64_t min() const noexcept { return count_ == 0 ? 0 : static_cast<std::int64_t>(min_); }
  [[nodiscard]] std::int64_t max() const noexcept { return static_cast<std::int64_t>(max_); }
  [[nodiscard]] double mean() const noexcept {
    return count_ == 0 ? 0.0 : static_cast<double>(sum_) / static_cast<double>(count_);
  }

  // The smallest bin upper edge below which at least fraction q (0..1) of the samples lie, clamped to
  // [min(), max()]. 0 when empty.
  [[nodiscard]] std::int64_t percentile(double q) const noexcept {
    if (count_ == 0) {
      return 0;
    }
    if (q <= 0.0) {
      return static_cast<std::int64_t>(min_);
    }
    q = q > 1.0 ? 1.0 : q;
    const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(count_) + 0.999999999);
    const std::uint64_t wanted = rank == 0 ? 1 : rank;
    std::uint64_t seen = 0;
    for (int bin = 0; bin < kBins; ++bin) {
      seen += bins_[bin];
      if (seen >= wanted) {
        // The overflow bin has no upper edge: its samples are bounded by max().
        std::uint64_t edge = bin == kBins - 1 ? max_ : upper_edge(bin);
        edge = edge > max_ ? max_ : edge;
        edge = edge < min_ ? min_ : edge;
        return static_cast<std::int64_t>(edge);
      }
    }
    return static_cast<std::int64_t>(max_);
  }

  [[nodiscard]] std::uint64_t bin_count(int bin) const noexcept { return bins_[bin]; }
  // Inclusive upper edge (ns) of a bin.
  static constexpr std::uint64_t upper_edge(int bin) noexcept {
    if (bin < (1 << kLinearBits)) {
      return static_cast<std::uint64_t>(bin);
    }
    const int octave = (bin - (1 << kLinearBits)) / kSubBins + kLinearBits;
    const int sub = (bin - (1 << kLinearBits)) % kSubBins;
    const std::uint64_t base = std::uint64_t{1} << octave;
    const std::uint64_t width = base >> kSubBinBits;
    return base + width * static_cast<std::uint64_t>(sub + 1) - 1;
  }
  static constexpr int bin_of(std::uint64_t v) noexcept {
    if (v < (std::uint64_t{1} << kLinearBits)) {
      return static_cast<int>(v);
    }
    const int octave = std::bit_width(v) - 1;
    if (octave >= kMaxBits) {
      return kBins - 1;
    }
    const int sub = static_cast<int>((v >> (octave - kSubBinBits)) & (kSubBins - 1));
    return (1 << kLinearBits) + (octave - kLinearBits) * kSubBins + sub;
  }

 private:
  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  std::uint64_t sum_ = 0;
  std::uint64_t min_ = std::numeric_limits<std::uint64_t>::max();
  std::uint64_t max_ = 0;
};

// A stage's elapsed-time counter against its budget: every sample is kept in the histogram and
// samples over the budget are counted as overruns.
struct StageCounter {
  const char* name = "";
  std::int64_t budget_ns = 0;  // 0: no budget
  LatencyHistogram elapsed;
  std::uint64_t overruns = 0;

  void record(std::int64_t ns) noexcept {
    elapsed.record(ns);
    if (budget_ns > 0 && ns > budget_ns) {
      ++overruns;
    }
  }
};

}  // namespace arkin
