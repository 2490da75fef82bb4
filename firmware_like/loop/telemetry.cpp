#include "firmware_like/loop/telemetry.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "base/output_path.hpp"

namespace arkin::telemetry {

std::string Section::quote(const std::string& value) {
  std::string out = "\"";
  for (const char c : value) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char escaped[8];
          std::snprintf(escaped, sizeof(escaped), "\\u%04x", static_cast<unsigned>(c));
          out += escaped;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string Section::format_number(double value) {
  if (!std::isfinite(value)) {
    return "null";  // JSON has no NaN/inf
  }
  char text[32];
  std::snprintf(text, sizeof(text), "%.6g", value);
  return text;
}

std::string Section::to_json(int indent) const {
  if (entries_.empty()) {
    return "{}";
  }
  const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
  std::string out = "{\n";
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    out += pad + quote(entries_[i].key) + ": " + entries_[i].json + (i + 1 < entries_.size() ? ",\n" : "\n");
  }
  return out + std::string(static_cast<std::size_t>(indent), ' ') + "}";
}

std::string stage_json(const StageCounter& stage) {
  const LatencyHistogram& h = stage.elapsed;
  auto us = [](double ns) { return Section::format_number(ns / 1000.0); };
  return std::string("{") + "\"p50_us\": " + us(static_cast<double>(h.percentile(0.50))) +
         ", \"p99_us\": " + us(static_cast<double>(h.percentile(0.99))) +
         ", \"p999_us\": " + us(static_cast<double>(h.percentile(0.999))) +
         ", \"max_us\": " + us(static_cast<double>(h.max())) + ", \"mean_us\": " + us(h.mean()) +
         ", \"budget_us\": " + us(static_cast<double>(stage.budget_ns)) +
         ", \"overruns\": " + std::to_string(stage.overruns) + ", \"count\": " + std::to_string(h.count()) + "}";
}

std::string to_json(const Summary& summary) {
  std::string out = "{\n";
  out += "  \"frames\": " + std::to_string(summary.frames) + ",\n";
  out += "  \"deadline_misses\": " + std::to_string(summary.deadline_misses) + ",\n";
  out += "  \"allocations_after_freeze\": " + std::to_string(summary.allocations_after_freeze) + ",\n";
  out += "  \"stages\": {";
  for (std::size_t i = 0; i < summary.stages.size(); ++i) {
    out += std::string(i == 0 ? "\n" : ",\n") + "    " + Section::quote(summary.stages[i]->name) + ": " +
           stage_json(*summary.stages[i]);
  }
  out += summary.stages.empty() ? "},\n" : "\n  },\n";
  out += "  \"detection\": " + summary.detection.to_json(2) + ",\n";
  out += "  \"ik\": " + summary.ik.to_json(2) + ",\n";
  out += "  \"can\": " + summary.can.to_json(2) + ",\n";
  if (!summary.interference.empty()) out += "  \"interference\": " + summary.interference.to_json(2) + ",\n";
  if (!summary.follower.empty()) out += "  \"follower\": " + summary.follower.to_json(2) + ",\n";
  if (!summary.pen.empty()) out += "  \"pen\": " + summary.pen.to_json(2) + ",\n";
  out += "  \"config\": " + summary.config.to_json(2) + "\n";
  return out + "}\n";
}

bool write_summary(const std::string& path, const Summary& summary, std::string& error) {
  error = prepare_output_file(path, "the telemetry summary");
  if (!error.empty()) return false;
  std::ofstream out(path, std::ios::trunc);
  if (!out) {
    error = path + ": cannot write the telemetry summary";
    return false;
  }
  out << to_json(summary);
  out.close();
  if (!out) {
    error = path + ": write failed";
    return false;
  }
  return true;
}

}  // namespace arkin::telemetry
