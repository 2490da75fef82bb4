// Side-by-side benchmark of the kinematics module against KDL and MuJoCo, one run, one core.
//
// IK, TRAC-IK's protocol: N joint vectors uniform within the limits (fixed seed), FK -> target, seed at
// mid-limits, success = the returned q reaches the target within 1e-5 m and 1e-5 rad (checked by our FK)
// and lies within the limits. Solvers: our closed form, our numerical IK (default budget), KDL
// ChainIkSolverPos_NR_JL (100 iterations, eps 1e-5) and KDL ChainIkSolverPos_LMA (eps 1e-5, default 500).
// Dynamics on UR5: RNEA, CRBA, ABA, one RK4 step vs KDL ChainIdSolver_RNE / ChainDynParam::JntToMass and
// MuJoCo mj_rne / mj_forward (a model built from the same parameters, MJCF written below).
//
// Usage: kinematics_bench [targets=10000]   (run from the repository root: it reads models/*.toml)
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "kinematics/dynamics.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/ik_closed_form.hpp"
#include "kinematics/ik_numerical.hpp"
#include "kinematics/integrators.hpp"
#include "kinematics/model_toml.hpp"
#include "tests/kinematics/arm_tables.hpp"
#include "tests/kinematics/kdl_from_model.hpp"
#include "tests/kinematics/random_configurations.hpp"

