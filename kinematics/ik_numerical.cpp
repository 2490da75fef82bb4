#include "kinematics/ik_numerical.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/ik_closed_form.hpp"
#include "kinematics/jacobian.hpp"

namespace arkin::kinematics {

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

// Position (times the weight) and rotation (axis * angle, world frame) that take the current tool pose to the target.
Vector6d pose_error(const Pose3& current, const Pose3& target, double position_weight) noexcept {
  Vector6d e;
  e.head<3>() = position_weight * (target.t - current.t);
  const Eigen::Matrix3d R = target.R * current.R.transpose();
  // The log map directly: the antisymmetric part is sin(angle) times the axis. Near a half turn it fixes
  // the axis poorly; there Eigen's quaternion route (slower) takes over.
  const double c = 0.5 * (R.trace() - 1.0);
  if (c > -0.99) {
    const Eigen::Vector3d v = 0.5 * Eigen::Vector3d(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
    const double s = v.norm();
    e.tail<3>() = s > 0.0 ? Eigen::Vector3d(v * (std::atan2(s, c) / s)) : v;
  } else {
    const Eigen::AngleAxisd aa(R);
    e.tail<3>() = aa.axis() * aa.angle();
  }
  return e;
}

double radical_inverse(int index, int base) noexcept {
  double result = 0.0;
  double f = 1.0 / base;
  for (int i = index; i > 0; i /= base) {
    result += f * (i % base);
    f /= base;
  }
  return result;
}

// Solves (A + lambda I) x = b for the n x n symmetric positive semi-definite A (n <= kMaxDof, lambda > 0) by an
// L D L^T factorisation in fixed-bound loops: at this size Eigen's dynamic-size pivoted LDLT costs several times more.
// No square roots and one division per column (the pivot's reciprocal): divisions do not pipeline, and the
// factorisation's chain waited on them. Returns false when a pivot is not positive (then x is untouched).
// The size is fixed at compile time and every loop unrolled (GCC leaves the triangular loops rolled without the
// pragmas): the out-of-order core overlaps the columns, and no loop control is left (at 7 DOF the rolled loops cost
// as many instructions again as their arithmetic).
template <int n>
bool solve_damped_n(const JointMatrix& A, double lambda, const JointVector& b, JointVector& x) noexcept {
  double L[n][n];   // unit lower triangle, below the diagonal
  double LD[n][n];  // L[i][k] * D[k]
  double inv_d[n];
  double y[n];
#pragma GCC unroll 8
  for (int j = 0; j < n; ++j) {
    double d = A(j, j) + lambda;
#pragma GCC unroll 8
    for (int k = 0; k < j; ++k) d -= LD[j][k] * L[j][k];
    if (!(d > 0.0)) return false;
    inv_d[j] = 1.0 / d;
#pragma GCC unroll 8
    for (int i = j + 1; i < n; ++i) {
      double v = A(i, j);
#pragma GCC unroll 8
      for (int k = 0; k < j; ++k) v -= LD[i][k] * L[j][k];
      LD[i][j] = v;
      L[i][j] = v * inv_d[j];
    }
  }
// Both substitutions column by column: once a value is known it updates every later one, which are
// independent of each other (the row-by-row sums are one serial chain of subtractions).
#pragma GCC unroll 8
  for (int i = 0; i < n; ++i) y[i] = b[i];
#pragma GCC unroll 8
  for (int k = 0; k < n; ++k) {
#pragma GCC unroll 8
    for (int i = k + 1; i < n; ++i) y[i] -= L[i][k] * y[k];
  }
#pragma GCC unroll 8
  for (int i = 0; i < n; ++i) y[i] *= inv_d[i];
#pragma GCC unroll 8
  for (int k = n - 1; k >= 0; --k) {
#pragma GCC unroll 8
    for (int i = 0; i < k; ++i) y[i] -= L[k][i] * y[k];
  }
#pragma GCC unroll 8
  for (int i = 0; i < n; ++i) x[i] = y[i];
  return true;
}

bool solve_damped(const JointMatrix& A, double lambda, const JointVector& b, int n, JointVector& x) noexcept {
  static_assert(kMaxDof == 8, "one case per size up to kMaxDof");
  switch (n) {
    case 1: return solve_damped_n<1>(A, lambda, b, x);
    case 2: return solve_damped_n<2>(A, lambda, b, x);
    case 3: return solve_damped_n<3>(A, lambda, b, x);
    case 4: return solve_damped_n<4>(A, lambda, b, x);
    case 5: return solve_damped_n<5>(A, lambda, b, x);
    case 6: return solve_damped_n<6>(A, lambda, b, x);
    case 7: return solve_damped_n<7>(A, lambda, b, x);
    case 8: return solve_damped_n<8>(A, lambda, b, x);
    default: return false;
  }
}

// The sum of the joint offsets from the world to the tool (m, at least 5 cm): the arm's size, an upper bound of its
// reach.
double chain_length(const RobotModel& model) noexcept {
  double length = model.T_body_tool.t.norm();
  for (int s = model.tool_segment; s >= 0; s = model.segments[static_cast<std::size_t>(s)].parent) {
    const Segment& segment = model.segments[static_cast<std::size_t>(s)];
    length += segment.T_parent_joint.t.norm() + segment.T_joint_child.t.norm();
  }
  return std::max(length, 0.05);
}

constexpr double kNear = 1e-2;  // an attempt this close (weighted error norms) keeps going
// One farther off must lower its cost by a fifth every 2 steps. Halving it every 4 steps (before) let a stalled
// attempt run 4-5 steps where 2-3 tell; with the restarts from the seed table the freed steps go to better seeds:
// general 6R arms 99.20 -> 99.36 % (another 20 arms 99.19 -> 99.35 %), the shipped arms within +-0.02 points.
constexpr int kStallWindow = 2;
constexpr double kStallRatio = 0.8;
constexpr double kNearStart = 0.3;  // an attempt starting within this weighted error is damped less at first

bool is_near(const Vector6d& e) noexcept {
  return e.head<3>().norm() < kNear && e.tail<3>().norm() < kNear;
}

bool converged(const Vector6d& e, const NumericalIkOptions& o, double w) noexcept {
  return e.head<3>().norm() < o.tolerance_m * w && e.tail<3>().norm() < o.tolerance_rad;
}

}  // namespace

JointVector restart_point(const RobotModel& model, int k) noexcept {
  static constexpr int kPrimes[8] = {2, 3, 5, 7, 11, 13, 17, 19};
  JointVector q(model.dof);
  for (int i = 0; i < model.dof; ++i) {
    const DofLimits& l = model.dof_limits[static_cast<std::size_t>(i)];
    q[i] = l.lower + (l.upper - l.lower) * radical_inverse(k, kPrimes[i]);
  }
  return q;
}

std::shared_ptr<const IkSeedTable> build_ik_seed_table(const RobotModel& model) {
  auto table = std::make_shared<IkSeedTable>();
  KinData kin;
  for (std::size_t k = 0; k < table->entries.size(); ++k) {
    (void)forward_kinematics(model, kin, restart_point(model, static_cast<int>(k) + 1));
    IkSeedTable::Entry& entry = table->entries[k];
    for (int i = 0; i < 3; ++i) entry.t[static_cast<std::size_t>(i)] = static_cast<float>(kin.T_world_tool.t[i]);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c)
        entry.R[static_cast<std::size_t>(3 * r + c)] = static_cast<float>(kin.T_world_tool.R(r, c));
    }
  }
  table->count = static_cast<int>(table->entries.size());
  return table;
}

