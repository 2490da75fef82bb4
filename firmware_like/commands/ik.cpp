// `arkin ik --model M [--method closed|dls|auto] [--seed q...] x y z qw qx qy qz`, and
// `arkin ik --model M --batch targets.csv --out solutions.csv` (formats: docs/KINEMATICS.md).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "base/output_path.hpp"
#include "firmware_like/command_registry.hpp"
#include "firmware_like/commands/model_option.hpp"
#include "kinematics/ik_closed_form.hpp"
#include "kinematics/ik_numerical.hpp"

namespace arkin_ik_command {  // named: `arkin` is a unity build (CMakeLists.txt)

using namespace arkin::kinematics;

struct Options {
  arkin::cli::ModelOption model;
  std::string method = "auto";
  std::vector<double> seed;
  std::vector<double> target;
  std::string batch;
  std::string out;
};

struct Solver {
  const RobotModel& model;
  bool closed;
  IkWorkspace ws;
  IkResult solve(const arkin::Pose3& target, const JointVector& seed, double& microseconds) {
    const auto start = std::chrono::steady_clock::now();
    IkResult r = closed ? solve_closed_form(model, ws, target, seed) : solve_numerical(model, ws, target, seed);
    microseconds = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    return r;
  }
};

arkin::Pose3 pose_of(const double* v) {
  return arkin::Pose3::from_quaternion(Eigen::Vector3d(v[0], v[1], v[2]), Eigen::Quaterniond(v[3], v[4], v[5], v[6]));
}

bool valid_quaternion(const double* v) {
  const double n = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
  return std::isfinite(n) && std::abs(n - 1.0) < 1e-6;
}

int run_batch(const Options& o, Solver& solver) {
  const RobotModel& m = solver.model;
  std::ifstream in(o.batch);
  if (!in) {
    std::fprintf(stderr, "%s: cannot open file\n", o.batch.c_str());
    return 1;
  }
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) header.push_back(c);
  }
  const char* required[7] = {"x", "y", "z", "qw", "qx", "qy", "qz"};
  for (std::size_t i = 0; i < 7; ++i) {
    if (i >= header.size() || header[i] != required[i]) {
      std::fprintf(stderr, "%s:1: expected the header x,y,z,qw,qx,qy,qz[,q1..q%d]\n", o.batch.c_str(), m.dof);
      return 1;
    }
  }
  const bool has_seed = header.size() >= 7 + static_cast<std::size_t>(m.dof);
  if (!o.out.empty()) {
    if (std::string problem = arkin::prepare_output_file(o.out, "the solutions CSV"); !problem.empty()) {
      std::fprintf(stderr, "arkin ik: %s\n", problem.c_str());
      return 1;
    }
  }
  std::FILE* out = o.out.empty() ? stdout : std::fopen(o.out.c_str(), "w");
  if (out == nullptr) {
    std::fprintf(stderr, "%s: cannot write\n", o.out.c_str());
    return 1;
  }
  std::fprintf(out, "status");
  for (int i = 1; i <= m.dof; ++i) std::fprintf(out, ",q%d", i);
  std::fprintf(out, ",pos_err_m,rot_err_rad,us\n");
  JointVector previous = m.mid_limits();
  int line_number = 1, solved = 0, rows = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    if (line.back() == '\r') line.pop_back();
    std::vector<double> v;
    std::stringstream ss(line);
    std::string bad_field;
    for (std::string c; std::getline(ss, c, ',');) {
      // A field is a number (spaces around it allowed) or the line is an input error: a typo must not pass
      // as a target that could not be reached.
      const std::size_t first = c.find_first_not_of(" \t"), last = c.find_last_not_of(" \t");
      const std::string field = first == std::string::npos ? "" : c.substr(first, last - first + 1);
      char* end = nullptr;
      const double value = std::strtod(field.c_str(), &end);
      if (field.empty() || end != field.c_str() + field.size() || !std::isfinite(value)) {
        if (bad_field.empty()) {
          bad_field = "field " + std::to_string(v.size() + 1) + " (" +
                      (v.size() < header.size() ? header[v.size()] : std::string("extra")) + ") '" +
                      field.substr(0, 40) + "' is not a finite number";
        }
      }
      v.push_back(value);
    }
    const std::size_t expected = has_seed ? 7u + static_cast<std::size_t>(m.dof) : 7u;
    if (!bad_field.empty() || v.size() < expected) {
      std::fprintf(
          stderr, "%s:%d: %s\n", o.batch.c_str(), line_number,
          !bad_field.empty()
              ? bad_field.c_str()
              : ("expected " + std::to_string(expected) + " numbers, got " + std::to_string(v.size())).c_str());
      if (out != stdout) {
        std::fclose(out);
        std::remove(o.out.c_str());
      }
      return 1;
    }
    JointVector seed = previous;  // without seed columns: the previous solution (paths stay on one branch)
    if (has_seed) {
      for (int i = 0; i < m.dof; ++i) seed[i] = v[7 + static_cast<std::size_t>(i)];
    }
    double us = 0.0;
    arkin::Pose3 target = pose_of(v.data());
    if (!valid_quaternion(v.data())) target.t.x() = NAN;  // reported as invalid_target
    const IkResult r = solver.solve(target, seed, us);
    ++rows;
    if (r.ok()) {
      ++solved;
      previous = r.q;
    }
    std::fprintf(out, "%s", to_string(r.status));
    for (int i = 0; i < m.dof; ++i) std::fprintf(out, ",%.17g", r.q[i]);
    std::fprintf(out, ",%.3e,%.3e,%.3f\n", r.position_error_m, r.rotation_error_rad, us);
  }
  if (out != stdout) std::fclose(out);
  std::fprintf(stderr, "arkin ik: %d of %d targets solved (%s)\n", solved, rows, solver.closed ? "closed form" : "dls");
  return solved == rows ? 0 : 3;  // as a single target: 3 = not every target solved
}