namespace {

using namespace arkin;
using namespace arkin::kinematics;
using Clock = std::chrono::steady_clock;
using arkin::kinematics::testing::general_6r_toml;
using arkin::kinematics::testing::Random;

RobotModel shipped(const std::string& name) {
  BuiltModel built = load_model("models/" + name + ".toml");
  if (!built.model) {
    std::fprintf(stderr, "%s", built.error_text().c_str());
    std::exit(1);
  }
  return *built.model;
}

struct Stats {
  int solved = 0;
  int total = 0;
  std::vector<double> us;
  void print(const char* arm, const char* solver) {
    std::sort(us.begin(), us.end());
    double sum = 0;
    for (double u : us) sum += u;
    std::printf("| %-8s | %-26s | %7.2f %% | %9.2f | %9.2f | %9.2f |\n", arm, solver, 100.0 * solved / total,
                sum / static_cast<double>(us.size()), us[us.size() / 2], us.back());
  }
};

KDL::JntArray to_kdl(const JointVector& q) {
  KDL::JntArray out(static_cast<unsigned>(q.size()));
  for (int i = 0; i < q.size(); ++i) out(static_cast<unsigned>(i)) = q[i];
  return out;
}
JointVector from_kdl(const KDL::JntArray& q) {
  JointVector out(static_cast<int>(q.rows()));
  for (int i = 0; i < out.size(); ++i) out[i] = q(static_cast<unsigned>(i));
  return out;
}

bool verified(const RobotModel& m, KinData& data, const JointVector& q, const Pose3& target, double tol) {
  if (!q.allFinite()) return false;
  for (int i = 0; i < m.dof; ++i) {
    const DofLimits& l = m.dof_limits[static_cast<std::size_t>(i)];
    if (q[i] < l.lower - 1e-12 || q[i] > l.upper + 1e-12) return false;
  }
  const Pose3 T = tool_pose(m, data, q);
  return translation_distance(T, target) < tol && rotation_error_rad(T.R, target.R) < tol;
}

void ik_protocol(const char* name, int n) {
  const RobotModel m = shipped(name);
  arkin::kinematics::testing::Random random(2024);
  std::vector<JointVector> qs;
  std::vector<Pose3> targets;
  KinData data;
  for (int i = 0; i < n; ++i) {
    qs.push_back(random.within_limits(m));
    targets.push_back(tool_pose(m, data, qs.back()));
  }
  const JointVector seed = m.mid_limits();
  IkWorkspace ws;
  Stats closed, numerical, nr_jl, lma;
  closed.total = numerical.total = nr_jl.total = lma.total = n;
  double worst_branch_error = 0.0;
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    const IkResult r = solve_closed_form(m, ws, targets[static_cast<std::size_t>(i)], seed);
    closed.us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    closed.solved += r.ok() && verified(m, data, r.q, targets[static_cast<std::size_t>(i)], 1e-5) ? 1 : 0;
    for (const IkBranch& b : ws.branches) {  // every branch is checked by FK, not only the chosen one
      if (!b.exact) continue;
      const Pose3 T = tool_pose(m, data, b.q);
      worst_branch_error = std::max({worst_branch_error, translation_distance(T, targets[static_cast<std::size_t>(i)]),
                                     rotation_error_rad(T.R, targets[static_cast<std::size_t>(i)].R)});
    }
  }
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    const IkResult r = solve_numerical(m, ws, targets[static_cast<std::size_t>(i)], seed);
    numerical.us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    numerical.solved += r.ok() && verified(m, data, r.q, targets[static_cast<std::size_t>(i)], 1e-5) ? 1 : 0;
  }
  const KDL::Chain chain = arkin::kinematics::testing::kdl_chain(m);
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainIkSolverVel_pinv vel(chain);
  KDL::ChainIkSolverPos_NR_JL nr(chain, to_kdl(m.lower()), to_kdl(m.upper()), fk, vel, 100, 1e-5);
  Eigen::Matrix<double, 6, 1> L;
  L.setOnes();
  KDL::ChainIkSolverPos_LMA lm(chain, L, 1e-5);
  KDL::JntArray out(static_cast<unsigned>(m.dof));
  const KDL::JntArray kdl_seed = to_kdl(seed);
  for (int i = 0; i < n; ++i) {
    const KDL::Frame F = arkin::kinematics::testing::to_kdl(targets[static_cast<std::size_t>(i)]);
    auto t0 = Clock::now();
    int rc = nr.CartToJnt(kdl_seed, F, out);
    nr_jl.us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    nr_jl.solved += rc >= 0 && verified(m, data, from_kdl(out), targets[static_cast<std::size_t>(i)], 1e-5) ? 1 : 0;
    t0 = Clock::now();
    rc = lm.CartToJnt(kdl_seed, F, out);
    lma.us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    lma.solved += rc >= 0 && verified(m, data, from_kdl(out), targets[static_cast<std::size_t>(i)], 1e-5) ? 1 : 0;
  }
  // The closed form's worst input: each target timed 5 more times in separate passes, its best kept. A pause of
  // the VM lands in one pass, not in all five, so the max over targets is the slowest input's own time.
  std::vector<double> closed_best(static_cast<std::size_t>(n), INFINITY);
  for (int pass = 0; pass < 5; ++pass) {
    for (int i = 0; i < n; ++i) {
      const auto t0 = Clock::now();
      (void)solve_closed_form(m, ws, targets[static_cast<std::size_t>(i)], seed);
      const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
      closed_best[static_cast<std::size_t>(i)] = std::min(closed_best[static_cast<std::size_t>(i)], us);
    }
  }
  std::sort(closed_best.begin(), closed_best.end());
  closed.print(name, "arkin closed form");
  numerical.print(name, "arkin numerical (LM)");
  nr_jl.print(name, "KDL ChainIkSolverPos_NR_JL");
  lma.print(name, "KDL ChainIkSolverPos_LMA");
  std::printf("|          | every closed-form branch vs FK: worst error %.1e (m | rad) |\n", worst_branch_error);
  std::printf("|          | closed form, each target's best of 5 passes: median %.2f, p99.9 %.2f, max %.2f us |\n",
              closed_best[closed_best.size() / 2], closed_best[closed_best.size() * 999 / 1000], closed_best.back());
}

// The numerical solver's worst case: a target out of every shipped arm's reach uses every trial step of the
// budget. Best of 5 rounds of 200 solves: the work itself, without the VM's pauses that a max over
// 10,000 different targets also holds.
void capped_solve(const char* name) {
  const RobotModel m = shipped(name);
  IkWorkspace ws;
  const Pose3 far_away = Pose3::translation(Eigen::Vector3d(2.0, 0.0, 0.5));
  double best_us = INFINITY;
  int steps = 0;
  for (int round = 0; round < 5; ++round) {
    const auto t0 = Clock::now();
    for (int i = 0; i < 200; ++i) steps = solve_numerical(m, ws, far_away, m.mid_limits()).iterations;
    best_us = std::min(best_us, std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / 200);
  }
  std::printf("| %-8s | %5d | %8.1f |\n", name, steps, best_us);
}

