// Telemetry: the loop's counters, written at exit as out/summary.json (and optionally one JSON line per
// frame). Field names are a contract with users' scripts (docs/ARCHITECTURE.md §7):
//   { "frames", "deadline_misses", "allocations_after_freeze",
//     "stages": { name: { "p50_us", "p99_us", "p999_us", "max_us", "mean_us", "budget_us", "overruns", "count" } },
//     "detection": {...}, "ik": {...}, "can": {...}, ["interference": {...},] "config": {...} }
// The counters themselves are realtime-safe (base/latency_histogram.hpp); writing JSON is start-up/exit
// work and allocates.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "base/latency_histogram.hpp"

namespace arkin::telemetry {

// An ordered list of name -> value for one summary section. Values are numbers or strings.
class Section {
 public:
  void number(std::string key, double value) { entries_.push_back({std::move(key), format_number(value)}); }
  void integer(std::string key, std::int64_t value) { entries_.push_back({std::move(key), std::to_string(value)}); }
  void text(std::string key, const std::string& value) { entries_.push_back({std::move(key), quote(value)}); }
  // A value that is already JSON (an array or object).
  void raw(std::string key, std::string json) { entries_.push_back({std::move(key), std::move(json)}); }
  [[nodiscard]] std::string to_json(int indent) const;
  [[nodiscard]] bool empty() const { return entries_.empty(); }

  static std::string quote(const std::string& value);
  static std::string format_number(double value);

 private:
  struct Entry {
    std::string key;
    std::string json;
  };
  std::vector<Entry> entries_;
};

struct Summary {
  std::uint64_t frames = 0;
  std::uint64_t deadline_misses = 0;
  std::uint64_t allocations_after_freeze = 0;
  std::vector<const StageCounter*> stages;  // in pipeline order
  Section detection;
  Section ik;
  Section can;
  Section interference;  // written only when the scene has obstacles
  Section follower;      // written only with the dynamic follower on
  Section pen;           // written only when the pen picks a frame
  Section config;
};

std::string stage_json(const StageCounter& stage);
std::string to_json(const Summary& summary);
// Writes the summary (creating the parent folder); false with `error` set when the file cannot be written.
bool write_summary(const std::string& path, const Summary& summary, std::string& error);

}  // namespace arkin::telemetry
