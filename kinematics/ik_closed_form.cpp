#include "kinematics/ik_closed_form.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/sin_cos.hpp"

namespace arkin::kinematics {

const char* to_string(IkStatus status) noexcept {
  switch (status) {
    case IkStatus::kOk: return "ok";
    case IkStatus::kOutOfReach: return "out_of_reach";
    case IkStatus::kAllOutsideLimits: return "all_outside_limits";
    case IkStatus::kInvalidTarget: return "invalid_target";
    case IkStatus::kNoSolver: return "no_solver";
    case IkStatus::kNotConverged: return "not_converged";
  }
  return "unknown";
}

const char* branch_name(std::uint8_t label) noexcept {
  static const char* const kNames[8] = {"shoulder+ elbow+ wrist+", "shoulder- elbow+ wrist+", "shoulder+ elbow- wrist+",
                                        "shoulder- elbow- wrist+", "shoulder+ elbow+ wrist-", "shoulder- elbow+ wrist-",
                                        "shoulder+ elbow- wrist-", "shoulder- elbow- wrist-"};
  return kNames[label & 7u];
}

namespace {

constexpr double kPi = 3.141592653589793;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kSingularEps = 1e-9;

// Paden-Kahan subproblem 1: the angle about unit w taking p to q (their parts normal to w).
// `degenerate` when p has no part normal to w (any angle works).
double rotation_taking(const Eigen::Vector3d& w, const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                       bool& degenerate) noexcept {
  const Eigen::Vector3d pp = p - w * w.dot(p);
  const Eigen::Vector3d qp = q - w * w.dot(q);
  degenerate = pp.squaredNorm() < kSingularEps * kSingularEps || qp.squaredNorm() < kSingularEps * kSingularEps;
  return std::atan2(w.dot(pp.cross(qp)), pp.dot(qp));
}

double clamp_unit(double x, bool& clamped) noexcept {
  if (x > 1.0) {
    clamped = x > 1.0 + 1e-12;
    return 1.0;
  }
  if (x < -1.0) {
    clamped = x < -1.0 - 1e-12;
    return -1.0;
  }
  return x;
}

double angle2(const Eigen::Vector2d& v) noexcept {
  return std::atan2(v.y(), v.x());
}

// ---- Spherical wrist, product of exponentials. ----
bool spherical_wrist_branches(const SphericalWristGeometry& g, const Pose3& T, const JointVector& q_prev,
                              StaticVector<IkBranch, limits::kMaxIkBranches>& out, std::uint8_t& singularity) noexcept {
  bool any_exact = false;
  bool position_exact = true;
  const Eigen::Vector3d& z = g.axis[0];
  const Eigen::Vector3d& u = g.axis[1];
  const Eigen::Vector3d w = z.cross(u);
  const Eigen::Vector3d& o1 = g.point[0];
  const Eigen::Vector3d wc = T.R * g.wrist_centre_in_tool + T.t;

  const Eigen::Vector3d r = wc - o1;
  const Eigen::Vector2d r_h(r.dot(u), r.dot(w));
  const double s = (g.wrist_centre - o1).dot(u);
  double rho2 = r_h.squaredNorm() - s * s;
  if (rho2 < 0.0) {
    position_exact = rho2 > -1e-18;
    rho2 = 0.0;
  }
  const double rho = std::sqrt(rho2);
  const bool shoulder_singular = r_h.norm() < kSingularEps;
  if (shoulder_singular) singularity |= kSingularShoulder;

  // Planar data in the (w, z) plane of the arm, zero pose.
  auto plane = [&](const Eigen::Vector3d& v) { return Eigen::Vector2d(v.dot(w), v.dot(z)); };
  const Eigen::Vector2d o2 = plane(g.point[1] - o1);
  const Eigen::Vector2d a = plane(g.point[2] - g.point[1]);
  const Eigen::Vector2d b = plane(g.wrist_centre - g.point[2]);
  const double K = a.norm() * b.norm();
  const double beta = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
  const double sigma3 = g.axis[2].dot(u) > 0.0 ? 1.0 : -1.0;
  const Eigen::Matrix3d R_target_0 = T.R * g.R_world_tool0.transpose();
  // Any direction normal to axis 6: what axis 6 turns it to fixes q6.
  const Eigen::Vector3d& w6_axis = g.axis[5];
  const Eigen::Vector3d x6 = std::abs(w6_axis.x()) < 0.9 ? w6_axis.cross(Eigen::Vector3d::UnitX()).normalized()
                                                         : w6_axis.cross(Eigen::Vector3d::UnitY()).normalized();

  for (int shoulder = 0; shoulder < 2; ++shoulder) {
    const double rho_s = shoulder == 0 ? rho : -rho;
    const double q1 = shoulder_singular ? q_prev[0] : std::atan2(r_h.y(), r_h.x()) - std::atan2(rho_s, s);
    const Eigen::Matrix3d R1 = axis_rotation(z, q1);
    const Eigen::Vector3d r1 = R1.transpose() * r;
    const Eigen::Vector2d d = Eigen::Vector2d(r1.dot(w), r1.dot(z)) - o2;
    bool clamped = false;
    const double cos_arg = clamp_unit((d.squaredNorm() - a.squaredNorm() - b.squaredNorm()) / (2.0 * K), clamped);
    const bool arm_exact = position_exact && !clamped;
    if (std::abs(std::abs(cos_arg) - 1.0) < 1e-12) singularity |= kSingularElbow;
    for (int elbow = 0; elbow < 2; ++elbow) {
      const double acos_v = std::acos(cos_arg);
      const double phi = (elbow == 0 ? acos_v : -acos_v) - beta;
      const double q3 = sigma3 * phi;
      const SinCos turn = sin_cos(phi);
      const Eigen::Vector2d e =
          a + Eigen::Vector2d(turn.cos * b.x() - turn.sin * b.y(), turn.sin * b.x() + turn.cos * b.y());
      const double q2 = angle2(d) - angle2(e);
      const Eigen::Matrix3d R123 = R1 * axis_rotation(g.axis[1], q2) * axis_rotation(g.axis[2], q3);
      const Eigen::Matrix3d M = R123.transpose() * R_target_0;

      // Rot(w4, q4) Rot(w5, q5) Rot(w6, q6) = M: Paden-Kahan subproblem 2 on w6, then subproblem 1.
      const Eigen::Vector3d& w4 = g.axis[3];
      const Eigen::Vector3d& w5 = g.axis[4];
      const Eigen::Vector3d& w6 = g.axis[5];
      const Eigen::Vector3d target6 = M * w6;
      const double k = w4.dot(w5);
      const double alpha = (k * w5.dot(w6) - w4.dot(target6)) / (k * k - 1.0);
      const double beta2 = (k * w4.dot(target6) - w5.dot(w6)) / (k * k - 1.0);
      const Eigen::Vector3d w45 = w4.cross(w5);
      double gamma2 = (1.0 - alpha * alpha - beta2 * beta2 - 2.0 * alpha * beta2 * k) / w45.squaredNorm();
      bool wrist_exact = true;
      if (gamma2 < 0.0) {
        wrist_exact = gamma2 > -1e-9;
        gamma2 = 0.0;
      }
      const double gamma = std::sqrt(gamma2);
      for (int wrist = 0; wrist < 2; ++wrist) {
        const Eigen::Vector3d c = alpha * w4 + beta2 * w5 + (wrist == 0 ? gamma : -gamma) * w45;
        bool degenerate = false;
        const double q5 = rotation_taking(w5, w6, c, degenerate);
        double q4 = rotation_taking(w4, c, target6, degenerate);
        if (degenerate) {
          singularity |= kSingularWrist;
          q4 = q_prev[3];
        }
        const Eigen::Matrix3d N = (axis_rotation(w4, q4) * axis_rotation(w5, q5)).transpose() * M;
        bool unused = false;
        const double q6 = rotation_taking(w6, x6, N * x6, unused);
        IkBranch* branch = out.emplace_back();
        if (branch == nullptr) return any_exact;
        branch->q.resize(6);
        branch->q << q1, q2, q3, q4, q5, q6;
        branch->label = static_cast<std::uint8_t>(shoulder | (elbow << 1) | (wrist << 2));
        branch->exact = arm_exact && wrist_exact;
        any_exact = any_exact || branch->exact;
      }
    }
  }
  return any_exact;
}

// ---- UR type, standard DH. ----
Pose3 dh_frame(double a, double alpha, double d, double theta) noexcept {
  const SinCos t = sin_cos(theta), al = sin_cos(alpha);
  const double ct = t.cos, st = t.sin, ca = al.cos, sa = al.sin;
  Pose3 T;
  T.R << ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0, sa, ca;
  T.t << a * ct, a * st, d;
  return T;
}

bool ur_branches(const UrGeometry& g, const Pose3& T_world_tool, const JointVector& q_prev,
                 StaticVector<IkBranch, limits::kMaxIkBranches>& out, std::uint8_t& singularity) noexcept {
  bool any_exact = false;
  const Pose3 T06 = g.T_world_base.inverse() * T_world_tool * g.T_flange_tool.inverse();
  const Eigen::Vector3d x6 = T06.R.col(0), y6 = T06.R.col(1), z6 = T06.R.col(2);
  const Eigen::Vector3d p05 = T06.t - g.d6 * z6;
  const double r = std::hypot(p05.x(), p05.y());
  const bool shoulder_singular = r < kSingularEps;
  bool clamped = false;
  const double asin_arg = shoulder_singular ? 0.0 : clamp_unit(g.d4 / r, clamped);
  const bool shoulder_exact = !clamped && !shoulder_singular;
  const double psi = std::atan2(p05.y(), p05.x());
  for (int shoulder = 0; shoulder < 2; ++shoulder) {
    const double t1 = shoulder == 0 ? psi + std::asin(asin_arg) : psi + kPi - std::asin(asin_arg);
    const SinCos sc1 = sin_cos(t1);
    const double s1 = sc1.sin, c1 = sc1.cos;
    const Eigen::Vector3d z1(s1, -c1, 0.0);
    bool clamped5 = false;
    const double c5 = clamp_unit((T06.t.dot(z1) - g.d4) / g.d6, clamped5);
    const Pose3 A1 = dh_frame(0.0, kPi / 2, g.d1, t1);
    const Pose3 T16 = A1.inverse() * T06;
    for (int wrist = 0; wrist < 2; ++wrist) {
      const double t5 = wrist == 0 ? std::acos(c5) : -std::acos(c5);
      const double s5 = sin_cos(t5).sin;
      double t6 = 0.0;
      if (std::abs(s5) < 1e-9) {
        singularity |= kSingularWrist;
        t6 = q_prev[5] + g.theta_offset[5];
      } else {
        t6 = std::atan2(-y6.dot(z1) / s5, x6.dot(z1) / s5);
      }
      const Eigen::Matrix3d M =
          T16.R * axis_rotation(Eigen::Vector3d::UnitZ(), -t6) * axis_rotation(Eigen::Vector3d::UnitY(), t5);
      const double t234 = std::atan2(M(1, 0), M(0, 0));
      const SinCos sc234 = sin_cos(t234);
      const Eigen::Vector3d z4(sc234.sin, -sc234.cos, 0.0);
      const Eigen::Vector3d z5(-s5 * sc234.cos, -s5 * sc234.sin, c5);
      const Eigen::Vector3d o4 = T16.t - g.d5 * z4 - g.d6 * z5;
      const double x = o4.x(), y = o4.y();
      bool clamped3 = false;
      const double c3 = clamp_unit((x * x + y * y - g.a2 * g.a2 - g.a3 * g.a3) / (2.0 * g.a2 * g.a3), clamped3);
      if (std::abs(std::abs(c3) - 1.0) < 1e-12) singularity |= kSingularElbow;
      for (int elbow = 0; elbow < 2; ++elbow) {
        const double t3 = elbow == 0 ? std::acos(c3) : -std::acos(c3);
        const SinCos sc3 = sin_cos(t3);
        const double t2 = std::atan2(y, x) - std::atan2(g.a3 * sc3.sin, g.a2 + g.a3 * sc3.cos);
        const double t4 = t234 - t2 - t3;
        IkBranch* branch = out.emplace_back();
        if (branch == nullptr) return any_exact;
        branch->q.resize(6);
        const double raw[6] = {t1, t2, t3, t4, t5, t6};
        for (int i = 0; i < 6; ++i) branch->q[i] = raw[i] - g.theta_offset[static_cast<std::size_t>(i)];
        branch->label = static_cast<std::uint8_t>(shoulder | (elbow << 1) | (wrist << 2));
        branch->exact = shoulder_exact && !clamped5 && !clamped3;
        any_exact = any_exact || branch->exact;
      }
    }
  }
  if (shoulder_singular) singularity |= kSingularShoulder;
  return any_exact;
}

bool valid_rotation(const Eigen::Matrix3d& R) noexcept {
  return R.allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
         R.determinant() > 0.0;
}

}  // namespace

bool wrap_into_limits(double& q, double lower, double upper, double near) noexcept {
  // Already inside and within a quarter turn of `near`: the turn count below is 0 and q stays (the common case in
  // the numerical IK's steps; ceil, floor and round are calls on the x86-64 baseline).
  if (q >= lower && q <= upper && std::abs(near - q) < 0.5 * kPi) return true;
  const double k_min = std::ceil((lower - q) / kTwoPi - 1e-12);
  const double k_max = std::floor((upper - q) / kTwoPi + 1e-12);
  if (k_min > k_max) return false;
  double k = std::round((near - q) / kTwoPi);
  k = k < k_min ? k_min : (k > k_max ? k_max : k);
  const double wrapped = q + k * kTwoPi;
  // Tolerance of the ceil/floor above: clamp what is a rounding error away from the limit.
  q = wrapped < lower ? lower : (wrapped > upper ? upper : wrapped);
  return true;
}

bool closed_form_branches(const RobotModel& model, IkWorkspace& ws, const Pose3& T_world_tool,
                          const JointVector& q_prev, std::uint8_t& singularity) noexcept {
  ws.branches.clear();
  singularity = kSingularNone;
  switch (model.closed_form) {
    case ClosedFormKind::kSphericalWrist:
      return spherical_wrist_branches(model.wrist, T_world_tool, q_prev, ws.branches, singularity);
    case ClosedFormKind::kUrType: return ur_branches(model.ur, T_world_tool, q_prev, ws.branches, singularity);
    case ClosedFormKind::kNone: break;
  }
  return false;
}

IkResult solve_closed_form(const RobotModel& model, IkWorkspace& ws, const Pose3& T_world_tool,
                           const JointVector& q_prev, const JointVector& weights) noexcept {
  IkResult result;
  const bool prev_ok = q_prev.size() == model.dof && q_prev.allFinite();
  result.q = prev_ok ? q_prev : model.mid_limits();
  if (model.closed_form == ClosedFormKind::kNone) {
    result.status = IkStatus::kNoSolver;
    return result;
  }
  if (!prev_ok || !T_world_tool.t.allFinite() || !valid_rotation(T_world_tool.R)) {
    result.status = IkStatus::kInvalidTarget;
    return result;
  }
  const bool use_weights = weights.size() == model.dof && weights.allFinite();
  const bool reachable = closed_form_branches(model, ws, T_world_tool, q_prev, result.singularity);

  double best_cost = 0.0;
  int best = -1;
  for (std::size_t b = 0; b < ws.branches.size(); ++b) {
    IkBranch& branch = ws.branches[b];
    branch.within_limits = branch.q.allFinite();
    // When the target is reachable only exact branches compete; otherwise the clamped ones do.
    if (reachable && !branch.exact) branch.within_limits = false;
    double cost = 0.0;
    for (int i = 0; i < model.dof && branch.within_limits; ++i) {
      const DofLimits& lim = model.dof_limits[static_cast<std::size_t>(i)];
      branch.within_limits = wrap_into_limits(branch.q[i], lim.lower, lim.upper, q_prev[i]);
      const double dq = branch.q[i] - q_prev[i];
      cost += (use_weights ? weights[i] : 1.0) * dq * dq;
    }
    if (!branch.within_limits) continue;
    ++result.branches_valid;
    if (best < 0 || cost < best_cost) {
      best = static_cast<int>(b);
      best_cost = cost;
    }
  }
  if (best < 0) {
    result.status = IkStatus::kAllOutsideLimits;
    return result;
  }
  const IkBranch& chosen = ws.branches[static_cast<std::size_t>(best)];
  result.q = chosen.q;
  result.branch = chosen.label;
  const Pose3 reached = tool_pose(model, ws.kin, result.q);
  result.position_error_m = translation_distance(reached, T_world_tool);
  result.rotation_error_rad = rotation_error_rad(reached.R, T_world_tool.R);
  const bool close = result.position_error_m < 1e-6 && result.rotation_error_rad < 1e-6;
  result.status = reachable && close ? IkStatus::kOk : IkStatus::kOutOfReach;
  return result;
}

// ---- Build-time structure detection. ----
namespace {

bool lines_intersect_at(const Eigen::Vector3d (&p)[3], const Eigen::Vector3d (&w)[3], Eigen::Vector3d& point) {
  // Least-squares point nearest to the three lines: sum (I - w w^T) (x - p) = 0.
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) {
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - w[i] * w[i].transpose();
    A += P;
    rhs += P * p[i];
  }
  if (std::abs(A.determinant()) < 1e-9) return false;
  point = A.inverse() * rhs;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d d = point - p[i];
    if ((d - w[i] * w[i].dot(d)).norm() > 1e-9) return false;
  }
  return true;
}