int run(const Options& o) {
  const BuiltModel built = o.model.load();
  if (!built.model) {
    std::fprintf(stderr, "%s", built.error_text().c_str());
    return 1;
  }
  const RobotModel& m = *built.model;
  const bool has_closed = m.closed_form != ClosedFormKind::kNone;
  if (o.method == "closed" && !has_closed) {
    std::fprintf(stderr, "arkin ik: %s has no closed-form structure; use --method dls\n", o.model.path.c_str());
    return 1;
  }
  Solver solver{m, o.method == "closed" || (o.method == "auto" && has_closed), {}};
  if (!o.batch.empty()) return run_batch(o, solver);
  if (o.target.size() != 7) {
    std::fprintf(stderr, "arkin ik: expected a target x y z qw qx qy qz (or --batch)\n");
    return 1;
  }
  if (!valid_quaternion(o.target.data())) {
    std::fprintf(stderr, "arkin ik: the quaternion qw qx qy qz must have unit norm\n");
    return 1;
  }
  JointVector seed = m.mid_limits();
  if (!o.seed.empty()) {
    if (static_cast<int>(o.seed.size()) != m.dof) {
      std::fprintf(stderr, "arkin ik: --seed needs %d values\n", m.dof);
      return 1;
    }
    for (int i = 0; i < m.dof; ++i) seed[i] = o.seed[static_cast<std::size_t>(i)];
  }
  double us = 0.0;
  const IkResult r = solver.solve(pose_of(o.target.data()), seed, us);
  if (solver.closed) {
    std::printf("status %s\nmethod closed (%s)\nq", to_string(r.status), to_string(m.closed_form));
  } else {
    std::printf("status %s\nmethod dls\nq", to_string(r.status));
  }
  for (int i = 0; i < m.dof; ++i) std::printf(" %.9f", r.q[i]);
  std::printf("\npos_err_m %.3e\nrot_err_rad %.3e\n", r.position_error_m, r.rotation_error_rad);
  if (solver.closed) {
    std::printf("branch %u (%s), %d branches within limits\n", r.branch, branch_name(r.branch), r.branches_valid);
    if (r.singularity != kSingularNone) {
      std::printf("singular%s%s%s\n", (r.singularity & kSingularWrist) != 0 ? " wrist" : "",
                  (r.singularity & kSingularShoulder) != 0 ? " shoulder" : "",
                  (r.singularity & kSingularElbow) != 0 ? " elbow" : "");
    }
  } else {
    std::printf("iterations %d attempts %d\n", r.iterations, r.attempts);
  }
  std::printf("us %.3f\n", us);
  return r.ok() ? 0 : 3;
}

arkin::cli::Action setup(CLI::App& app) {
  auto options = std::make_shared<Options>();
  arkin::cli::add_model_options(app, options->model);
  app.add_option("--method", options->method, "closed, dls or auto (closed form when the model has one)")
      ->check(CLI::IsMember({"closed", "dls", "auto"}));
  app.add_option("--seed", options->seed, "seed / previous solution q1..qn (default mid-limits)")->expected(1, 8);
  app.add_option("--batch", options->batch, "targets CSV: x,y,z,qw,qx,qy,qz[,q1..qn]")->check(CLI::ExistingFile);
  app.add_option("--out", options->out, "solutions CSV (default stdout): status,q1..qn,pos_err_m,rot_err_rad,us");
  app.add_option("target", options->target, "x y z (m) qw qx qy qz (unit quaternion), base frame");
  return [options] { return run(*options); };
}

const bool registered = arkin::cli::register_command(
    {"ik", "inverse kinematics of a tool pose (closed form or damped least squares)", setup});

}  // namespace arkin_ik_command
