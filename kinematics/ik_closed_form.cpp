#include "kinematics/ik_closed_form.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <numbers>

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

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kSingularEps = 1e-9;

// Paden-Kahan subproblem 1: the angle about unit w taking p to q (their parts normal to w).
// `degenerate` when p has no part normal to w (any angle works).
double rotation_taking(const Eigen::Vector3d& w, const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                       bool& degenerate) noexcept {
  const Eigen::Vector3d pp = p - w * w.dot(p);
  const Eigen::Vector3d qp = q - w * w.dot(q);
  degenerate = pp.squaredNorm() < kSingularEps * kSingularEps || qp.squaredNorm() < kSingularEps * kSingularEps;
  return arc_tangent(w.dot(pp.cross(qp)), pp.dot(qp));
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
  return arc_tangent(v.y(), v.x());
}

// v turned by the angle t about the unit axis w (Rodrigues).
Eigen::Vector3d turned(const Eigen::Vector3d& w, SinCos t, const Eigen::Vector3d& v) noexcept {
  return v * t.cos + w.cross(v) * t.sin + w * (w.dot(v) * (1.0 - t.cos));
}
SinCos backwards(SinCos t) noexcept {
  return {-t.sin, t.cos};
}

// ---- Spherical wrist, product of exponentials. ----
// Only two directions of M = R123^T R_target R_tool0^T are needed (what axis 6 and x6 become), so M is never
// formed: the target's directions are turned back through joints 1 and 2 + 3 (parallel: one rotation).
bool spherical_wrist_branches(const SphericalWristGeometry& g, const Pose3& T, const JointVector& q_prev,
                              StaticVector<IkBranch, limits::kMaxIkBranches>& out, std::uint8_t& singularity) noexcept {
  bool any_exact = false;
  bool position_exact = true;
  const Eigen::Vector3d& z = g.axis[0];
  const Eigen::Vector3d& u = g.axis[1];
  const Eigen::Vector3d& w = g.plane_normal;
  const Eigen::Vector3d r = T.R * g.wrist_centre_in_tool + T.t - g.axis1_point;
  const Eigen::Vector2d r_h(r.dot(u), r.dot(w));
  const double s = g.shoulder_offset;
  double rho2 = r_h.squaredNorm() - s * s;
  if (rho2 < 0.0) {
    position_exact = rho2 > -1e-18;
    rho2 = 0.0;
  }
  const double rho = std::sqrt(rho2);
  const bool shoulder_singular = r_h.norm() < kSingularEps;
  if (shoulder_singular) singularity |= kSingularShoulder;
  const double heading = angle2(r_h), lean = arc_tangent(rho, s);
  const Eigen::Vector3d axis6_target = T.R * g.axis6_in_tool, x6_target = T.R * g.x6_in_tool;
  const Eigen::Vector3d& w4 = g.axis[3];
  const Eigen::Vector3d& w5 = g.axis[4];
  const Eigen::Vector3d& w6 = g.axis[5];
  const double k = w4.dot(w5);
  const Eigen::Vector3d w45 = w4.cross(w5);

  for (int shoulder = 0; shoulder < 2; ++shoulder) {
    const double q1 = shoulder_singular ? q_prev[0] : heading - (shoulder == 0 ? lean : -lean);
    const SinCos back1 = backwards(sin_cos(q1));
    const Eigen::Vector3d r1 = turned(z, back1, r);
    const Eigen::Vector3d axis6_1 = turned(z, back1, axis6_target), x6_1 = turned(z, back1, x6_target);
    const Eigen::Vector2d d = Eigen::Vector2d(r1.dot(w), r1.dot(z)) - g.o2;
    bool clamped = false;
    const double cos_arg =
        clamp_unit((d.squaredNorm() - g.a.squaredNorm() - g.b.squaredNorm()) / (2.0 * g.ab), clamped);
    const bool arm_exact = position_exact && !clamped;
    if (std::abs(std::abs(cos_arg) - 1.0) < 1e-12) singularity |= kSingularElbow;
    const double acos_v = std::acos(cos_arg), d_angle = angle2(d);
    for (int elbow = 0; elbow < 2; ++elbow) {
      const double phi = (elbow == 0 ? acos_v : -acos_v) - g.elbow_offset;
      const double q3 = g.axis3_sign * phi;
      const SinCos turn = sin_cos(phi);
      const Eigen::Vector2d e =
          g.a + Eigen::Vector2d(turn.cos * g.b.x() - turn.sin * g.b.y(), turn.sin * g.b.x() + turn.cos * g.b.y());
      const double q2 = d_angle - angle2(e);
      const SinCos back23 = backwards(sin_cos(q2 + phi));
      const Eigen::Vector3d target6 = turned(u, back23, axis6_1), target_x6 = turned(u, back23, x6_1);

      // Rot(w4, q4) Rot(w5, q5) Rot(w6, q6) = M: Paden-Kahan subproblem 2 on w6, then subproblem 1.
      const double alpha = (k * w5.dot(w6) - w4.dot(target6)) / (k * k - 1.0);
      const double beta = (k * w4.dot(target6) - w5.dot(w6)) / (k * k - 1.0);
      bool wrist_exact = true;
      double gamma = 0.0;
      if (g.euler_wrist) {
        // alpha = w4 . target6 and beta = 0: 1 - alpha^2 = |w4 x target6|^2. The cross product keeps its digits
        // where the difference loses half of them: at q5 near 0, the wrist singularity (1 - alpha^2 of 1e-16
        // rounding noise would turn q5 by 1.5e-8 rad).
        gamma = w4.cross(target6).norm() / w45.norm();
      } else {
        double gamma2 = (1.0 - alpha * alpha - beta * beta - 2.0 * alpha * beta * k) / w45.squaredNorm();
        if (gamma2 < 0.0) {
          wrist_exact = gamma2 > -1e-9;
          gamma2 = 0.0;
        }
        gamma = std::sqrt(gamma2);
      }
      double q4 = 0.0, q5 = 0.0, q6 = 0.0;
      bool degenerate = false;
      for (int wrist = 0; wrist < 2; ++wrist) {
        if (wrist == 1 && g.euler_wrist && !degenerate) {
          q4 += kPi;
          q5 = -q5;
          q6 += kPi;
        } else {
          const Eigen::Vector3d c = alpha * w4 + beta * w5 + (wrist == 0 ? gamma : -gamma) * w45;
          q5 = rotation_taking(w5, w6, c, degenerate);
          q4 = rotation_taking(w4, c, target6, degenerate);
          if (degenerate) {
            singularity |= kSingularWrist;
            q4 = q_prev[3];
          }
          // What Rot(w4, q4) Rot(w5, q5) leaves of M, applied to x6.
          const Eigen::Vector3d rest_x6 =
              turned(w5, backwards(sin_cos(q5)), turned(w4, backwards(sin_cos(q4)), target_x6));
          bool unused = false;
          q6 = rotation_taking(w6, g.x6, rest_x6, unused);
        }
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

// Per (shoulder, wrist) two atan2 and one acos; the elbow pair shares them (t3 = +-acos, s3 = +-sqrt(1 - c3^2)).
// Only what the angles need of T16 = A1^-1 T06 is formed: A1 = Rz(t1) Tz(d1) Rx(pi/2).
bool ur_branches(const UrGeometry& g, const Pose3& T_world_tool, const JointVector& q_prev,
                 StaticVector<IkBranch, limits::kMaxIkBranches>& out, std::uint8_t& singularity) noexcept {
  bool any_exact = false;
  const Pose3 T06 = g.T_base_world * T_world_tool * g.T_tool_flange;
  const Eigen::Matrix3d& R = T06.R;
  const Eigen::Vector3d& p = T06.t;
  const Eigen::Vector3d p05 = p - g.d6 * R.col(2);
  const double r = std::sqrt(p05.x() * p05.x() + p05.y() * p05.y());
  const bool shoulder_singular = r < kSingularEps;
  bool clamped = false;
  const double asin_v = std::asin(shoulder_singular ? 0.0 : clamp_unit(g.d4 / r, clamped));
  const bool shoulder_exact = !clamped && !shoulder_singular;
  const double psi = arc_tangent(p05.y(), p05.x());
  for (int shoulder = 0; shoulder < 2; ++shoulder) {
    const double t1 = shoulder == 0 ? psi + asin_v : psi + kPi - asin_v;
    const SinCos sc1 = sin_cos(t1);
    const double s1 = sc1.sin, c1 = sc1.cos;
    // z1 = (s1, -c1, 0) in frame 0.
    const double x6_z1 = s1 * R(0, 0) - c1 * R(1, 0), y6_z1 = s1 * R(0, 1) - c1 * R(1, 1);
    bool clamped5 = false;
    const double c5 = clamp_unit((s1 * p.x() - c1 * p.y() - g.d4) / g.d6, clamped5);
    // |s5| from the orientation (x6 . z1, y6 . z1) = s5 (cos t6, -sin t6): unlike sqrt(1 - c5^2) it keeps its
    // digits at the wrist singularity, where 1 - c5^2 is rounding noise (t5 of 1.5e-8 rad for 0).
    const double sin5 = std::sqrt(x6_z1 * x6_z1 + y6_z1 * y6_z1), t5_size = arc_tangent(sin5, c5);
    // Rows 0 and 1 of T16.R, and T16.t's x and y.
    const Eigen::RowVector3d row0 = c1 * R.row(0) + s1 * R.row(1);
    const Eigen::RowVector3d row1 = R.row(2);
    const double p16_x = c1 * p.x() + s1 * p.y(), p16_y = p.z() - g.d1;
    for (int wrist = 0; wrist < 2; ++wrist) {
      const double t5 = wrist == 0 ? t5_size : -t5_size;
      const double s5 = wrist == 0 ? sin5 : -sin5;
      double t6 = 0.0;
      if (sin5 < 1e-9) {
        singularity |= kSingularWrist;
        t6 = q_prev[5] + g.theta_offset[5];
      } else {
        t6 = arc_tangent(-y6_z1 / s5, x6_z1 / s5);
      }
      const SinCos sc6 = sin_cos(t6);
      // Column 0 of T16.R Rz(-t6) Ry(t5), rows 0 and 1: its angle is t2 + t3 + t4.
      const Eigen::Vector3d v(sc6.cos * c5, -sc6.sin * c5, -s5);
      const double t234 = arc_tangent(row1.dot(v), row0.dot(v));
      const SinCos sc234 = sin_cos(t234);
      // Origin of frame 4 in frame 1: T16.t - d5 z4 - d6 z5, z4 = (s234, -c234, 0), z5 = (-s5 c234, -s5 s234, c5).
      const double x = p16_x - g.d5 * sc234.sin + g.d6 * s5 * sc234.cos;
      const double y = p16_y + g.d5 * sc234.cos + g.d6 * s5 * sc234.sin;
      bool clamped3 = false;
      const double c3 = clamp_unit((x * x + y * y - g.a2 * g.a2 - g.a3 * g.a3) / (2.0 * g.a2 * g.a3), clamped3);
      if (std::abs(std::abs(c3) - 1.0) < 1e-12) singularity |= kSingularElbow;
      const double acos3 = std::acos(c3), sin3 = std::sqrt((1.0 - c3) * (1.0 + c3));
      const double towards = arc_tangent(y, x);
      const double bend = arc_tangent(g.a3 * sin3, g.a2 + g.a3 * c3);
      for (int elbow = 0; elbow < 2; ++elbow) {
        const double t3 = elbow == 0 ? acos3 : -acos3;
        const double t2 = elbow == 0 ? towards - bend : towards + bend;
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

bool wrap_into_limits_by_turns(double& q, double lower, double upper, double near) noexcept {
  // Turn counts are small: truncation through an integer is exact, and inline where ceil, floor and round are
  // calls (the x86-64 baseline). Absurd counts (limits of 1e9 turns) take the library's floor.
  const auto floor_turns = [](double x) noexcept {
    if (!(std::abs(x) < 1e9)) return std::floor(x);
    const double t = static_cast<double>(static_cast<std::int64_t>(x));
    return t > x ? t - 1.0 : t;
  };
  const double k_min = -floor_turns((q - lower) / kTwoPi + 1e-12);
  const double k_max = floor_turns((upper - q) / kTwoPi + 1e-12);
  if (k_min > k_max) return false;
  double k = floor_turns((near - q) / kTwoPi + 0.5);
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
  g.axis1_point = p[0];
  g.wrist_centre_in_tool = data.T_world_tool.inverse() * wc;
  g.plane_normal = w[0].cross(w[1]);
  g.shoulder_offset = (wc - p[0]).dot(w[1]);
  const auto plane = [&](const Eigen::Vector3d& v) { return Eigen::Vector2d(v.dot(g.plane_normal), v.dot(w[0])); };
  g.o2 = plane(p[1] - p[0]);
  g.a = plane(p[2] - p[1]);
  g.b = plane(wc - p[2]);
  g.ab = g.a.norm() * g.b.norm();
  if (g.ab < 1e-9) return false;
  g.elbow_offset = arc_tangent(g.a.x() * g.b.y() - g.a.y() * g.b.x(), g.a.dot(g.b));
  g.axis3_sign = w[2].dot(w[1]) > 0.0 ? 1.0 : -1.0;
  g.x6 = std::abs(w[5].x()) < 0.9 ? w[5].cross(Eigen::Vector3d::UnitX()).normalized()
                                  : w[5].cross(Eigen::Vector3d::UnitY()).normalized();
  g.axis6_in_tool = data.T_world_tool.R.transpose() * w[5];
  g.x6_in_tool = data.T_world_tool.R.transpose() * g.x6;
  g.euler_wrist = std::abs(w[3].dot(w[4])) < 1e-12 && w[3].cross(w[5]).norm() < 1e-12;
  return true;
}

// DH parameters of a segment's T_joint_child = Rz(theta) Tz(d) Tx(a) Rx(alpha); false when it is not DH.
bool dh_of(const Segment& s, double& a, double& alpha, double& d, double& theta) {
  const Pose3& T = s.T_joint_child;
  if ((s.axis - Eigen::Vector3d::UnitZ()).norm() > 1e-12) return false;
  theta = arc_tangent(T.R(1, 0), T.R(0, 0));
  const Eigen::Matrix3d Rx = axis_rotation(Eigen::Vector3d::UnitZ(), -theta) * T.R;
  alpha = arc_tangent(Rx(2, 1), Rx(1, 1));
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
  g.T_base_world = data.T_world_joint[s1].inverse();  // joint 1 at q = 0: its motion is identity
  g.T_tool_flange = data.T_world_tool.inverse() * data.T_world_child[s6];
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