bool serial_six_revolute(const RobotModel& m) {
  if (m.dof != 6) return false;
  for (int k = 0; k < 6; ++k) {
    const Segment& s = m.segments[static_cast<std::size_t>(m.dof_segment[static_cast<std::size_t>(k)])];
    if (s.motion != SegmentMotion::kRevolute || !m.dof_moves_tool[static_cast<std::size_t>(k)]) return false;
  }
  return true;
}

bool detect_spherical_wrist(RobotModel& m) {
  KinData data;
  (void)forward_kinematics(m, data, m.zero());
  Eigen::Vector3d w[6], p[6];
  for (int k = 0; k < 6; ++k) {
    const auto s = static_cast<std::size_t>(m.dof_segment[static_cast<std::size_t>(k)]);
    w[k] = (data.T_world_joint[s].R * m.segments[s].axis).normalized();
    p[k] = data.T_world_joint[s].t;
  }
  if (std::abs(w[0].dot(w[1])) > 1e-9 || w[1].cross(w[2]).norm() > 1e-9) return false;
  Eigen::Vector3d wc;
  const Eigen::Vector3d pw[3] = {p[3], p[4], p[5]};
  const Eigen::Vector3d ww[3] = {w[3], w[4], w[5]};
  if (!lines_intersect_at(pw, ww, wc)) return false;
  if (w[3].cross(w[4]).norm() < 1e-6) return false;
  SphericalWristGeometry& g = m.wrist;
  for (int k = 0; k < 6; ++k) g.axis[static_cast<std::size_t>(k)] = w[k];
  for (int k = 0; k < 3; ++k) g.point[static_cast<std::size_t>(k)] = p[k];
  g.wrist_centre = wc;
  g.wrist_centre_in_tool = data.T_world_tool.inverse() * wc;
  g.R_world_tool0 = data.T_world_tool.R;
  return true;
}

