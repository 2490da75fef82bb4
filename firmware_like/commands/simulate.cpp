// `arkin simulate --model M --script S.toml --duration T --dt DT --out traj.csv`: the pre-computed
// simulation, written as the trajectory CSV of docs/KINEMATICS.md. A progress bar (stderr) on long runs.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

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
  double duration = 1.0;
  double dt = 1e-3;
  std::string out;
  bool quiet = false;
};

int run(const Options& o) {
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
  std::FILE* out = std::fopen(o.out.c_str(), "w");
  if (out == nullptr) {
    std::fprintf(stderr, "%s: cannot write\n", o.out.c_str());
    return 1;
  }
  const std::string header = trajectory_header(m);
  std::fputs(header.c_str(), out);
  std::string row;
  long long rows = 0;
  const bool long_run = !o.quiet && o.duration / o.dt >= 20000.0;
  KinData data;
  const arkin::Status st = simulate(
      m, data, *loaded.script, o.duration, o.dt,
      [&](const TrajectorySample& s) {
        row.clear();
        append_trajectory_row(m, s, row);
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
  std::fclose(out);
  if (!st) {
    std::fprintf(stderr, "arkin simulate: %s\n", st.message());
    return 1;
  }
  std::printf("wrote %lld samples (%s, dt %g s) to %s\n", rows, to_string(loaded.script->integrator), o.dt,
              o.out.c_str());
  return 0;
}

arkin::cli::Action setup(CLI::App& app) {
  auto o = std::make_shared<Options>();
  arkin::cli::add_model_options(app, o->model);
  app.add_option("--script", o->script, "simulation script (.toml)")->required()->check(CLI::ExistingFile);
  app.add_option("--duration", o->duration, "simulated time, s")->check(arkin::cli::above(0));
  app.add_option("--dt", o->dt, "fixed step, s")->check(arkin::cli::above(0));
  app.add_option("--out", o->out, "trajectory CSV")->required();
  app.add_flag("--quiet", o->quiet, "no progress bar");
  return [o] { return run(*o); };
}

const bool registered =
    arkin::cli::register_command({"simulate", "pre-compute a trajectory from a motor script (CSV out)", setup});

}  // namespace arkin_simulate_command
