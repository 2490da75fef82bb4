#include "tests/firmware_like/stage_work/work_bounds.hpp"

#include <cstdio>
#include <limits>
#include <map>

#include "base/config/reader.hpp"

namespace arkin::stage_work {
namespace {

BoundsLoad read_bounds(const config::Reader& root) {
  WorkBounds bounds;
  root.reject_unknown_keys({"stage", "case"});
  for (const config::Reader& s : root.tables("stage")) {
    s.reject_unknown_keys({"name", "typical", "max_ratio"});
    StageBound stage{s.string("name"), s.string("typical"), s.number_in("max_ratio", 1.0, 1e6),
                     s.location_of("max_ratio")};
    if (stage.typical.rfind(stage.name + ".", 0) != 0) {
      s.error("typical", "must name a case of this stage (\"" + stage.name + ".<case>\")");
    }
    bounds.stages.push_back(std::move(stage));
  }
  for (const config::Reader& c : root.tables("case")) {
    c.reject_unknown_keys({"name", "max_instructions"});
    CaseBound bound;
    bound.name = c.string("name");
    bound.stage = bound.name.substr(0, bound.name.find('.'));
    bound.max_instructions = c.integer_in("max_instructions", 1, std::numeric_limits<std::int64_t>::max());
    bound.location = c.location_of("max_instructions");
    bool known = false;
    for (const StageBound& s : bounds.stages) known = known || s.name == bound.stage;
    if (!known) {
      c.error("name", "\"" + bound.name + "\" is not \"<stage>.<case>\" of a [[stage]] declared above");
    }
    for (const CaseBound& other : bounds.cases) {
      if (other.name == bound.name) c.error("name", "case \"" + bound.name + "\" is bounded twice");
    }
    bounds.cases.push_back(std::move(bound));
  }
  for (const StageBound& s : bounds.stages) {
    bool found = false;
    for (const CaseBound& c : bounds.cases) found = found || c.name == s.typical;
    if (!found) root.error("stage", "stage " + s.name + ": typical case \"" + s.typical + "\" has no [[case]]");
  }
  if (!root.ok()) return {std::nullopt, root.errors().text()};
  return {std::move(bounds), ""};
}

BoundsLoad from_loaded(const config::Loaded& loaded) {
  if (!loaded.reader) return {std::nullopt, loaded.error};
  return read_bounds(*loaded.reader);
}

std::string with_digits(std::int64_t v) {
  // 12345678 -> "12,345,678": counts of this size are unreadable without separators.
  std::string digits = std::to_string(v < 0 ? -v : v);
  std::string out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return v < 0 ? "-" + out : out;
}

std::string format(const char* pattern, double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, pattern, value);
  return buffer;
}

}  // namespace

BoundsLoad load_work_bounds(const std::string& path) {
  return from_loaded(config::load_file(path));
}

BoundsLoad load_work_bounds_string(const std::string& text, const std::string& display_name) {
  return from_loaded(config::load_string(text, display_name));
}

WorkCheck check_work(const WorkBounds& bounds, const std::vector<CallgrindDump>& dumps) {
  WorkCheck check;
  std::map<std::string, std::int64_t> measured;
  for (const CallgrindDump& d : dumps) {
    if (d.termination) {
      if (d.instructions != 0) {
        check.failures.push_back("program termination dump: " + with_digits(d.instructions) +
                                 " instructions collected after the last case (unbalanced "
                                 "CALLGRIND_TOGGLE_COLLECT, or not run with --collect-atstart=no)");
      }
      continue;
    }
    if (!measured.emplace(d.trigger, d.instructions).second) {
      check.failures.push_back("case " + d.trigger + ": dumped twice (" + d.file + ")");
    }
  }
  for (const auto& [name, instructions] : measured) {
    bool bounded = false;
    for (const CaseBound& c : bounds.cases) bounded = bounded || c.name == name;
    if (!bounded) {
      check.failures.push_back("case " + name + ": measured " + with_digits(instructions) +
                               " instructions but has no [[case]] bound");
    }
  }
  for (const CaseBound& c : bounds.cases) {
    const StageBound* stage = nullptr;
    for (const StageBound& s : bounds.stages) stage = s.name == c.stage ? &s : stage;
    const auto it = measured.find(c.name);
    if (it == measured.end()) {
      check.failures.push_back("case " + c.name +
                               ": no dump (the case did not run, or its "
                               "CALLGRIND_DUMP_STATS_AT is missing); bound " +
                               with_digits(c.max_instructions));
      continue;
    }
    CaseReport row;
    row.name = c.name;
    row.stage = c.stage;
    row.measured = it->second;
    row.bound = c.max_instructions;
    row.typical = stage != nullptr && stage->typical == c.name;
    row.max_ratio = stage != nullptr ? stage->max_ratio : 0.0;
    if (row.measured == 0) {
      check.failures.push_back("case " + c.name + ": measured 0 instructions, bound " +
                               with_digits(c.max_instructions) +
                               ": the measured call was not collected (bracketing broken)");
    } else if (row.measured > row.bound) {
      check.failures.push_back("case " + c.name + ": measured " + with_digits(row.measured) + " instructions > bound " +
                               with_digits(row.bound) + " (" + c.location + ")");
    }
    const auto typical = stage != nullptr ? measured.find(stage->typical) : measured.end();
    if (typical != measured.end() && typical->second > 0 && row.measured > 0) {
      row.ratio = static_cast<double>(row.measured) / static_cast<double>(typical->second);
      if (row.ratio > stage->max_ratio) {
        check.failures.push_back("case " + c.name + ": measured " + with_digits(row.measured) + " = " +
                                 format("%.2f", row.ratio) + " x typical " + stage->typical + " (" +
                                 with_digits(typical->second) + ") > max_ratio " + format("%.2f", stage->max_ratio) +
                                 " (" + stage->location + ")");
      }
    }
    check.rows.push_back(row);
  }
  return check;
}

std::string markdown_table(const WorkCheck& check) {
  std::string out =
      "| case | instructions | bound | headroom | x typical | max x typical |\n"
      "|---|---:|---:|---:|---:|---:|\n";
  for (const CaseReport& r : check.rows) {
    const double headroom = r.measured > 0 ? static_cast<double>(r.bound) / static_cast<double>(r.measured) : 0.0;
    out += "| " + r.name + (r.typical ? " (typical)" : "") + " | " + with_digits(r.measured) + " | " +
           with_digits(r.bound) + " | " + format("%.2f", headroom) + " | " + format("%.2f", r.ratio) + " | " +
           format("%.1f", r.max_ratio) + " |\n";
  }
  return out;
}

}  // namespace arkin::stage_work
