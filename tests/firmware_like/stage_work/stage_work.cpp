// stage_work: runs every stage case of the frame pipeline (stage_cases.hpp) once unmeasured (warm-up: lazy
// symbol binding, first-touch paths) and once measured, bracketing only the measured call with callgrind client
// requests, so start-up and checking are excluded and each case gets its own dump named after it:
//
//   valgrind --tool=callgrind --collect-atstart=no --instr-atstart=no --callgrind-out-file=DIR/callgrind.out
//            stage_work --source-dir REPO
//   stage_work_check tests/firmware_like/stage_work/bounds.toml DIR
//
// Outside valgrind the client requests are no-ops and the program still checks every case's outcome and that
// the measured call made no heap allocation. Exit 1 when a case fails its check.
//
//   stage_work [--source-dir DIR] [--case NAME ...] [--list] [--no-collect] [--repeat N]
//   --no-collect  dump without collecting (a deliberately broken bracket, for the checker's own test)
//   --repeat N    run the unmeasured warm-up N times and print its mean wall time per call (information for
//                 docs/WORST_CASE.md only: never asserted, a shared machine makes it noisy)
#include <valgrind/callgrind.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "base/heap_guard.hpp"
#include "tests/firmware_like/stage_work/stage_cases.hpp"

namespace {

using arkin::stage_work::StageCase;

int usage() {
  std::fprintf(stderr, "usage: stage_work [--source-dir DIR] [--case NAME ...] [--list] [--no-collect] [--repeat N]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string source_dir = ".";
  std::vector<std::string> only;
  bool list = false, collect = true;
  int repeat = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--source-dir" && i + 1 < argc) {
      source_dir = argv[++i];
    } else if (a == "--case" && i + 1 < argc) {
      only.emplace_back(argv[++i]);
    } else if (a == "--list") {
      list = true;
    } else if (a == "--repeat" && i + 1 < argc) {
      repeat = std::atoi(argv[++i]);
      if (repeat < 1) return usage();
    } else if (a == "--no-collect") {
      collect = false;
    } else {
      return usage();
    }
  }
  if (!arkin::heap_guard::active()) {
    std::fprintf(stderr, "stage_work: the heap guard is not interposed; cannot prove the calls do not allocate\n");
    return 1;
  }
  std::string error;
  auto fixtures = arkin::stage_work::make_stage_fixtures(source_dir, &error);
  if (!fixtures) {
    std::fprintf(stderr, "stage_work: start-up failed: %s\n", error.c_str());
    return 1;
  }
  const std::vector<StageCase> cases = arkin::stage_work::make_stage_cases(*fixtures);
  for (const std::string& name : only) {
    bool known = false;
    for (const StageCase& c : cases) known = known || c.name == name;
    if (!known) {
      std::fprintf(stderr, "stage_work: no case named %s (--list shows them)\n", name.c_str());
      return 2;
    }
  }
  if (list) {
    for (const StageCase& c : cases) std::printf("%-34s %s\n", c.name.c_str(), c.what.c_str());
    return 0;
  }
  // Start-up is over: from here callgrind instruments (collection stays off until a measured call).
  CALLGRIND_START_INSTRUMENTATION;
  int failed = 0, ran = 0;
  for (const StageCase& c : cases) {
    bool selected = only.empty();
    for (const std::string& name : only) selected = selected || name == c.name;
    if (!selected) continue;
    // Warm-up, not measured (lazy symbol binding, first-touch paths); with --repeat, timed.
    std::chrono::nanoseconds elapsed{0};
    for (int k = 0; k < repeat; ++k) {
      if (c.prepare) c.prepare();
      const auto start = std::chrono::steady_clock::now();
      c.run();
      elapsed += std::chrono::steady_clock::now() - start;
    }
    if (c.prepare) c.prepare();
    arkin::heap_guard::arm();
    CALLGRIND_ZERO_STATS;
    if (collect) CALLGRIND_TOGGLE_COLLECT;
    c.run();
    if (collect) CALLGRIND_TOGGLE_COLLECT;
    CALLGRIND_DUMP_STATS_AT(c.name.c_str());
    const std::uint64_t allocations = arkin::heap_guard::thread_allocations();
    arkin::heap_guard::disarm();
    std::string problem = c.check();
    if (allocations != 0) {
      problem += (problem.empty() ? "" : "; ") + std::to_string(allocations) + " heap allocations in the measured call";
    }
    ++ran;
    if (!problem.empty()) ++failed;
    if (repeat > 1) {
      std::printf("%-34s %10.1f us per call (wall, mean of %d)\n", c.name.c_str(),
                  static_cast<double>(elapsed.count()) / 1e3 / repeat, repeat);
    }
    std::printf("%-34s %s%s\n", c.name.c_str(), problem.empty() ? "ok" : "FAILED: ", problem.c_str());
  }
  std::printf("stage_work: %d cases, %d failed%s\n", ran, failed,
              RUNNING_ON_VALGRIND ? "" : " (not under valgrind: outcomes and heap checked, nothing measured)");
  return failed == 0 ? 0 : 1;
}