// DH parameters of a segment's T_joint_child = Rz(theta) Tz(d) Tx(a) Rx(alpha); false when it is not DH.
bool dh_of(const Segment& s, double& a, double& alpha, double& d, double& theta) {
  const Pose3& T = s.T_joint_child;
  if ((s.axis - Eigen::Vector3d::UnitZ()).norm() > 1e-12) return false;
  theta = std::atan2(T.R(1, 0), T.R(0, 0));
  const Eigen::Matrix3d Rx = axis_rotation(Eigen::Vector3d::UnitZ(), -theta) * T.R;
  alpha = std::atan2(Rx(2, 1), Rx(1, 1));
  d = T.t.z();
  a = T.t.x() * std::cos(theta) + T.t.y() * std::sin(theta);
  const Pose3 back = dh_frame(a, alpha, d, theta);
  return (back.R - T.R).cwiseAbs().maxCoeff() < 1e-9 && (back.t - T.t).norm() < 1e-9;
}

bool detect_ur(RobotModel& m) {
  UrGeometry& g = m.ur;
  const double want_alpha[6] = {kPi / 2, 0, 0, kPi / 2, -kPi / 2, 0};
  double a[6], alpha[6], d[6], theta[6];
  for (int k = 0; k < 6; ++k) {
    const auto si = static_cast<std::size_t>(m.dof_segment[static_cast<std::size_t>(k)]);
    const Segment& s = m.segments[si];
    if (!dh_of(s, a[k], alpha[k], d[k], theta[k])) return false;
    if (std::abs(alpha[k] - want_alpha[k]) > 1e-9) return false;
    if (k > 0) {
      if (s.parent != m.dof_segment[static_cast<std::size_t>(k - 1)]) return false;
      if ((s.T_parent_joint.matrix() - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff() > 1e-12) return false;
    }
  }
  if (std::abs(a[0]) > 1e-12 || std::abs(a[3]) > 1e-12 || std::abs(a[4]) > 1e-12 || std::abs(a[5]) > 1e-12 ||
      std::abs(d[1]) > 1e-12 || std::abs(d[2]) > 1e-12 || std::abs(d[5]) < 1e-9 || std::abs(a[1]) < 1e-9 ||
      std::abs(a[2]) < 1e-9) {
    return false;
  }
  g.d1 = d[0];
  g.a2 = a[1];
  g.a3 = a[2];
  g.d4 = d[3];
  g.d5 = d[4];
  g.d6 = d[5];
  for (int k = 0; k < 6; ++k) g.theta_offset[static_cast<std::size_t>(k)] = theta[k];
  KinData data;
  (void)forward_kinematics(m, data, m.zero());
  const auto s1 = static_cast<std::size_t>(m.dof_segment[0]);
  const auto s6 = static_cast<std::size_t>(m.dof_segment[5]);
  g.T_world_base = data.T_world_joint[s1];  // joint 1 at q = 0: its motion is identity
  g.T_flange_tool = data.T_world_child[s6].inverse() * data.T_world_tool;
  return true;
}

// Round trips on a fixed set of configurations: every branch reproduces the pose and one of them is q.
bool verify_closed_form(const RobotModel& m) {
  IkWorkspace ws;
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  for (int trial = 0; trial < 32; ++trial) {
    JointVector q(6);
    for (int i = 0; i < 6; ++i) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      q[i] = (static_cast<double>(state >> 11) * (1.0 / 9007199254740992.0) * 2.0 - 1.0) * 3.0;
    }
    const Pose3 target = tool_pose(m, ws.kin, q);
    std::uint8_t singular = 0;
    if (!closed_form_branches(m, ws, target, q, singular)) return false;
    bool found = false;
    for (const IkBranch& b : ws.branches) {
      if (!b.exact) continue;
      const Pose3 reached = tool_pose(m, ws.kin, b.q);
      if (translation_distance(reached, target) > 1e-8 || rotation_error_rad(reached.R, target.R) > 1e-8) {
        return false;
      }
      double worst = 0.0;
      for (int i = 0; i < 6; ++i) {
        worst = std::max(worst, std::abs(std::remainder(b.q[i] - q[i], kTwoPi)));
      }
      found = found || worst < 1e-6;
    }
    if (!found) return false;
  }
  return true;
}

}  // namespace

void detect_closed_form(RobotModel& m) {
  m.closed_form = ClosedFormKind::kNone;
  if (!serial_six_revolute(m)) return;
  if (detect_ur(m)) {
    m.closed_form = ClosedFormKind::kUrType;
    if (verify_closed_form(m)) return;
  }
  if (detect_spherical_wrist(m)) {
    m.closed_form = ClosedFormKind::kSphericalWrist;
    if (verify_closed_form(m)) return;
  }
  m.closed_form = ClosedFormKind::kNone;
}

}  // namespace arkin::kinematics
