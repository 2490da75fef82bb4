// `arkin bench latency`: the realtime loop's latency on this machine. N frames of a scene
// (the demo by default) in real time, first without load, then with `stress-ng --cpu <nproc>` running; after
// each loop run, `cyclictest` (rt-tests) in the same condition measures the machine's own wake-up latency at
// the CAN period. Reports per-stage and whole-frame p50/p99/max, deadline misses, and the CAN cycle thread's
// wake-up jitter (stage can_wakeup) as a ratio to cyclictest's, as a table and as JSON (--json).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "base/output_path.hpp"
#include "firmware_like/command_registry.hpp"
#include "firmware_like/commands/demo_scene.hpp"
#include "firmware_like/commands/number_checks.hpp"
#include "firmware_like/loop/loop_runner.hpp"

namespace arkin_bench_latency_command {  // named: `arkin` is a unity build (CMakeLists.txt)

using arkin::loop::LoopNumbers;

struct BenchOptions {
  std::string scene;
  std::int64_t frames = 10000;
  std::string json;
  std::string work_dir = "out/bench_latency";
  bool no_load = false;
  int rt_priority = 80;               // frame thread; the CAN thread and cyclictest get +10
  std::int64_t cyclictest_loops = 0;  // 0: as long as the loop run, at most 15,000 wake-ups
};

// cyclictest's histogram (-h, 1 us bins): the machine's wake-up latency.
struct WakeupLatency {
  std::int64_t loops = 0, interval_us = 0;
  double p50_us = 0, p99_us = 0, max_us = 0, avg_us = 0;
  std::int64_t overflows = 0;
};

struct Condition {
  std::string name;  // "idle" or "load"
  LoopNumbers loop;
  int loop_status = 0;
  WakeupLatency cyclictest;
  double steal_percent = -1.0;  // the CPUs' time the hypervisor gave to others during the loop run; < 0: unknown
};

// The machine's CPU time so far from /proc/stat's "cpu" line: all of it and the part stolen by the hypervisor
// (a virtual machine's host running other guests), in clock ticks; false when it cannot be read.
bool read_cpu_ticks(unsigned long long* total, unsigned long long* steal) {
  std::FILE* f = std::fopen("/proc/stat", "r");
  if (f == nullptr) return false;
  unsigned long long v[8] = {};
  const int n = std::fscanf(f, "cpu %llu %llu %llu %llu %llu %llu %llu %llu", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5],
                            &v[6], &v[7]);
  std::fclose(f);
  if (n != 8) return false;
  *total = v[0] + v[1] + v[2] + v[3] + v[4] + v[5] + v[6] + v[7];
  *steal = v[7];
  return true;
}

std::string find_in_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    std::string candidate = (dir.empty() ? "." : dir) + "/" + program;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

