#include "vision/pattern.hpp"

#include <algorithm>
#include <cmath>

namespace arkin::vision {
namespace {

constexpr int kSide = limits::kPatternSide;

// Zero mean, unit norm; false when the values are flat (standard deviation under `min_sigma`).
bool normalise(const float* in, float* out, float min_sigma) noexcept {
  double mean = 0.0;
  for (int i = 0; i < kPatternSamples; ++i) mean += in[i];
  mean /= kPatternSamples;
  double sum_sq = 0.0;
  for (int i = 0; i < kPatternSamples; ++i) sum_sq += (in[i] - mean) * (in[i] - mean);
  if (!(sum_sq >= static_cast<double>(min_sigma) * min_sigma * kPatternSamples)) return false;
  const double scale = 1.0 / std::sqrt(sum_sq);
  for (int i = 0; i < kPatternSamples; ++i) out[i] = static_cast<float>((in[i] - mean) * scale);
  return true;
}

constexpr float kMinSigma = 2.0f;      // grey levels
constexpr float kSamePattern = 0.95f;  // correlation above which two patterns are the same picture

}  // namespace

PatternGrid rotate_pattern_clockwise(const PatternGrid& grid) noexcept {
  PatternGrid out{};
  for (int r = 0; r < kSide; ++r) {
    for (int c = 0; c < kSide; ++c) {
      out[pattern_index(r, c)] = grid[pattern_index(kSide - 1 - c, r)];
    }
  }
  return out;
}

std::array<PatternGrid, 4> clockwise_turns(const PatternGrid& upright) noexcept {
  std::array<PatternGrid, 4> turns{};
  turns[0] = upright;
  for (std::size_t k = 1; k < 4; ++k) turns[k] = rotate_pattern_clockwise(turns[k - 1]);
  return turns;
}

float correlation(const float* a, const float* b) noexcept {
  float dot = 0.0f;
  for (int i = 0; i < kPatternSamples; ++i) dot += a[i] * b[i];
  return dot;
}

PatternSet::PatternSet() noexcept : family_{"patt", 2, 0, 0, nullptr, this} {}

Status PatternSet::add(const std::array<PatternGrid, 4>& views, std::string_view name) noexcept {
  if (count_ >= limits::kMaxPatterns) {
    return {StatusCode::kCapacityExceeded, "pattern set: more patterns than limits::kMaxPatterns (16)"};
  }
  std::array<std::array<float, kPatternSamples>, 4> normalised{};
  for (int k = 0; k < 4; ++k) {
    float grey[kPatternSamples];
    for (int i = 0; i < kPatternSamples; ++i) grey[i] = views[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)];
    if (!normalise(grey, normalised[static_cast<std::size_t>(k)].data(), kMinSigma)) {
      return {StatusCode::kInvalidArgument, "pattern set: a pattern view is flat (no contrast to match)"};
    }
  }
  // A pattern (nearly) the same as one in the set, at any turn, could never be told from it: the first would
  // always win the match and the second never be found.
  for (int id = 0; id < count_; ++id) {
    for (int k = 0; k < 4; ++k) {
      if (correlation(normalised_[slot(id, k)].data(), normalised[0].data()) > kSamePattern) {
        return {StatusCode::kInvalidArgument, "pattern set: the pattern is the same as one already in the set"};
      }
    }
  }
  for (int k = 0; k < 4; ++k) {
    views_[slot(count_, k)] = views[static_cast<std::size_t>(k)];
    normalised_[slot(count_, k)] = normalised[static_cast<std::size_t>(k)];
  }
  std::array<char, 48>& stored = names_[static_cast<std::size_t>(count_)];
  const std::size_t length = std::min(name.size(), stored.size() - 1);
  std::copy_n(name.data(), length, stored.data());
  stored[length] = '\0';
  ++count_;
  family_.code_count = count_;
  return Status::ok();
}

Status PatternSet::add_upright(const PatternGrid& upright, std::string_view name) noexcept {
  return add(clockwise_turns(upright), name);
}

PatternMatch match_pattern(const PatternSet& set, const float* samples) noexcept {
  PatternMatch match;
  float input[kPatternSamples];
  if (!normalise(samples, input, kMinSigma)) return match;
  // Best correlation of each pattern over its 4 views, then the best pattern and the runner-up.
  double best = -2.0, second = -2.0;
  for (int id = 0; id < set.count(); ++id) {
    double pattern_best = -2.0;
    int pattern_rotation = 0;
    for (int k = 0; k < 4; ++k) {
      const float dot = correlation(set.normalised_view(id, k), input);
      if (dot > pattern_best) {
        pattern_best = dot;
        pattern_rotation = k;
      }
    }
    if (pattern_best > best) {
      second = best;
      best = pattern_best;
      match.id = id;
      match.rotation = pattern_rotation;
    } else if (pattern_best > second) {
      second = pattern_best;
    }
  }
  match.confidence = best;
  match.margin = set.count() > 1 ? best - second : best;
  return match;
}

}  // namespace arkin::vision