// General 6R arms (arm_tables.hpp: oblique twists, no spherical wrist, no closed form), joints within +-170 deg: the
// numerical solver alone, 500 targets per arm from in-limit q, seed mid-limits, the default budget.
void general_6r_arms(int arm_count, int targets) {
  Random arms(77);
  int solved = 0, total = 0;
  long steps = 0;
  std::vector<double> failed_m;
  double seconds = 0.0;
  for (int a = 0; a < arm_count; ++a) {
    const BuiltModel built = load_model_string(
        general_6r_toml(arms, "general_6r_" + std::to_string(a), 170.0 * 3.141592653589793 / 180.0), "6r", "");
    const RobotModel& m = *built.model;
    IkWorkspace ws;
    KinData check;
    Random random(100 + static_cast<std::uint64_t>(a));
    for (int t = 0; t < targets; ++t) {
      const Pose3 target = tool_pose(m, check, random.within_limits(m));
      const auto t0 = Clock::now();
      const IkResult r = solve_numerical(m, ws, target, m.mid_limits());
      seconds += std::chrono::duration<double>(Clock::now() - t0).count();
      ++total;
      steps += r.iterations;
      if (r.ok()) {
        ++solved;
      } else {
        failed_m.push_back(r.position_error_m);
      }
    }
  }
  std::sort(failed_m.begin(), failed_m.end());
  std::printf("| %d arms x %d | %6.2f %% | %6.1f | %7.1f | %8.2f |\n", arm_count, targets, 100.0 * solved / total,
              static_cast<double>(steps) / total, 1e6 * seconds / total,
              failed_m.empty() ? 0.0 : 1e3 * failed_m[failed_m.size() / 2]);
}

// MJCF of the model's serial chain: MuJoCo body i = our joint frame (before motion), inertia moved to it.
std::string mjcf_of(const RobotModel& m) {
  std::ostringstream x;
  x.precision(17);
  x << "<mujoco><option timestep=\"0.001\" integrator=\"RK4\" gravity=\"" << m.gravity.x() << " " << m.gravity.y()
    << " " << m.gravity.z() << "\"/><worldbody>";
  Pose3 tip_of_parent;  // parent's T_joint_child
  int open = 0;
  for (std::size_t i = 0; i < m.segments.size(); ++i) {
    const Segment& s = m.segments[i];
    const Pose3 rel = tip_of_parent * s.T_parent_joint;
    const Eigen::Quaterniond r(rel.R);
    x << "<body pos=\"" << rel.t.x() << " " << rel.t.y() << " " << rel.t.z() << "\" quat=\"" << r.w() << " " << r.x()
      << " " << r.y() << " " << r.z() << "\">";
    ++open;
    if (s.motion == SegmentMotion::kRevolute) {
      x << "<joint type=\"hinge\" axis=\"" << s.axis.x() << " " << s.axis.y() << " " << s.axis.z() << "\"/>";
    }
    if (s.body >= 0) {
      const BodyInertia& b = m.bodies[static_cast<std::size_t>(s.body)].inertia;
      const Eigen::Vector3d c = s.T_joint_child * b.com;
      const Eigen::Matrix3d I = s.T_joint_child.R * b.inertia * s.T_joint_child.R.transpose();
      x << "<inertial pos=\"" << c.x() << " " << c.y() << " " << c.z() << "\" mass=\"" << b.mass << "\" fullinertia=\""
        << I(0, 0) << " " << I(1, 1) << " " << I(2, 2) << " " << I(0, 1) << " " << I(0, 2) << " " << I(1, 2) << "\"/>";
    }
    tip_of_parent = s.T_joint_child;
  }
  for (int i = 0; i < open; ++i) x << "</body>";
  x << "</worldbody></mujoco>";
  return x.str();
}

template <typename F>
double ns_per_call(int reps, F&& f) {
  const auto t0 = Clock::now();
  for (int i = 0; i < reps; ++i) f(i);
  return std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / reps;
}

