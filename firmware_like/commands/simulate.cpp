// `arkin simulate --model M --script S.toml --duration T --dt DT --out traj.csv`: the pre-computed
// simulation, written as the trajectory CSV of docs/KINEMATICS.md. A progress bar (stderr) on long runs.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "base/output_path.hpp"
#include "firmware_like/command_registry.hpp"
#include "firmware_like/commands/model_option.hpp"
#include "firmware_like/commands/number_checks.hpp"
#include "kinematics/simulation.hpp"
#include "kinematics/trajectory_csv.hpp"

namespace arkin_simulate_command {  // named: `arkin` is a unity build (CMakeLists.txt)

using namespace arkin::kinematics;

struct Options {
  arkin::cli::ModelOption model;
  std::string script;
  double duration = 0.0;  // 0: the motor script's last key time (1 s for a script without keys)
  double dt = 1e-3;
  std::string out;
  bool quiet = false;
  bool force = false;
};

// Samples written without --force: 2 million (a 6-joint arm: about 2 GB of CSV, 33 minutes at 1 kHz).
constexpr double kMaxSamples = 2e6;

int run(const Options& given) {
  Options o = given;
  const BuiltModel built = o.model.load();
  if (!built.model) {
    std::fprintf(stderr, "%s", built.error_text().c_str());
    return 1;
  }
  const RobotModel& m = *built.model;
  const LoadedScript loaded = load_simulation_script(o.script, m);
  if (!loaded.script) {
    for (const std::string& e : loaded.errors) std::fprintf(stderr, "%s\n", e.c_str());
    return 1;
  }
  if (!(o.duration > 0.0)) {
    double last = 0.0;
    for (const auto* keys : {&loaded.script->setpoints, &loaded.script->torques}) {
      if (!keys->empty()) last = std::max(last, keys->back().t);
    }
    o.duration = last > 0.0 ? last : 1.0;
  }
  // The output's size, bounded: a mistyped --dt must not fill the disk (about 40 bytes a joint a sample).
  const double samples = std::floor(o.duration / o.dt + 0.5) + 1.0;
  const double megabytes = samples * (16.0 + 40.0 * 4.0 * m.dof) * 1e-6;
  if (samples > kMaxSamples && !o.force) {
    std::fprintf(stderr,
                 "arkin simulate: --duration %g / --dt %g is %.3g samples (about %.0f MB of CSV), more than %.0f; "
                 "give a larger --dt, or --force\n",
                 o.duration, o.dt, samples, megabytes, kMaxSamples);
    return 1;
  }
  if (std::string problem = arkin::prepare_output_file(o.out, "the trajectory CSV"); !problem.empty()) {
    std::fprintf(stderr, "arkin simulate: %s\n", problem.c_str());
    return 1;
  }
  // Written next to the output and renamed at the end: a run that fails leaves no partial trajectory.
  const std::string partial = o.out + ".partial";
  std::FILE* out = std::fopen(partial.c_str(), "w");
  if (out == nullptr) {
    std::fprintf(stderr, "arkin simulate: cannot write %s\n", partial.c_str());
    return 1;
  }
  const std::string header = trajectory_header(m);
  std::fputs(header.c_str(), out);
  std::string row;
  long long rows = 0;
  const bool long_run = !o.quiet && samples >= 20000.0 && isatty(STDERR_FILENO) != 0;
  double diverged_at = -1.0;
  KinData data;
  const arkin::Status st = simulate(
      m, data, *loaded.script, o.duration, o.dt,
      [&](const TrajectorySample& s) {
        row.clear();
        append_trajectory_row(m, s, row);
        if (row.find("nan") != std::string::npos || row.find("inf") != std::string::npos) {
          diverged_at = s.t;
          return false;
        }
        ++rows;
        return std::fputs(row.c_str(), out) >= 0;
      },
      [&](double fraction) {
        if (!long_run) return;
        const int width = 40;
        const int filled = static_cast<int>(fraction * width);
        std::fprintf(stderr, "\r[%.*s%*s] %3d%%", filled, "########################################", width - filled,
                     "", static_cast<int>(std::lround(fraction * 100)));
        if (fraction >= 1.0) std::fprintf(stderr, "\n");
      });
  const bool closed = std::fclose(out) == 0;
  if (!st || diverged_at >= 0.0 || !closed) {
    std::remove(partial.c_str());
    if (diverged_at >= 0.0) {
      std::fprintf(stderr,
                   "arkin simulate: the state is not finite at t = %g s (a smaller --dt, or the model's masses and "
                   "inertias); nothing written\n",
                   diverged_at);
    } else {
      std::fprintf(stderr, "arkin simulate: %s; nothing written\n", closed ? st.message() : "write failed");
    }
    return 1;
  }
  if (std::rename(partial.c_str(), o.out.c_str()) != 0) {
    std::fprintf(stderr, "arkin simulate: cannot write %s\n", o.out.c_str());
    std::remove(partial.c_str());
    return 1;
  }
  std::printf("wrote %lld samples (%g s, %s, dt %g s) to %s\n", rows, o.duration, to_string(loaded.script->integrator),
              o.dt, o.out.c_str());
  return 0;
}

arkin::cli::Action setup(CLI::App& app) {
  auto o = std::make_shared<Options>();
  arkin::cli::add_model_options(app, o->model);
  app.add_option("--script", o->script, "simulation script (.toml)")->required()->check(CLI::ExistingFile);
  app.add_option("--duration", o->duration, "simulated time, s (default: the motor script's last key time)")
      ->check(arkin::cli::above(0));
  app.add_option("--dt", o->dt, "fixed step, s")->check(arkin::cli::above(0))->capture_default_str();
  app.add_option("--out", o->out, "trajectory CSV")->required();
  app.add_flag("--quiet", o->quiet, "no progress bar");
  app.add_flag("--force", o->force, "write more than 2 million samples");
  return [o] { return run(*o); };
}

const bool registered =
    arkin::cli::register_command({"simulate", "pre-compute a trajectory from a motor script (CSV out)", setup});

}  // namespace arkin_simulate_command
