// Solve rates and step counts of the numerical IK (no reference library, no timing: deterministic counts).
//
//   ik_rates [--cap N] [--no-table] [--arm-seed S]   (run from the repository root: it reads models/*.toml)
//
// - general 6R arms: 20 arms (arm_tables.hpp, generator seed S, default 77 = kinematics_bench's) x 500 targets,
//   FK of in-limit q, seed mid-limits;
// - shipped arms: 10,000 targets from mid-limits, two target sets (2024 = kinematics_bench's UR5 / PUMA 560 protocol,
//   and 7);
// - tracking: 5,000 targets 0.02 rad (each joint, uniform) from the seed, seed = the previous solution's q;
// - the capped solve: a target 2 m away, its attempts.
// --cap N: the trial-step budget (NumericalIkOptions::max_iterations, default 240); --no-table: every model's seed
// table removed (restarts in Halton order).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/ik_numerical.hpp"
#include "kinematics/model_toml.hpp"
#include "tests/kinematics/arm_tables.hpp"
#include "tests/kinematics/random_configurations.hpp"

namespace {

using namespace arkin;
using namespace arkin::kinematics;
using arkin::kinematics::testing::Random;

bool g_no_table = false;

RobotModel prepared(RobotModel m) {
  if (g_no_table) m.ik_seeds.reset();
  return m;
}

RobotModel shipped(const std::string& name) {
  BuiltModel built = load_model("models/" + name + ".toml");
  if (!built.model) {
    std::fprintf(stderr, "%s", built.error_text().c_str());
    std::exit(1);
  }
  return prepared(*built.model);
}

bool verified(const RobotModel& m, KinData& data, const IkResult& r, const Pose3& target) {
  if (!r.ok() || !r.q.allFinite()) return false;
  for (int i = 0; i < m.dof; ++i) {
    const DofLimits& l = m.dof_limits[static_cast<std::size_t>(i)];
    if (r.q[i] < l.lower - 1e-12 || r.q[i] > l.upper + 1e-12) return false;
  }
  const Pose3 T = tool_pose(m, data, r.q);
  return translation_distance(T, target) < 1e-5 && rotation_error_rad(T.R, target.R) < 1e-5;
}

void general_arms(const NumericalIkOptions& o, std::uint64_t arm_seed) {
  Random arms(arm_seed);
  int solved = 0, total = 0, max_attempts = 0;
  long steps = 0;
  std::vector<double> failed_mm;
  for (int a = 0; a < 20; ++a) {
    const BuiltModel built =
        load_model_string(arkin::kinematics::testing::general_6r_toml(arms, "general_6r_" + std::to_string(a),
                                                                      170.0 * 3.141592653589793 / 180.0),
                          "6r", "");
    const RobotModel m = prepared(*built.model);
    IkWorkspace ws;
    KinData check;
    Random random(100 + static_cast<std::uint64_t>(a));
    for (int t = 0; t < 500; ++t) {
      const Pose3 target = tool_pose(m, check, random.within_limits(m));
      const IkResult r = solve_numerical(m, ws, target, m.mid_limits(), o);
      ++total;
      steps += r.iterations;
      max_attempts = std::max(max_attempts, r.attempts);
      if (verified(m, check, r, target)) {
        ++solved;
      } else {
        failed_mm.push_back(1e3 * r.position_error_m);
      }
    }
  }
  std::sort(failed_mm.begin(), failed_mm.end());
  std::printf("| general 6R, 20 x 500 (arms %llu) | %6.2f %% | %6.1f | %3d | %5.2f |\n",
              static_cast<unsigned long long>(arm_seed), 100.0 * solved / total, static_cast<double>(steps) / total,
              max_attempts, failed_mm.empty() ? 0.0 : failed_mm[failed_mm.size() / 2]);
}

void shipped_arms(const NumericalIkOptions& o) {
  for (const char* name : {"ur5", "puma560", "panda", "seed_arm"}) {
    const RobotModel m = shipped(name);
    for (const std::uint64_t set : {2024u, 7u}) {
      Random random(set);
      KinData data;
      IkWorkspace ws;
      int solved = 0, max_attempts = 0;
      long steps = 0;
      const int n = 10000;
      for (int i = 0; i < n; ++i) {
        const Pose3 target = tool_pose(m, data, random.within_limits(m));
        const IkResult r = solve_numerical(m, ws, target, m.mid_limits(), o);
        solved += verified(m, data, r, target) ? 1 : 0;
        steps += r.iterations;
        max_attempts = std::max(max_attempts, r.attempts);
      }
      std::printf("| %s, 10,000 (set %llu) | %6.2f %% | %6.2f | %3d | |\n", name, static_cast<unsigned long long>(set),
                  100.0 * solved / n, static_cast<double>(steps) / n, max_attempts);
    }
  }
}

void tracking(const NumericalIkOptions& o) {
  for (const char* name : {"ur5", "puma560", "panda", "seed_arm"}) {
    const RobotModel m = shipped(name);
    Random random(11);
    KinData data;
    IkWorkspace ws;
    int solved = 0;
    long steps = 0;
    const int n = 5000;
    for (int i = 0; i < n; ++i) {
      const JointVector q = random.within_limits(m);
      JointVector moved = q;
      for (int j = 0; j < m.dof; ++j) {
        const DofLimits& l = m.dof_limits[static_cast<std::size_t>(j)];
        moved[j] = std::clamp(q[j] + random.uniform(-0.02, 0.02), l.lower, l.upper);
      }
      const Pose3 target = tool_pose(m, data, moved);
      const IkResult r = solve_numerical(m, ws, target, q, o);
      solved += verified(m, data, r, target) ? 1 : 0;
      steps += r.iterations;
    }
    std::printf("| %s tracking, 5,000 | %6.2f %% | %6.3f | | |\n", name, 100.0 * solved / n,
                static_cast<double>(steps) / n);
  }
}

void capped(const NumericalIkOptions& o) {
  for (const char* name : {"ur5", "puma560", "panda", "seed_arm"}) {
    const RobotModel m = shipped(name);
    IkWorkspace ws;
    const IkResult r = solve_numerical(m, ws, Pose3::translation(Eigen::Vector3d(2.0, 0.0, 0.5)), m.mid_limits(), o);
    std::printf("| %s, target 2 m away | %s | %d | %d | |\n", name, r.ok() ? "ok" : "not converged", r.iterations,
                r.attempts);
  }
}

}  // namespace

int main(int argc, char** argv) {
  NumericalIkOptions options;
  std::uint64_t arm_seed = 77;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--cap") == 0 && i + 1 < argc) {
      options.max_iterations = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--no-table") == 0) {
      g_no_table = true;
    } else if (std::strcmp(argv[i], "--arm-seed") == 0 && i + 1 < argc) {
      arm_seed = std::strtoull(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr, "usage: ik_rates [--cap N] [--no-table] [--arm-seed S]\n");
      return 2;
    }
  }
  std::printf("## Numerical IK: cap %d trial steps%s\n\n", options.max_iterations, g_no_table ? ", no seed table" : "");
  std::printf("| targets | solved | mean steps | max attempts | failed: median mm |\n|---|---|---|---|---|\n");
  general_arms(options, arm_seed);
  shipped_arms(options);
  tracking(options);
  std::printf("\n| capped solve | status | steps | attempts | |\n|---|---|---|---|---|\n");
  capped(options);
  return 0;
}