// Starts `argv` with stdout to `out_path` (or /dev/null); -1 when it cannot start.
pid_t spawn(const std::vector<std::string>& argv, const std::string& out_path) {
  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out_path.empty() ? "/dev/null" : out_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

int wait_exit(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Parses `cyclictest -q -h N -t 1` output: "BBBBBB CCCCCC" bins, then "# Max Latencies: ...", overflows.
bool parse_cyclictest(const std::string& path, WakeupLatency& w, std::string& error) {
  std::ifstream in(path);
  std::vector<std::pair<std::int64_t, std::int64_t>> bins;
  std::int64_t total = 0;
  for (std::string line; std::getline(in, line);) {
    long long a = 0, b = 0;
    if (!line.empty() && line[0] >= '0' && line[0] <= '9' && std::sscanf(line.c_str(), "%lld %lld", &a, &b) == 2) {
      bins.emplace_back(a, b);
      total += b;
    } else if (line.rfind("# Max Latencies:", 0) == 0) {
      w.max_us = std::atof(line.c_str() + 16);
    } else if (line.rfind("# Avg Latencies:", 0) == 0) {
      w.avg_us = std::atof(line.c_str() + 16);
    } else if (line.rfind("# Histogram Overflows:", 0) == 0) {
      w.overflows = std::atoll(line.c_str() + 22);
    }
  }
  total += w.overflows;
  if (total == 0) {
    error = path + ": no cyclictest histogram in its output";
    return false;
  }
  auto percentile = [&](double q) {
    const auto wanted = static_cast<std::int64_t>(q * static_cast<double>(total) + 0.999999);
    std::int64_t seen = 0;
    for (const auto& [us, count] : bins) {
      seen += count;
      if (seen >= wanted) return static_cast<double>(us);
    }
    return w.max_us;  // in the overflow
  };
  w.p50_us = percentile(0.5);
  w.p99_us = percentile(0.99);
  return true;
}

const LoopNumbers::Stage* stage(const LoopNumbers& n, const std::string& name) {
  for (const auto& s : n.stages) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

double us(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-3;
}

double ratio(double a, double b) {
  return b > 0 ? a / b : 0.0;
}

int run_condition(const BenchOptions& o, const std::string& cyclictest, const std::string& stress_ng, Condition& c) {
  const std::string base = o.work_dir + "/" + c.name;
  pid_t stress = -1;
  const unsigned cpus = std::max(1u, std::thread::hardware_concurrency());
  if (c.name == "load") {
    // Long enough for the loop and cyclictest; stopped as soon as both are done.
    stress = spawn({stress_ng, "--cpu", std::to_string(cpus), "--timeout", "3600s", "--quiet"}, "");
    if (stress < 0) {
      std::fprintf(stderr, "arkin bench latency: cannot start %s\n", stress_ng.c_str());
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the workers are up
  }
  arkin::loop::RunOptions r;
  r.scene = o.scene;
  r.frames = o.frames;
  r.sinks = {"none"};
  r.summary = base + "_summary.json";
  r.latency_png = base + "_latency.png";
  r.quiet = true;
  r.frame_realtime.priority = o.rt_priority;
  r.can_realtime.priority = o.rt_priority == 0 ? 0 : o.rt_priority + 10;
  r.frame_realtime.lock_memory = r.can_realtime.lock_memory = o.rt_priority != 0;
  std::printf("--- %s: %lld frames of %s%s\n", c.name.c_str(), static_cast<long long>(o.frames), o.scene.c_str(),
              stress > 0 ? (" with stress-ng --cpu " + std::to_string(cpus)).c_str() : " without load");
  std::fflush(stdout);
  unsigned long long total0 = 0, steal0 = 0, total1 = 0, steal1 = 0;
  const bool ticks = read_cpu_ticks(&total0, &steal0);
  c.loop_status = arkin::loop::run_loop(r, &c.loop);
  // Some guest kernels have let the steal counter step back: no value then, rather than a wrapped one.
  if (ticks && read_cpu_ticks(&total1, &steal1) && total1 > total0 && steal1 >= steal0) {
    c.steal_percent = 100.0 * static_cast<double>(steal1 - steal0) / static_cast<double>(total1 - total0);
  }

  int status = c.loop_status == 0 ? 0 : 1;
  c.cyclictest.interval_us = c.loop.can_period_ns > 0 ? c.loop.can_period_ns / 1000 : 4000;
  // cyclictest at the loop's CAN period (4 ms without CAN), at the CAN thread's priority.
  const double loop_seconds = c.loop.fps > 0 ? static_cast<double>(c.loop.frames) / c.loop.fps : 10.0;
  c.cyclictest.loops = o.cyclictest_loops > 0
                           ? o.cyclictest_loops
                           : std::clamp<std::int64_t>(static_cast<std::int64_t>(loop_seconds * 250.0), 250, 15000);
  std::vector<std::string> args{cyclictest, "-q",
                                "-t",       "1",
                                "-i",       std::to_string(c.cyclictest.interval_us),
                                "-l",       std::to_string(c.cyclictest.loops),
                                "-h",       "20000"};
  if (o.rt_priority > 0) {
    args.insert(args.end(), {"-m", "-p", std::to_string(o.rt_priority + 10)});
  }
  const std::string out = base + "_cyclictest.txt";
  std::printf("--- %s: cyclictest -i %lld -l %lld (%.0f s)\n", c.name.c_str(),
              static_cast<long long>(c.cyclictest.interval_us), static_cast<long long>(c.cyclictest.loops),
              static_cast<double>(c.cyclictest.loops * c.cyclictest.interval_us) * 1e-6);
  std::fflush(stdout);
  const pid_t ct = spawn(args, out);
  const int ct_status = ct < 0 ? -1 : wait_exit(ct);
  std::string error;
  if (ct_status != 0) {
    std::fprintf(stderr, "arkin bench latency: %s exited with %d (without root, try --rt-priority 0)\n",
                 cyclictest.c_str(), ct_status);
    status = 1;
  } else if (!parse_cyclictest(out, c.cyclictest, error)) {
    std::fprintf(stderr, "arkin bench latency: %s\n", error.c_str());
    status = 1;
  }
  if (stress > 0) {
    kill(stress, SIGTERM);
    (void)wait_exit(stress);
  }
  return status;
}

// The steal percentage as printed: two decimals, or "-" when /proc/stat could not tell.
std::string steal_text(double percent) {
  if (percent < 0.0) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", percent);
  return buf;
}

void print_table(const std::vector<Condition>& conditions) {
  std::printf("\n%-10s %-12s %10s %10s %10s %10s\n", "condition", "stage", "p50 us", "p99 us", "p99.9 us", "max us");
  for (const Condition& c : conditions) {
    for (const auto& s : c.loop.stages) {
      std::printf("%-10s %-12s %10.1f %10.1f %10.1f %10.1f\n", c.name.c_str(), s.name.c_str(), us(s.p50_ns),
                  us(s.p99_ns), us(s.p999_ns), us(s.max_ns));
    }
    const WakeupLatency& w = c.cyclictest;
    std::printf("%-10s %-12s %10.1f %10.1f %10s %10.1f\n", c.name.c_str(), "cyclictest", w.p50_us, w.p99_us, "-",
                w.max_us);
  }
  std::printf("\n%-10s %8s %10s %8s %12s %14s %14s %8s\n", "condition", "frames", "misses", "dropped", "allocations",
              "wakeup/ct p99", "wakeup/ct max", "steal %");
  for (const Condition& c : conditions) {
    const LoopNumbers::Stage* w = stage(c.loop, "can_wakeup");
    std::printf("%-10s %8llu %10llu %8llu %12llu %14.2f %14.2f %8s\n", c.name.c_str(),
                static_cast<unsigned long long>(c.loop.frames), static_cast<unsigned long long>(c.loop.deadline_misses),
                static_cast<unsigned long long>(c.loop.frames_dropped),
                static_cast<unsigned long long>(c.loop.allocations_after_freeze),
                w ? ratio(us(w->p99_ns), c.cyclictest.p99_us) : 0.0,
                w ? ratio(us(w->max_ns), c.cyclictest.max_us) : 0.0, steal_text(c.steal_percent).c_str());
  }
}

bool write_json(const std::string& path, const BenchOptions& o, const std::vector<Condition>& conditions,
                std::string& error) {
  error = arkin::prepare_output_file(path, "the bench report");
  if (!error.empty()) return false;
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    error = "cannot write " + path;
    return false;
  }
  std::fprintf(f, "{\n  \"scene\": \"%s\",\n  \"frames\": %lld,\n  \"cpus\": %u,\n  \"conditions\": {", o.scene.c_str(),
               static_cast<long long>(o.frames), std::thread::hardware_concurrency());
  for (std::size_t i = 0; i < conditions.size(); ++i) {
    const Condition& c = conditions[i];
    const WakeupLatency& w = c.cyclictest;
    std::fprintf(f,
                 "%s\n    \"%s\": {\n      \"frames\": %llu, \"deadline_misses\": %llu, \"frames_dropped\": %llu, "
                 "\"allocations_after_freeze\": %llu, \"loop_exit\": %d, \"width\": %d, \"height\": %d, \"fps\": %g,\n"
                 "      \"stages\": {",
                 i ? "," : "", c.name.c_str(), static_cast<unsigned long long>(c.loop.frames),
                 static_cast<unsigned long long>(c.loop.deadline_misses),
                 static_cast<unsigned long long>(c.loop.frames_dropped),
                 static_cast<unsigned long long>(c.loop.allocations_after_freeze), c.loop_status, c.loop.width,
                 c.loop.height, c.loop.fps);
    for (std::size_t k = 0; k < c.loop.stages.size(); ++k) {
      const auto& s = c.loop.stages[k];
      std::fprintf(f,
                   "%s\n        \"%s\": {\"p50_us\": %.1f, \"p99_us\": %.1f, \"p999_us\": %.1f, \"max_us\": %.1f, "
                   "\"count\": %llu}",
                   k ? "," : "", s.name.c_str(), us(s.p50_ns), us(s.p99_ns), us(s.p999_ns), us(s.max_ns),
                   static_cast<unsigned long long>(s.count));
    }
    const LoopNumbers::Stage* wake = stage(c.loop, "can_wakeup");
    std::fprintf(f,
                 "\n      },\n      \"cyclictest\": {\"interval_us\": %lld, \"loops\": %lld, \"p50_us\": %.1f, "
                 "\"p99_us\": %.1f, \"max_us\": %.1f, \"avg_us\": %.1f, \"overflows\": %lld},\n"
                 "      \"can_wakeup_ratio\": {\"p99\": %.3f, \"max\": %.3f}, \"steal_percent\": %s\n    }",
                 static_cast<long long>(w.interval_us), static_cast<long long>(w.loops), w.p50_us, w.p99_us, w.max_us,
                 w.avg_us, static_cast<long long>(w.overflows), wake ? ratio(us(wake->p99_ns), w.p99_us) : 0.0,
                 wake ? ratio(us(wake->max_ns), w.max_us) : 0.0,
                 c.steal_percent < 0.0 ? "null" : steal_text(c.steal_percent).c_str());
  }
  std::fprintf(f, "\n  }\n}\n");
  const bool ok = std::fclose(f) == 0;
  if (!ok) error = "cannot write " + path;
  return ok;
}

arkin::cli::Action setup(CLI::App& app) {
  auto o = std::make_shared<BenchOptions>();
  o->scene = arkin::cli::demo_scene_path();
  app.add_option("--scene", o->scene, "scene file")->capture_default_str();
  app.add_option("--frames", o->frames, "frames per condition")->check(arkin::cli::above(0))->capture_default_str();
  app.add_option("--json", o->json, "write the results as JSON");
  app.add_option("--work-dir", o->work_dir, "summaries, latency PNGs and cyclictest output")->capture_default_str();
  app.add_flag("--no-load", o->no_load, "only the run without stress-ng");
  app.add_option("--rt-priority", o->rt_priority, "SCHED_FIFO priority of the frame thread (0: none)")
      ->check(arkin::cli::between(0, 89))
      ->capture_default_str();
  app.add_option("--cyclictest-loops", o->cyclictest_loops, "cyclictest wake-ups (default: the loop run's length)");
  return [o] {
    const std::string cyclictest = find_in_path("cyclictest");
    const std::string stress_ng = o->no_load ? std::string() : find_in_path("stress-ng");
    if (cyclictest.empty()) {
      std::fprintf(stderr, "arkin bench latency: cyclictest not found in PATH (Debian package rt-tests)\n");
      return 1;
    }
    if (!o->no_load && stress_ng.empty()) {
      std::fprintf(stderr,
                   "arkin bench latency: stress-ng not found in PATH (Debian package stress-ng); "
                   "--no-load runs without it\n");
      return 1;
    }
    if (!o->json.empty()) {
      if (std::string problem = arkin::prepare_output_file(o->json, "the bench report"); !problem.empty()) {
        std::fprintf(stderr, "arkin bench latency: %s\n", problem.c_str());
        return 1;
      }
    }
    std::vector<Condition> conditions;
    conditions.push_back({"idle", {}, 0, {}});
    if (!o->no_load) conditions.push_back({"load", {}, 0, {}});
    int status = 0;
    for (Condition& c : conditions) {
      if (run_condition(*o, cyclictest, stress_ng, c) != 0) status = 1;
    }
    print_table(conditions);
    std::string error;
    if (!o->json.empty()) {
      if (!write_json(o->json, *o, conditions, error)) {
        std::fprintf(stderr, "arkin bench latency: %s\n", error.c_str());
        return 1;
      }
      std::printf("wrote %s\n", o->json.c_str());
    }
    return status;
  };
}

// A nested command: `arkin bench latency`.
arkin::cli::Action setup_bench(CLI::App& app) {
  app.require_subcommand(1);
  CLI::App* latency = app.add_subcommand("latency", "the loop's latency with and without load, against cyclictest");
  auto action = std::make_shared<arkin::cli::Action>(setup(*latency));
  return [action] { return (*action)(); };
}

const bool registered =
    arkin::cli::register_command({"bench", "benchmarks on this machine: `arkin bench latency`", setup_bench});

}  // namespace arkin_bench_latency_command
