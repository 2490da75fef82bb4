// Documented bounds on the work (instructions) of each pipeline stage, and the check of measured callgrind dumps
// against them.
//
// The bounds file (bounds.toml beside this header) has one [[stage]] per stage (its typical case and the largest
// allowed ratio of any of its cases to that typical case) and one [[case]] per measured case, named
// "<stage>.<case>", with its absolute max_instructions. Every bounded case must have exactly one dump with a
// non-zero count, every dump must be bounded, and the program-termination dump must be empty (balanced
// collection toggles): a broken bracket fails loudly instead of passing with nothing measured.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tests/firmware_like/stage_work/callgrind_dump.hpp"

namespace arkin::stage_work {

struct StageBound {
  std::string name;     // "detect"
  std::string typical;  // the case the ratios are taken against, "detect.typical"
  double max_ratio = 1.0;
  std::string location;  // "bounds.toml:12" of max_ratio
};

struct CaseBound {
  std::string name;   // "detect.marker_cap"
  std::string stage;  // the part before the first '.'
  std::int64_t max_instructions = 0;
  std::string location;  // "bounds.toml:40" of max_instructions
};

struct WorkBounds {
  std::vector<StageBound> stages;
  std::vector<CaseBound> cases;
};

struct BoundsLoad {
  std::optional<WorkBounds> bounds;
  std::string error;  // every problem, "file:line: key: problem", one per line
};
BoundsLoad load_work_bounds(const std::string& path);
BoundsLoad load_work_bounds_string(const std::string& text, const std::string& display_name);

struct CaseReport {
  std::string name;
  std::string stage;
  std::int64_t measured = 0;
  std::int64_t bound = 0;
  bool typical = false;
  double ratio = 0.0;      // measured / the stage's typical measured (1 for the typical case; 0 if unknown)
  double max_ratio = 0.0;  // the stage's
};

struct WorkCheck {
  std::vector<CaseReport> rows;       // in bounds-file order
  std::vector<std::string> failures;  // each names the case, the measured value and the bound
  [[nodiscard]] bool ok() const { return failures.empty(); }
};

WorkCheck check_work(const WorkBounds& bounds, const std::vector<CallgrindDump>& dumps);

// | case | instructions | bound | headroom | ratio to typical | max ratio | rows, for docs/WORST_CASE.md.
std::string markdown_table(const WorkCheck& check);

}  // namespace arkin::stage_work