void dynamics(const char* name) {
  const RobotModel m = shipped(name);
  arkin::kinematics::testing::Random random(99);
  const int states = 256;
  std::vector<JointVector> q, qd, qdd;
  for (int i = 0; i < states; ++i) {
    q.push_back(random.within_limits(m));
    JointVector a(m.dof), b(m.dof);
    for (int k = 0; k < m.dof; ++k) {
      a[k] = random.uniform(-1, 1);
      b[k] = random.uniform(-1, 1);
    }
    qd.push_back(a);
    qdd.push_back(b);
  }
  KinData data;
  double sink = 0;
  const int reps = 200000;
  const double t_fk = ns_per_call(reps, [&](int i) {
    (void)forward_kinematics(m, data, q[static_cast<std::size_t>(i % states)]);
    sink += data.T_world_tool.t.x();
  });
  const double t_rnea = ns_per_call(reps, [&](int i) {
    const auto k = static_cast<std::size_t>(i % states);
    (void)rnea(m, data, q[k], qd[k], qdd[k]);
    sink += data.tau[0];
  });
  const double t_crba = ns_per_call(reps, [&](int i) {
    (void)crba(m, data, q[static_cast<std::size_t>(i % states)]);
    sink += data.M(0, 0);
  });
  const double t_aba = ns_per_call(reps, [&](int i) {
    const auto k = static_cast<std::size_t>(i % states);
    (void)aba(m, data, q[k], qd[k], qdd[k]);
    sink += data.qdd[0];
  });
  auto no_torque = [](double, const JointVector&, const JointVector&, JointVector& tau) { tau.setZero(); };
  const double t_rk4 = ns_per_call(reps / 4, [&](int i) {
    const auto k = static_cast<std::size_t>(i % states);
    JointVector a = q[k], b = qd[k], c(m.dof);
    (void)step_rk4(m, data, 0.0, 1e-3, a, b, no_torque, c);
    sink += a[0];
  });

  const KDL::Chain chain = arkin::kinematics::testing::kdl_chain(m);
  const KDL::Vector g(m.gravity.x(), m.gravity.y(), m.gravity.z());
  KDL::ChainFkSolverPos_recursive kfk(chain);
  KDL::ChainIdSolver_RNE kid(chain, g);
  KDL::ChainDynParam kdyn(chain, g);
  std::vector<KDL::JntArray> kq, kqd, kqdd;
  for (int i = 0; i < states; ++i) {
    kq.push_back(to_kdl(q[static_cast<std::size_t>(i)]));
    kqd.push_back(to_kdl(qd[static_cast<std::size_t>(i)]));
    kqdd.push_back(to_kdl(qdd[static_cast<std::size_t>(i)]));
  }
  KDL::JntArray ktau(static_cast<unsigned>(m.dof));
  KDL::Wrenches fext(chain.getNrOfSegments(), KDL::Wrench::Zero());
  KDL::JntSpaceInertiaMatrix kM(static_cast<unsigned>(m.dof));
  KDL::Frame F;
  const double k_fk = ns_per_call(reps, [&](int i) {
    kfk.JntToCart(kq[static_cast<std::size_t>(i % states)], F);
    sink += F.p.x();
  });
  const double k_rnea = ns_per_call(reps, [&](int i) {
    const auto k = static_cast<std::size_t>(i % states);
    kid.CartToJnt(kq[k], kqd[k], kqdd[k], fext, ktau);
    sink += ktau(0);
  });
  const double k_mass = ns_per_call(reps, [&](int i) {
    kdyn.JntToMass(kq[static_cast<std::size_t>(i % states)], kM);
    sink += kM(0, 0);
  });

  char error[1000] = "";
  const std::string xml = mjcf_of(m);
  const std::string xml_path = std::string("/tmp/arkin_bench_") + name + ".xml";
  if (std::FILE* f = std::fopen(xml_path.c_str(), "w")) {
    std::fputs(xml.c_str(), f);
    std::fclose(f);
  }
  mjModel* mm = mj_loadXML(xml_path.c_str(), nullptr, error, sizeof error);
  std::remove(xml_path.c_str());
  double mj_rne_ns = NAN, mj_forward_ns = NAN, mj_step_ns = NAN, mj_agree = NAN;
  if (mm == nullptr) {
    std::printf("MuJoCo model failed: %s\n", error);
  } else {
    mjData* md = mj_makeData(mm);
    std::vector<double> result(static_cast<std::size_t>(mm->nv));
    // Agreement check on one state: mj_rne(qacc) + nothing else = our RNEA (MuJoCo has no armature here).
    for (int k = 0; k < m.dof; ++k) {
      md->qpos[k] = q[0][k];
      md->qvel[k] = qd[0][k];
      md->qacc[k] = qdd[0][k];
    }
    mj_forward(mm, md);
    for (int k = 0; k < m.dof; ++k) md->qacc[k] = qdd[0][k];
    mj_rne(mm, md, 1, result.data());
    (void)rnea(m, data, q[0], qd[0], qdd[0]);
    mj_agree = 0;
    for (int k = 0; k < m.dof; ++k)
      mj_agree = std::max(mj_agree, std::abs(result[static_cast<std::size_t>(k)] - data.tau[k]));
    mj_rne_ns = ns_per_call(reps, [&](int i) {
      md->qacc[i % m.dof] = qdd[static_cast<std::size_t>(i % states)][i % m.dof];
      mj_rne(mm, md, 1, result.data());
      sink += result[0];
    });
    mj_forward_ns = ns_per_call(reps / 4, [&](int i) {
      const auto k = static_cast<std::size_t>(i % states);
      for (int j = 0; j < m.dof; ++j) {
        md->qpos[j] = q[k][j];
        md->qvel[j] = qd[k][j];
      }
      mj_forward(mm, md);
      sink += md->qacc[0];
    });
    mj_step_ns = ns_per_call(reps / 4, [&](int i) {
      const auto k = static_cast<std::size_t>(i % states);
      for (int j = 0; j < m.dof; ++j) {
        md->qpos[j] = q[k][j];
        md->qvel[j] = qd[k][j];
      }
      mj_step(mm, md);
      sink += md->qpos[0];
    });
    mj_deleteData(md);
    mj_deleteModel(mm);
  }
  std::printf("| %-8s | FK (tool pose)     | %8.1f | %8.1f (ChainFkSolverPos_recursive) |                  |\n", name,
              t_fk, k_fk);
  std::printf("| %-8s | RNEA               | %8.1f | %8.1f (ChainIdSolver_RNE)        | %8.1f mj_rne     |\n", name,
              t_rnea, k_rnea, mj_rne_ns);
  std::printf("| %-8s | CRBA (mass matrix) | %8.1f | %8.1f (ChainDynParam::JntToMass)  |                  |\n", name,
              t_crba, k_mass);
  std::printf("| %-8s | ABA                | %8.1f |                                     | %8.1f mj_forward |\n", name,
              t_aba, mj_forward_ns);
  std::printf("| %-8s | one RK4 step       | %8.1f |                                     | %8.1f mj_step RK4|\n", name,
              t_rk4, mj_step_ns);
  std::printf("(MuJoCo mj_rne vs our RNEA on one state: max |difference| %.2e N m; sink %g)\n", mj_agree, sink);
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 10000;
  std::printf("## IK, TRAC-IK protocol: %d targets, seed mid-limits, tolerance 1e-5 m / 1e-5 rad\n\n", n);
  std::printf("| arm      | solver                     | solved    | mean us   | median us | max us    |\n");
  std::printf("|----------|----------------------------|-----------|-----------|-----------|-----------|\n");
  ik_protocol("ur5", n);
  ik_protocol("puma560", n);
  std::printf("\n## Numerical IK worst case: target 2 m away, every step of the budget (best of 5 x 200 solves)\n\n");
  std::printf("| arm      | steps | us       |\n|----------|-------|----------|\n");
  for (const char* name : {"ur5", "puma560", "panda", "seed_arm"}) capped_solve(name);
  std::printf("\n## Numerical IK on general 6R arms (oblique twists, joints +-170 deg), seed mid-limits\n\n");
  std::printf("| arms x targets | solved   | steps  | mean us | failed: median mm |\n");
  std::printf("|----------------|----------|--------|---------|-------------------|\n");
  general_6r_arms(20, 500);
  std::printf("\n## Dynamics, ns per call (mean over 200k calls on 256 random states)\n\n");
  std::printf(
      "| arm      | algorithm          | arkin ns | KDL ns                              | MuJoCo ns        |\n");
  std::printf(
      "|----------|--------------------|----------|-------------------------------------|------------------|\n");
  dynamics("ur5");
  dynamics("puma560");
  return 0;
}