namespace {

// The restart schedule of one solve: the table's candidates nearest the target (ranked at the first restart, one
// pass over the table), then the Halton points after the table. Without a table: the Halton points in order.
class RestartSchedule {
 public:
  RestartSchedule(const RobotModel& model, const Pose3& target, double w) noexcept
      : model_(model), target_(target), w_(w) {}

  // Restart point r (r >= 1) of this solve.
  JointVector point(int r) noexcept {
    const IkSeedTable* table = model_.ik_seeds.get();
    if (table == nullptr || table->count <= 0) return restart_point(model_, r);
    if (!ranked_) rank(*table);
    if (r <= candidates_) return restart_point(model_, index_[static_cast<std::size_t>(r - 1)] + 1);
    return restart_point(model_, table->count + r - candidates_);
  }

 private:
  // Keeps the kIkSeedCandidates entries of least w^2 |dt|^2 + |dR|_F^2 (|dR|_F^2 = 8 sin^2(angle / 2)), sorted by
  // insertion: at most count x kIkSeedCandidates moves.
  void rank(const IkSeedTable& table) noexcept {
    ranked_ = true;
    const double w2 = w_ * w_;
    std::array<double, limits::kIkSeedCandidates> distance{};
    const int capacity = static_cast<int>(limits::kIkSeedCandidates);
    const int count = std::min(table.count, static_cast<int>(table.entries.size()));
    double t[3];
    double R[9];
    for (int i = 0; i < 3; ++i) t[i] = target_.t[i];
    for (int i = 0; i < 9; ++i) R[i] = target_.R(i / 3, i % 3);
    for (int k = 0; k < count; ++k) {
      const IkSeedTable::Entry& entry = table.entries[static_cast<std::size_t>(k)];
      double d = 0.0;
      for (int i = 0; i < 3; ++i) {
        const double dt = static_cast<double>(entry.t[static_cast<std::size_t>(i)]) - t[i];
        d += w2 * dt * dt;
      }
      // The rotation term only adds: an entry already as far as the last candidate is out (most of the table).
      if (candidates_ == capacity && !(d < distance[static_cast<std::size_t>(capacity - 1)])) continue;
      for (int i = 0; i < 9; ++i) {
        const double dr = static_cast<double>(entry.R[static_cast<std::size_t>(i)]) - R[i];
        d += dr * dr;
      }
      if (candidates_ == capacity && !(d < distance[static_cast<std::size_t>(capacity - 1)])) continue;
      int pos = std::min(candidates_, capacity - 1);
      while (pos > 0 && distance[static_cast<std::size_t>(pos - 1)] > d) {
        distance[static_cast<std::size_t>(pos)] = distance[static_cast<std::size_t>(pos - 1)];
        index_[static_cast<std::size_t>(pos)] = index_[static_cast<std::size_t>(pos - 1)];
        --pos;
      }
      distance[static_cast<std::size_t>(pos)] = d;
      index_[static_cast<std::size_t>(pos)] = k;
      candidates_ = std::min(candidates_ + 1, capacity);
    }
  }

