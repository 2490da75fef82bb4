// Bounds of numeric options, with short messages: CLI11's own range checks let NaN through (every comparison with
// NaN is false: `--seconds nan` meant no time limit) and print unbounded ends as 300-digit numbers.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <string>

namespace arkin::cli {

namespace detail {

inline std::string format_bound(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

// "" when `text` is a finite number in [lo, hi] (`open_low`: > lo), else the message.
inline std::string check_number(const std::string& text, double lo, double hi, bool open_low) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) return "'" + text + "' is not a number";
  if (!std::isfinite(v)) return "'" + text + "' is not a finite number";
  if (open_low ? !(v > lo) : !(v >= lo))
    return "must be " + std::string(open_low ? "> " : ">= ") + format_bound(lo) + ", got " + text;
  if (!(v <= hi)) return "must be <= " + format_bound(hi) + ", got " + text;
  return "";
}

}  // namespace detail

// A finite number >= lo (and <= hi when given).
inline CLI::Validator at_least(double lo, double hi = HUGE_VAL) {
  return CLI::Validator([=](std::string& text) { return detail::check_number(text, lo, hi, false); },
                        std::isinf(hi)
                            ? "NUMBER >= " + detail::format_bound(lo)
                            : "NUMBER in [" + detail::format_bound(lo) + ", " + detail::format_bound(hi) + "]");
}

// A finite number > lo (and <= hi when given).
inline CLI::Validator above(double lo, double hi = HUGE_VAL) {
  return CLI::Validator([=](std::string& text) { return detail::check_number(text, lo, hi, true); },
                        std::isinf(hi)
                            ? "NUMBER > " + detail::format_bound(lo)
                            : "NUMBER in (" + detail::format_bound(lo) + ", " + detail::format_bound(hi) + "]");
}

inline CLI::Validator between(double lo, double hi) {
  return at_least(lo, hi);
}

}  // namespace arkin::cli
