// stage_work_check: checks the callgrind dumps of one stage_work run against bounds.toml and prints the table
// of measured instructions (markdown, for docs/WORST_CASE.md). Exit 1 with one line per failure (case,
// measured, bound) when a bound or ratio is exceeded, a bounded case has no dump or a zero count, or a dump
// has no bound.
//
//   stage_work_check BOUNDS.toml DUMP_DIR [PREFIX]     (PREFIX default: callgrind.out)
#include <cstdio>
#include <string>

#include "tests/firmware_like/stage_work/work_bounds.hpp"

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::fprintf(stderr, "usage: stage_work_check BOUNDS.toml DUMP_DIR [PREFIX]\n");
    return 2;
  }
  const arkin::stage_work::BoundsLoad bounds = arkin::stage_work::load_work_bounds(argv[1]);
  if (!bounds.bounds) {
    std::fprintf(stderr, "%s\n", bounds.error.c_str());
    return 2;
  }
  std::string error;
  const auto dumps = arkin::stage_work::read_callgrind_dumps(argv[2], argc == 4 ? argv[3] : "callgrind.out", &error);
  if (!error.empty()) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 2;
  }
  const arkin::stage_work::WorkCheck check = arkin::stage_work::check_work(*bounds.bounds, dumps);
  std::printf("%s", arkin::stage_work::markdown_table(check).c_str());
  for (const std::string& f : check.failures) std::printf("FAIL %s\n", f.c_str());
  std::printf("stage_work_check: %zu dumps, %zu cases checked, %zu failures\n", dumps.size(), check.rows.size(),
              check.failures.size());
  return check.ok() ? 0 : 1;
}