  const RobotModel& model_;
  const Pose3& target_;
  double w_;
  bool ranked_ = false;
  int candidates_ = 0;
  std::array<int, limits::kIkSeedCandidates> index_{};
};

}  // namespace

IkResult solve_numerical(const RobotModel& model, IkWorkspace& ws, const Pose3& T_world_tool, const JointVector& seed,
                         const NumericalIkOptions& options) noexcept {
  IkResult result;
  const int n = model.dof;
  const JointVector lower = model.lower();
  const JointVector upper = model.upper();
  if (seed.size() != n || !seed.allFinite() || !T_world_tool.is_finite() ||
      std::abs(T_world_tool.R.determinant() - 1.0) > 1e-6) {
    result.q = model.mid_limits();
    result.status = IkStatus::kInvalidTarget;
    return result;
  }
  const Pose3 target = orthonormalized(T_world_tool);
  const double w = options.position_weight > 0.0 && std::isfinite(options.position_weight)
                       ? options.position_weight
                       : kPositionWeightLength / chain_length(model);
  // A revolute DOF whose limits span a full turn has every angle in range: a step across a limit wraps by a
  // turn (the same pose) instead of stopping there.
  constexpr double kTurn = 2.0 * 3.141592653589793;
  std::array<bool, kMaxDof> wraps{};
  for (int i = 0; i < n; ++i) {
    const Segment& s = model.segments[static_cast<std::size_t>(model.dof_segment[static_cast<std::size_t>(i)])];
    wraps[static_cast<std::size_t>(i)] = s.motion == SegmentMotion::kRevolute && upper[i] - lower[i] >= kTurn - 1e-9;
  }
  auto into_limits = [&](JointVector& v) noexcept {
    for (int i = 0; i < n; ++i) {
      if (wraps[static_cast<std::size_t>(i)]) (void)wrap_into_limits(v[i], lower[i], upper[i], v[i]);
      v[i] = std::min(upper[i], std::max(lower[i], v[i]));
    }
  };
  KinData& kin = ws.kin;
  double best_cost = INFINITY;
  JointVector best = seed;
  into_limits(best);
  Vector6d best_error = Vector6d::Zero();
  result.status = IkStatus::kNotConverged;

  // The budget, validated: at least one step, at most a million (no overflow in the sums below).
  const int budget = std::clamp(options.max_iterations, 1, 1'000'000);
  const int per_attempt = std::clamp(options.iterations_per_attempt, 1, budget);
  const int max_attempts = std::clamp(options.max_attempts, 1, budget);
  // An attempt that stalls with joints held at a limit (pushing outwards) hands its steps to one from the same iterate
  // with those joints at their other limit: a solution just across a limit's gap is reached the long way round, which
  // no step from the stalled side takes. One such attempt per regular one; the Halton restarts keep their order.
  RestartSchedule schedule(model, target, w);
  JointVector other_side = best;
  bool other_side_next = false;
  int restarts = 0;
  for (int attempt = 0; attempt < max_attempts && result.iterations < budget; ++attempt) {
    ++result.attempts;
    const bool from_other_side = other_side_next;
    other_side_next = false;
    JointVector q = attempt == 0 ? best : (from_other_side ? other_side : schedule.point(++restarts));
    std::array<bool, kMaxDof> held{};  // at the last step: at a limit with an outward gradient
    (void)forward_kinematics(model, kin, q);
    Vector6d e = pose_error(kin.T_world_tool, target, w);
    double cost = 0.5 * e.squaredNorm();
    const double start_error = e.norm();
    double lambda = -1.0;
    double nu = 2.0;
    int limit = std::min(per_attempt, budget - result.iterations);
    // An attempt that has come close keeps the budget it would hand to a fresh restart (near a solution the
    // steps converge, a restart starts over): `used` trial steps so far, the limit grows inside the budget.
    auto extend = [&](int used) noexcept {
      limit = std::min(limit + per_attempt, used + (budget - result.iterations));
    };
    // Costs of the last kStallWindow steps (ring): an attempt far from the target whose cost has not fallen by the
    // ratio over them is stuck (in a local minimum, or against a limit) and gives its steps to the next restart.
    double recent_costs[kStallWindow] = {cost, cost};
    for (int it = 0; it < limit; ++it) {
      if (cost < best_cost) {
        best_cost = cost;
        best = q;
        best_error = e;
      }
      if (converged(e, options, w)) break;
      const bool near = is_near(e);
      if (it >= kStallWindow && !near && cost > kStallRatio * recent_costs[it % kStallWindow]) break;
      recent_costs[it % kStallWindow] = cost;
      tool_jacobian(model, kin);
      // Active set: a DOF at a limit whose gradient step pushes outwards is held.
      Jacobian J = kin.J;
      J.topRows<3>() *= w;
      JointVector g(n);
      for (int i = 0; i < n; ++i) g[i] = J.col(i).dot(e);
      for (int i = 0; i < n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        held[k] = !wraps[k] && ((q[i] <= lower[i] && g[i] < 0.0) || (q[i] >= upper[i] && g[i] > 0.0));
        if (held[k]) {
          J.col(i).setZero();
          g[i] = 0.0;
        }
      }
      // J^T J column by column: at these sizes Eigen's product dispatch (GEMM from n = 7) costs more than it saves.
      JointMatrix A(n, n);
      double max_diagonal = 1e-12;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j <= i; ++j) A(i, j) = A(j, i) = J.col(i).dot(J.col(j));
        max_diagonal = std::max(max_diagonal, A(i, i));
      }
      // An attempt's first damping, relative to J^T J's largest diagonal: 1e-3 when it starts near the target (a
      // weighted error under kNearStart: 3 cm or 0.3 rad, as when tracking from the last solution), where Gauss-Newton
      // steps converge at once; 3e-2 from farther off, where at 1e-3 the first steps of a restart overshot into the
      // limits. More damping makes more of the budget's trial steps accepted ones (each forms J^T J): the capped solve
      // costs 4-8 % more at 3e-2 (9-15 % at 1e-1, which solves no more).
      if (lambda < 0.0) lambda = (start_error < kNearStart ? 1e-3 : 3e-2) * max_diagonal;
      bool accepted = false;
      // Inner loop: raise the damping until a step lowers the error (bounded: each failure counts).
      while (!accepted && it < limit) {
        JointVector dq = JointVector::Zero(n);
        if (!solve_damped(A, lambda, g, n, dq)) {  // A + lambda I not positive definite in rounding: pivoted LDLT
          JointMatrix damped = A;
          damped.diagonal().array() += lambda;
          dq = damped.ldlt().solve(g);
        }
        JointVector q_new = q + dq;
        into_limits(q_new);
        ++result.iterations;  // one trial step = one pose evaluation
        (void)forward_kinematics(model, kin, q_new);
        const Vector6d e_new = pose_error(kin.T_world_tool, target, w);
        const double cost_new = 0.5 * e_new.squaredNorm();
        const double predicted = 0.5 * dq.dot(lambda * dq + g);
        const double rho = predicted > 0.0 ? (cost - cost_new) / predicted : -1.0;
        if (cost_new < cost && rho > 0.0) {
          q = q_new;
          e = e_new;
          cost = cost_new;
          const double r = 2.0 * rho - 1.0;
          lambda *= std::max(1.0 / 3.0, 1.0 - r * r * r);
          nu = 2.0;
          accepted = true;
        } else {
          lambda *= nu;
          nu *= 2.0;
          ++it;
          if (lambda > 1e12 || dq.norm() < 1e-14) break;
          if (it >= limit && near) extend(it);
        }
      }
      if (!accepted) {
        (void)forward_kinematics(model, kin, q);  // restore the kinematics of the kept iterate
        break;
      }
      if (it + 1 >= limit && is_near(e)) extend(it + 1);
    }
    if (cost < best_cost) {
      best_cost = cost;
      best = q;
      best_error = e;
    }
    if (!from_other_side && !converged(best_error, options, w)) {
      other_side = q;
      for (int i = 0; i < n; ++i) {
        if (!held[static_cast<std::size_t>(i)]) continue;
        other_side[i] = q[i] >= upper[i] ? lower[i] : upper[i];
        other_side_next = true;
      }
    }
    if (converged(best_error, options, w)) {
      result.status = IkStatus::kOk;
      break;
    }
  }
  result.q = best;
  result.position_error_m = best_error.head<3>().norm() / w;
  result.rotation_error_rad = best_error.tail<3>().norm();
  return result;
}

}  // namespace arkin::kinematics
