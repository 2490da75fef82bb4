#include "kinematics/ik_closed_form.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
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

// Paden-Kahan subproblem 1: the angle about unit w taking p to q (their parts normal to w), as the arguments of its
// atan2, so that two are solved at once (rotations_taking). `degenerate` when p or q has no part normal to w (any
// angle works).
struct AngleArguments {
  double y = 0.0;
  double x = 1.0;
  bool degenerate = false;
};
AngleArguments rotation_taking_arguments(const Eigen::Vector3d& w, const Eigen::Vector3d& p,
                                         const Eigen::Vector3d& q) noexcept {
  const Eigen::Vector3d pp = p - w * w.dot(p);
  const Eigen::Vector3d qp = q - w * w.dot(q);
  return {w.dot(pp.cross(qp)), pp.dot(qp),
          pp.squaredNorm() < kSingularEps * kSingularEps || qp.squaredNorm() < kSingularEps * kSingularEps};
}
AnglePair rotations_taking(const AngleArguments& a, const AngleArguments& b) noexcept {
  return arc_tangent_pair(a.y, a.x, b.y, b.x);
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

// v turned by the angle t about the unit axis w (Rodrigues).
Eigen::Vector3d turned(const Eigen::Vector3d& w, SinCos t, const Eigen::Vector3d& v) noexcept {
  return v * t.cos + w.cross(v) * t.sin + w * (w.dot(v) * (1.0 - t.cos));
}
SinCos backwards(SinCos t) noexcept {
  return {-t.sin, t.cos};
}

// ---- Spherical wrist, product of exponentials. ----
// The wrist solves Rot(w4, q4) Rot(w5, q5) Rot(w6, q6) = M, M = R123^T R_target R_tool0^T, for both elbows of a
// shoulder side by side ([wrist][elbow]). M is never formed: only the directions or entries of it that the angles
// need, from the target's directions turned back through joint 1 (per shoulder) and joints 2 + 3 (parallel: one
// rotation, per elbow).
struct WristAngles {
  AnglePair q4[2], q5[2], q6[2];
  bool exact[2] = {true, true};
};

// Axis 4 normal to axis 5: in the basis e (robot_model.hpp) M is Rz(q4) Ry(q5) Rz(s6 q6) (proper Euler) or
// Rz(q4) Ry(q5) Rx(s6 q6) (Tait-Bryan), so seven entries R_ij = e_i . M e_j give the angles as Euler angles do.
// `columns` are M's columns before the elbow's turn, R_tool0^T e_j in the world turned back through joint 1. Each
// entry is e_i . Rot(u, -t) v = cos t (e_i . v) - sin t ((e_i x u) . v) + (e_i . u)(u . v)(1 - cos t): one lane
// product for both elbows.
void orthogonal_wrist_angles(const SphericalWristGeometry& g, const std::array<Eigen::Vector3d, 3>& columns,
                             const SinCosPair& turn23, double q4_prev, WristAngles& out,
                             std::uint8_t& singularity) noexcept {
  const Eigen::Vector3d& u = g.axis[1];
  const Lanes c{turn23[0].cos, turn23[1].cos}, s{turn23[0].sin, turn23[1].sin};
  const Lanes one_minus_c = 1.0 - c;
  const double along_u[3] = {u.dot(columns[0]), u.dot(columns[1]), u.dot(columns[2])};
  const auto entry = [&](std::size_t i, std::size_t j) noexcept {
    return c * g.basis[i].dot(columns[j]) - s * g.basis_cross_axis2[i].dot(columns[j]) +
           one_minus_c * (g.basis_along_axis2[i] * along_u[j]);
  };
  // Column m is where axis 6 goes, column n the third basis direction: Rz(q4) Ry(q5) takes e_m to
  // (cos q4 a, sin q4 a, b), with (a, b) = (sin q5, cos q5) for proper Euler, (cos q5, -sin q5) for Tait-Bryan.
  const bool tait_bryan = g.wrist_axes == WristAxes::kTaitBryan;
  const std::size_t m = tait_bryan ? 0 : 2, n = 2 - m;
  const Lanes r1m = entry(0, m), r2m = entry(1, m), r3m = entry(2, m);
  const Lanes r1n = entry(0, n), r2n = entry(1, n), r12 = entry(0, 1), r22 = entry(1, 1);
  // |a| from (r1m, r2m) rather than from sqrt(1 - r3m^2): it keeps its digits at the wrist singularity (a = 0),
  // where 1 - r3m^2 is rounding noise (q5 off by 1.5e-8 rad).
  const double a[2] = {std::sqrt(r1m[0] * r1m[0] + r2m[0] * r2m[0]), std::sqrt(r1m[1] * r1m[1] + r2m[1] * r2m[1])};
  out.q5[0] =
      tait_bryan ? arc_tangent_pair(-r3m[0], a[0], -r3m[1], a[1]) : arc_tangent_pair(a[0], r3m[0], a[1], r3m[1]);
  out.q4[0] = arc_tangent_pair(r2m[0], r1m[0], r2m[1], r1m[1]);
  // q6 from row 2 of Rz(-q4) R = Ry(q5) R6(q6), which is (sin, cos, 0) of q6 (proper Euler) or (0, cos, -sin)
  // (Tait-Bryan), with q4's own direction (r1m, r2m): where q4 is rounding noise, near the singularity, q6 takes
  // the same noise back and q4 + q6 stays exact. At the singularity (no direction) q4 keeps the previous value.
  Lanes cos4 = r1m, sin4 = r2m;
  bool degenerate[2] = {false, false};
  for (int elbow = 0; elbow < 2; ++elbow) {
    if (a[elbow] >= kSingularEps) continue;
    singularity |= kSingularWrist;
    degenerate[elbow] = true;
    out.q4[0][elbow] = q4_prev;
    const SinCos t = sin_cos(q4_prev);
    cos4[elbow] = t.cos;
    sin4[elbow] = t.sin;
  }
  const Lanes sin6 = (cos4 * r2n - sin4 * r1n) * (tait_bryan ? -g.axis6_sign : g.axis6_sign);
  const Lanes cos6 = cos4 * r22 - sin4 * r12;
  out.q6[0] = arc_tangent_pair(sin6[0], cos6[0], sin6[1], cos6[1]);
  // The second solution is the twin (q4 + pi, -q5 or pi - q5, q6 + pi); at the singularity, where q4 is kept, the
  // first again.
  for (int elbow = 0; elbow < 2; ++elbow) {
    const bool twin = !degenerate[elbow];
    const double q5 = out.q5[0][elbow];
    out.q4[1][elbow] = out.q4[0][elbow] + (twin ? kPi : 0.0);
    out.q5[1][elbow] = twin ? (tait_bryan ? kPi - q5 : -q5) : q5;
    out.q6[1][elbow] = out.q6[0][elbow] + (twin ? kPi : 0.0);
  }
}

// A skewed wrist (axis 4 not normal to axis 5): Paden-Kahan subproblem 2 on w6 for where axis 6 goes, then subproblem 1
// for q5, q4, and q6 (from x6, what is left of M after q4 and q5). `axis6` and `x6` are M w6 and M x6 before the
// elbow's turn.
void skewed_wrist_angles(const SphericalWristGeometry& g, const Eigen::Vector3d& axis6, const Eigen::Vector3d& x6,
                         const SinCosPair& turn23, double q4_prev, WristAngles& out,
                         std::uint8_t& singularity) noexcept {
  const Eigen::Vector3d& u = g.axis[1];
  const Eigen::Vector3d& w4 = g.axis[3];
  const Eigen::Vector3d& w5 = g.axis[4];
  const Eigen::Vector3d& w6 = g.axis[5];
  const double k = w4.dot(w5);
  const Eigen::Vector3d w45 = w4.cross(w5);
  Eigen::Vector3d target6[2], target_x6[2];
  double alpha[2], beta[2], gamma[2];
  for (int elbow = 0; elbow < 2; ++elbow) {
    const SinCos back23 = backwards(turn23[elbow]);
    target6[elbow] = turned(u, back23, axis6);
    target_x6[elbow] = turned(u, back23, x6);
    // c = alpha w4 + beta w5 + gamma w4 x w5 is where w6 goes under Rot(w5, q5) alone.
    alpha[elbow] = (k * w5.dot(w6) - w4.dot(target6[elbow])) / (k * k - 1.0);
    beta[elbow] = (k * w4.dot(target6[elbow]) - w5.dot(w6)) / (k * k - 1.0);
    double gamma2 =
        (1.0 - alpha[elbow] * alpha[elbow] - beta[elbow] * beta[elbow] - 2.0 * alpha[elbow] * beta[elbow] * k) /
        w45.squaredNorm();
    if (gamma2 < 0.0) {
      out.exact[elbow] = gamma2 > -1e-9;
      gamma2 = 0.0;
    }
    gamma[elbow] = std::sqrt(gamma2);
  }
  for (int wrist = 0; wrist < 2; ++wrist) {
    AngleArguments to5[2], to4[2], to6[2];
    for (int elbow = 0; elbow < 2; ++elbow) {
      const Eigen::Vector3d c =
          alpha[elbow] * w4 + beta[elbow] * w5 + (wrist == 0 ? gamma[elbow] : -gamma[elbow]) * w45;
      to5[elbow] = rotation_taking_arguments(w5, w6, c);
      to4[elbow] = rotation_taking_arguments(w4, c, target6[elbow]);
    }
    out.q5[wrist] = rotations_taking(to5[0], to5[1]);
    out.q4[wrist] = rotations_taking(to4[0], to4[1]);
    for (int elbow = 0; elbow < 2; ++elbow) {
      if (!to4[elbow].degenerate) continue;
      singularity |= kSingularWrist;
      out.q4[wrist][elbow] = q4_prev;
    }
    const SinCosPair turn5 = sin_cos_pair(out.q5[wrist][0], out.q5[wrist][1]);
    const SinCosPair turn4 = sin_cos_pair(out.q4[wrist][0], out.q4[wrist][1]);
    for (int elbow = 0; elbow < 2; ++elbow) {
      const Eigen::Vector3d rest_x6 =
          turned(w5, backwards(turn5[elbow]), turned(w4, backwards(turn4[elbow]), target_x6[elbow]));
      to6[elbow] = rotation_taking_arguments(w6, g.x6, rest_x6);
    }
    out.q6[wrist] = rotations_taking(to6[0], to6[1]);
  }
}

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
  const AnglePair heading_lean = arc_tangent_pair(r_h.y(), r_h.x(), rho, s);
  const double heading = heading_lean[0], lean = heading_lean[1];
  // The target's directions the wrist needs: M's columns in the basis e, or where axis 6 and x6 go.
  const bool orthogonal_wrist = g.wrist_axes != WristAxes::kSkewed;
  std::array<Eigen::Vector3d, 3> directions;
  const std::size_t direction_count = orthogonal_wrist ? 3 : 2;
  if (orthogonal_wrist) {
    for (std::size_t j = 0; j < 3; ++j) directions[j] = T.R * g.basis_in_tool[j];
  } else {
    directions[0] = T.R * g.axis6_in_tool;
    directions[1] = T.R * g.x6_in_tool;
  }
  const double q1_of[2] = {shoulder_singular ? q_prev[0] : heading - lean,
                           shoulder_singular ? q_prev[0] : heading + lean};
  const SinCosPair turn1 = sin_cos_pair(q1_of[0], q1_of[1]);

  // Within a shoulder the two elbows go side by side: each angle, sine and cosine of one has its twin in the
  // other, and each pair takes one vector call. The acos is the atan2 of (sqrt(1 - c^2), c).
  for (int shoulder = 0; shoulder < 2; ++shoulder) {
    const double q1 = q1_of[shoulder];
    const SinCos back1 = backwards(turn1[shoulder]);
    const Eigen::Vector3d r1 = turned(z, back1, r);
    std::array<Eigen::Vector3d, 3> directions1;
    for (std::size_t j = 0; j < direction_count; ++j) directions1[j] = turned(z, back1, directions[j]);
    const Eigen::Vector2d d = Eigen::Vector2d(r1.dot(w), r1.dot(z)) - g.o2;
    bool clamped = false;
    const double cos_arg =
        clamp_unit((d.squaredNorm() - g.a.squaredNorm() - g.b.squaredNorm()) / (2.0 * g.ab), clamped);
    const bool arm_exact = position_exact && !clamped;
    if (std::abs(std::abs(cos_arg) - 1.0) < 1e-12) singularity |= kSingularElbow;
    const AnglePair acos_d = arc_tangent_pair(std::sqrt((1.0 - cos_arg) * (1.0 + cos_arg)), cos_arg, d.y(), d.x());
    const double acos_v = acos_d[0], d_angle = acos_d[1];

    // [elbow]
    double phi[2], q3[2];
    for (int elbow = 0; elbow < 2; ++elbow) {
      phi[elbow] = (elbow == 0 ? acos_v : -acos_v) - g.elbow_offset;
      q3[elbow] = g.axis3_sign * phi[elbow];
    }
    const SinCosPair turn = sin_cos_pair(phi[0], phi[1]);
    Eigen::Vector2d e[2];
    for (int elbow = 0; elbow < 2; ++elbow) {
      const SinCos& t = turn[elbow];
      e[elbow] = g.a + Eigen::Vector2d(t.cos * g.b.x() - t.sin * g.b.y(), t.sin * g.b.x() + t.cos * g.b.y());
    }
    const AnglePair e_angle = arc_tangent_pair(e[0].y(), e[0].x(), e[1].y(), e[1].x());
    const double q2[2] = {d_angle - e_angle[0], d_angle - e_angle[1]};
    const SinCosPair turn23 = sin_cos_pair(q2[0] + phi[0], q2[1] + phi[1]);

    WristAngles angles;
    if (orthogonal_wrist) {
      orthogonal_wrist_angles(g, directions1, turn23, q_prev[3], angles, singularity);
    } else {
      skewed_wrist_angles(g, directions1[0], directions1[1], turn23, q_prev[3], angles, singularity);
    }
    for (int elbow = 0; elbow < 2; ++elbow) {
      for (int wrist = 0; wrist < 2; ++wrist) {
        IkBranch* branch = out.emplace_back();
        if (branch == nullptr) return any_exact;
        branch->q.resize(6);
        branch->q << q1, q2[elbow], q3[elbow], angles.q4[wrist][elbow], angles.q5[wrist][elbow],
            angles.q6[wrist][elbow];
        branch->label = static_cast<std::uint8_t>(shoulder | (elbow << 1) | (wrist << 2));
        branch->exact = arm_exact && angles.exact[elbow];
        any_exact = any_exact || branch->exact;
      }
    }
  }
  return any_exact;
}

// ---- UR type, standard DH. ----
// At the UR wrist singularity (s5 = 0) axes 2, 3, 4 and 6 are parallel: only t234 + sign(c5) t6 is fixed, and the
// wrist 1 axis W = P - d5 (sin t234, -cos t234) in frame 1 (P = (px, py); the d6 s5 terms vanish) moves on a circle of
// radius d5 as the split between t234 and t6 changes. When the seed's t6 leaves W outside the annulus the upper arm
// and forearm reach, t6 moves by the least that brings |W| inside it (1 um in, so the elbow is not left stretched).
// False when no split reaches (the target is out of reach).
bool split_into_reach(const UrGeometry& g, double px, double py, double c5, double t234, double& t6) noexcept {
  const double rho = std::hypot(px, py);
  const double reach_max = std::abs(g.a2) + std::abs(g.a3) - 1e-6;
  const double reach_min = std::abs(std::abs(g.a2) - std::abs(g.a3)) + 1e-6;
  if (rho < 1e-9 || std::abs(g.d5) < 1e-9) return false;
  // |W|^2 = rho^2 + d5^2 - 2 d5 rho sin(t234 - beta), beta = atan2(py, px).
  const double beta = std::atan2(py, px);
  const double sin_low = std::max(-1.0, (rho * rho + g.d5 * g.d5 - reach_max * reach_max) / (2.0 * g.d5 * rho));
  const double sin_high = std::min(1.0, (rho * rho + g.d5 * g.d5 - reach_min * reach_min) / (2.0 * g.d5 * rho));
  if (sin_low > sin_high) return false;
  const double kept = t234 - beta;
  const double wanted = std::clamp(std::sin(kept), sin_low, sin_high);
  const double turned_to = beta + (std::cos(kept) >= 0.0 ? std::asin(wanted) : kPi - std::asin(wanted));
  t6 -= (c5 >= 0.0 ? 1.0 : -1.0) * std::remainder(turned_to - t234, kTwoPi);
  return true;
}

// Per (shoulder, wrist) four atan2 and one acos; the elbow pair shares them (t3 = +-acos, s3 = +-sqrt(1 - c3^2)).
// Only what the angles need of T16 = A1^-1 T06 is formed: A1 = Rz(t1) Tz(d1) Rx(pi/2).
// The two shoulders go side by side: every angle and every sine and cosine of one has its twin in the other, and
// each pair takes one vector call (arc_tangent_pair, sin_cos_pair). The acos are atan2 of (sqrt(1 - c^2), c).
bool ur_branches(const UrGeometry& g, const Pose3& T_world_tool, const JointVector& q_prev,
                 StaticVector<IkBranch, limits::kMaxIkBranches>& out, std::uint8_t& singularity) noexcept {
  const Pose3 T06 = g.T_base_world * T_world_tool * g.T_tool_flange;
  const Eigen::Matrix3d& R = T06.R;
  const Eigen::Vector3d& p = T06.t;
  const Eigen::Vector3d p05 = p - g.d6 * R.col(2);
  const double r = std::sqrt(p05.x() * p05.x() + p05.y() * p05.y());
  const bool shoulder_singular = r < kSingularEps;
  bool clamped = false;
  const double sin_v = shoulder_singular ? 0.0 : clamp_unit(g.d4 / r, clamped);
  const bool shoulder_exact = !clamped && !shoulder_singular;
  const AnglePair psi_v = arc_tangent_pair(p05.y(), p05.x(), sin_v, std::sqrt((1.0 - sin_v) * (1.0 + sin_v)));
  const double psi = psi_v[0], asin_v = psi_v[1];
  const double t1[2] = {psi + asin_v, psi + kPi - asin_v};
  const SinCosPair sc1 = sin_cos_pair(t1[0], t1[1]);

  // Per shoulder: z1 = (s1, -c1, 0) in frame 0; rows 0 and 1 of T16.R, and T16.t's x and y.
  double x6_z1[2], y6_z1[2], c5[2], sin5[2];
  bool clamped5[2] = {false, false};
  Eigen::RowVector3d row0[2];
  const Eigen::RowVector3d row1 = R.row(2);
  double p16_x[2];
  const double p16_y = p.z() - g.d1;
  for (int sh = 0; sh < 2; ++sh) {
    const double s1 = sc1[sh].sin, c1 = sc1[sh].cos;
    x6_z1[sh] = s1 * R(0, 0) - c1 * R(1, 0);
    y6_z1[sh] = s1 * R(0, 1) - c1 * R(1, 1);
    c5[sh] = clamp_unit((s1 * p.x() - c1 * p.y() - g.d4) / g.d6, clamped5[sh]);
    // |s5| from the orientation (x6 . z1, y6 . z1) = s5 (cos t6, -sin t6): unlike sqrt(1 - c5^2) it keeps its
    // digits at the wrist singularity, where 1 - c5^2 is rounding noise (t5 of 1.5e-8 rad for 0).
    sin5[sh] = std::sqrt(x6_z1[sh] * x6_z1[sh] + y6_z1[sh] * y6_z1[sh]);
    row0[sh] = c1 * R.row(0) + s1 * R.row(1);
    p16_x[sh] = c1 * p.x() + s1 * p.y();
  }
  const AnglePair t5_size = arc_tangent_pair(sin5[0], c5[0], sin5[1], c5[1]);

  // [wrist][shoulder]: the angles, and what the elbow pair shares.
  AnglePair t5[2], t6[2], t234[2], acos3[2], towards[2], bend[2];
  bool clamped3[2][2] = {{false, false}, {false, false}};
  for (int wrist = 0; wrist < 2; ++wrist) {
    std::uint8_t elbow_singularity = kSingularNone;
    const double sign5 = wrist == 0 ? 1.0 : -1.0;
    const double s5[2] = {sign5 * sin5[0], sign5 * sin5[1]};
    t5[wrist] = {sign5 * t5_size[0], sign5 * t5_size[1]};
    t6[wrist] = arc_tangent_pair(-y6_z1[0] / s5[0], x6_z1[0] / s5[0], -y6_z1[1] / s5[1], x6_z1[1] / s5[1]);
    bool singular[2] = {false, false};
    for (int sh = 0; sh < 2; ++sh) {
      if (sin5[sh] < 1e-9) {
        singularity |= kSingularWrist;
        singular[sh] = true;
        t6[wrist][sh] = g.joint_sign[5] * q_prev[5] + g.theta_offset[5];
      }
    }
    // From t6: t2 + t3 + t4, the wrist 1 axis's point (x, y) in frame 1, and the elbow pair's shared angles. A second
    // pass only at the wrist singularity, when the seed's t6 left the arm short (split_into_reach).
    for (int pass = 0; pass < 2; ++pass) {
      const SinCosPair sc6 = sin_cos_pair(t6[wrist][0], t6[wrist][1]);
      // Column 0 of T16.R Rz(-t6) Ry(t5), rows 0 and 1: its angle is t2 + t3 + t4.
      Eigen::Vector3d v[2];
      for (int sh = 0; sh < 2; ++sh) v[sh] = Eigen::Vector3d(sc6[sh].cos * c5[sh], -sc6[sh].sin * c5[sh], -s5[sh]);
      t234[wrist] = arc_tangent_pair(row1.dot(v[0]), row0[0].dot(v[0]), row1.dot(v[1]), row0[1].dot(v[1]));
      const SinCosPair sc234 = sin_cos_pair(t234[wrist][0], t234[wrist][1]);
      double x[2], y[2], c3[2], sin3[2];
      elbow_singularity = kSingularNone;
      for (int sh = 0; sh < 2; ++sh) {
        // Origin of frame 4 in frame 1: T16.t - d5 z4 - d6 z5, z4 = (s234, -c234, 0), z5 = (-s5 c234, -s5 s234, c5).
        x[sh] = p16_x[sh] - g.d5 * sc234[sh].sin + g.d6 * s5[sh] * sc234[sh].cos;
        y[sh] = p16_y + g.d5 * sc234[sh].cos + g.d6 * s5[sh] * sc234[sh].sin;
        clamped3[wrist][sh] = false;  // clamp_unit only ever sets it, and a second pass must not keep the first's
        c3[sh] = clamp_unit((x[sh] * x[sh] + y[sh] * y[sh] - g.a2 * g.a2 - g.a3 * g.a3) / (2.0 * g.a2 * g.a3),
                            clamped3[wrist][sh]);
        if (std::abs(std::abs(c3[sh]) - 1.0) < 1e-12) elbow_singularity = kSingularElbow;
        sin3[sh] = std::sqrt((1.0 - c3[sh]) * (1.0 + c3[sh]));
      }
      acos3[wrist] = arc_tangent_pair(sin3[0], c3[0], sin3[1], c3[1]);
      towards[wrist] = arc_tangent_pair(y[0], x[0], y[1], x[1]);
      bend[wrist] = arc_tangent_pair(g.a3 * sin3[0], g.a2 + g.a3 * c3[0], g.a3 * sin3[1], g.a2 + g.a3 * c3[1]);
      const bool short_of_reach[2] = {singular[0] && clamped3[wrist][0], singular[1] && clamped3[wrist][1]};
      if (pass == 1 || !(short_of_reach[0] || short_of_reach[1])) break;
      bool moved = false;
      for (int sh = 0; sh < 2; ++sh) {
        if (short_of_reach[sh]) moved |= split_into_reach(g, p16_x[sh], p16_y, c5[sh], t234[wrist][sh], t6[wrist][sh]);
      }
      if (!moved) break;
    }
    singularity |= elbow_singularity;
  }

  bool any_exact = false;
  for (int sh = 0; sh < 2; ++sh) {
    for (int wrist = 0; wrist < 2; ++wrist) {
      for (int elbow = 0; elbow < 2; ++elbow) {
        const double t3 = elbow == 0 ? acos3[wrist][sh] : -acos3[wrist][sh];
        const double t2 = elbow == 0 ? towards[wrist][sh] - bend[wrist][sh] : towards[wrist][sh] + bend[wrist][sh];
        const double t4 = t234[wrist][sh] - t2 - t3;
        IkBranch* branch = out.emplace_back();
        if (branch == nullptr) return any_exact;
        branch->q.resize(6);
        const double raw[6] = {t1[sh], t2, t3, t4, t5[wrist][sh], t6[wrist][sh]};
        for (std::size_t i = 0; i < 6; ++i) {
          branch->q[static_cast<int>(i)] = g.joint_sign[i] * (raw[i] - g.theta_offset[i]);
        }
        branch->label = static_cast<std::uint8_t>(sh | (elbow << 1) | (wrist << 2));
        branch->exact = shoulder_exact && !clamped5[sh] && !clamped3[wrist][sh];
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

namespace {

// At a spherical wrist's singularity only q4 + k q6 is fixed: proper Euler (sin q5 = 0), k = sign(cos q5) times the
// axis-6 sign; Tait-Bryan (cos q5 = 0: Rz(q4) Ry(+-pi/2) Rx(s q6) = Rz(q4 -+ s q6) Ry(+-pi/2)), k = -sign(sin q5)
// times the axis-6 sign. When the previous q4, kept, leaves q6 outside its limits: the split nearest the previous q4
// and q6 (cost w4 dq4^2 + w6 dq6^2) with both inside their limits. For each turn t, q4 = sum_t - k q6 with q6 inside
// its limits is an interval, and the cost along it a parabola whose minimum is clamped into the interval. False when
// the branch is not at the singularity or no split fits both limits.
bool split_wrist_into_limits(const RobotModel& m, JointVector& q, const JointVector& q_prev, double w4,
                             double w6) noexcept {
  const bool tait_bryan = m.wrist.wrist_axes == WristAxes::kTaitBryan;
  if (!(std::abs(tait_bryan ? std::cos(q[4]) : std::sin(q[4])) < kSingularEps) || !(w4 + w6 > 0.0)) return false;
  const double k = tait_bryan ? (std::sin(q[4]) >= 0.0 ? -1.0 : 1.0) * m.wrist.axis6_sign
                              : (std::cos(q[4]) >= 0.0 ? 1.0 : -1.0) * m.wrist.axis6_sign;
  const double sum = q[3] + k * q[5];
  const DofLimits& l4 = m.dof_limits[3];
  const DofLimits& l6 = m.dof_limits[5];
  bool found = false;
  double best_cost = 0.0, best_q4 = 0.0, best_q6 = 0.0;
  for (int turn = -3; turn <= 3; ++turn) {
    const double sum_t = sum + turn * kTwoPi;
    // q6 = k (sum_t - q4) inside [l6.lower, l6.upper]:
    const double lo = std::max(l4.lower, k > 0.0 ? sum_t - l6.upper : sum_t + l6.lower);
    const double hi = std::min(l4.upper, k > 0.0 ? sum_t - l6.lower : sum_t + l6.upper);
    if (lo > hi) continue;
    const double q4 = std::clamp((w4 * q_prev[3] + w6 * (sum_t - k * q_prev[5])) / (w4 + w6), lo, hi);
    const double q6 = k * (sum_t - q4);
    const double cost = w4 * (q4 - q_prev[3]) * (q4 - q_prev[3]) + w6 * (q6 - q_prev[5]) * (q6 - q_prev[5]);
    if (!found || cost < best_cost) {
      best_cost = cost;
      best_q4 = q4;
      best_q6 = q6;
    }
    found = true;
  }
  if (!found) return false;
  q[3] = best_q4;
  q[5] = best_q6;
  return true;
}

}  // namespace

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
  const bool wrist_split_free =
      (result.singularity & kSingularWrist) != 0 && model.closed_form == ClosedFormKind::kSphericalWrist &&
      (model.wrist.wrist_axes == WristAxes::kProperEuler || model.wrist.wrist_axes == WristAxes::kTaitBryan);
  const bool tait_bryan_singular = wrist_split_free && model.wrist.wrist_axes == WristAxes::kTaitBryan;
  for (std::size_t b = 0; b < ws.branches.size(); ++b) {
    IkBranch& branch = ws.branches[b];
    // When the target is reachable only exact branches compete; otherwise the clamped ones do.
    const bool candidate = branch.q.allFinite() && (branch.exact || !reachable);
    branch.within_limits = candidate;
    double cost = 0.0;
    for (int i = 0; i < model.dof && branch.within_limits; ++i) {
      const DofLimits& lim = model.dof_limits[static_cast<std::size_t>(i)];
      branch.within_limits = wrap_into_limits(branch.q[i], lim.lower, lim.upper, q_prev[i]);
      const double dq = branch.q[i] - q_prev[i];
      cost += (use_weights ? weights[i] : 1.0) * dq * dq;
    }
    // The previous q4 left q6 outside its limits at the wrist singularity: another split of the same wrist turn.
    // A Tait-Bryan wrist's branches do not keep the previous q4 there: its split is always the nearest one.
    if ((!branch.within_limits || tait_bryan_singular) && candidate && wrist_split_free &&
        split_wrist_into_limits(model, branch.q, q_prev, use_weights ? weights[3] : 1.0,
                                use_weights ? weights[5] : 1.0)) {
      branch.within_limits = true;
      cost = 0.0;
      for (int i = 0; i < model.dof && branch.within_limits; ++i) {
        const DofLimits& lim = model.dof_limits[static_cast<std::size_t>(i)];
        branch.within_limits = wrap_into_limits(branch.q[i], lim.lower, lim.upper, q_prev[i]);
        const double dq = branch.q[i] - q_prev[i];
        cost += (use_weights ? weights[i] : 1.0) * dq * dq;
      }
    }
    if (!branch.within_limits) continue;
    ++result.branches_valid;
    if (best < 0 || cost < best_cost) {
      best = static_cast<int>(b);
      best_cost = cost;
    }
  }
  if (best < 0 && reachable) {
    // Some branch reaches the pose, every one that does violates a limit. The errors are q_prev's.
    result.status = IkStatus::kAllOutsideLimits;
    const Pose3 reached = tool_pose(model, ws.kin, result.q);
    result.position_error_m = translation_distance(reached, T_world_tool);
    result.rotation_error_rad = rotation_error_rad(reached.R, T_world_tool.R);
    return result;
  }
  if (best < 0) {
    // Out of reach, and every branch towards the nearest reachable pose leaves the limits: each one brought into the
    // limits (turned by whole turns towards their middle, then clamped), the one that ends nearest the target. Still
    // out_of_reach: the pose is not reached by any branch, with or without limits.
    double best_error = INFINITY;
    for (const IkBranch& branch : ws.branches) {
      JointVector q = branch.q;
      if (!q.allFinite()) continue;
      for (int i = 0; i < model.dof; ++i) {
        const DofLimits& lim = model.dof_limits[static_cast<std::size_t>(i)];
        if (!wrap_into_limits(q[i], lim.lower, lim.upper, 0.5 * (lim.lower + lim.upper))) {
          q[i] = std::clamp(q[i] + kTwoPi * std::round((0.5 * (lim.lower + lim.upper) - q[i]) / kTwoPi), lim.lower,
                            lim.upper);
        }
      }
      const Pose3 reached = tool_pose(model, ws.kin, q);
      const double error = translation_distance(reached, T_world_tool);
      if (error < best_error) {
        best_error = error;
        result.q = q;
        result.branch = branch.label;
        result.position_error_m = error;
        result.rotation_error_rad = rotation_error_rad(reached.R, T_world_tool.R);
      }
    }
    result.status = IkStatus::kOutOfReach;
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
  g.basis = {w[4].cross(w[3]), w[4], w[3]};
  g.wrist_axes = WristAxes::kSkewed;
  if (std::abs(w[3].dot(w[4])) < 1e-12) {
    if (w[5].cross(g.basis[2]).norm() < 1e-12) g.wrist_axes = WristAxes::kProperEuler;
    if (w[5].cross(g.basis[0]).norm() < 1e-12) g.wrist_axes = WristAxes::kTaitBryan;
  }
  g.axis6_sign = w[5].dot(g.wrist_axes == WristAxes::kTaitBryan ? g.basis[0] : g.basis[2]) > 0.0 ? 1.0 : -1.0;
  for (std::size_t i = 0; i < 3; ++i) {
    g.basis_in_tool[i] = data.T_world_tool.R.transpose() * g.basis[i];
    g.basis_cross_axis2[i] = g.basis[i].cross(w[1]);
    g.basis_along_axis2[i] = g.basis[i].dot(w[1]);
  }
  return true;
}

// A joint axis at q = 0 as a line in the world: a point on it and its unit direction.
struct AxisLine {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
};

std::array<AxisLine, 6> axis_lines_at_zero(const RobotModel& m, KinData& data) {
  (void)forward_kinematics(m, data, m.zero());
  std::array<AxisLine, 6> lines;
  for (std::size_t k = 0; k < 6; ++k) {
    const auto s = static_cast<std::size_t>(m.dof_segment[k]);
    lines[k].direction = (data.T_world_joint[s].R * m.segments[s].axis).normalized();
    lines[k].point = data.T_world_joint[s].t;
  }
  return lines;
}

// The axes' structure is read with these tolerances: directions parallel or normal when the sine or cosine of the
// angle between them is below kAxisAngleTolerance, lines meeting when they pass within kAxisDistanceTolerance (m). A
// file that writes pi/2 to 16 digits (DH or rpy) is 1e-16 off; one written as 1.5708 is 4e-6 off and is not read as
// the structure (the numerical solver takes it).
constexpr double kAxisAngleTolerance = 1e-9;
constexpr double kAxisDistanceTolerance = 1e-9;

bool parallel(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return a.cross(b).norm() < kAxisAngleTolerance;
}
bool normal(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::abs(a.dot(b)) < kAxisAngleTolerance;
}

// Where two non-parallel lines meet (the midpoint of their closest points); false when they pass farther apart than
// the tolerance.
bool meeting_point(const AxisLine& a, const AxisLine& b, Eigen::Vector3d& point) {
  const Eigen::Vector3d n = a.direction.cross(b.direction);
  const double n2 = n.squaredNorm();
  if (n2 < kAxisAngleTolerance * kAxisAngleTolerance) return false;
  const Eigen::Vector3d d = b.point - a.point;
  const double ta = d.cross(b.direction).dot(n) / n2;
  const double tb = d.cross(a.direction).dot(n) / n2;
  const Eigen::Vector3d pa = a.point + ta * a.direction, pb = b.point + tb * b.direction;
  point = 0.5 * (pa + pb);
  return (pa - pb).norm() < kAxisDistanceTolerance;
}

// The part of v normal to the unit u.
Eigen::Vector3d normal_part(const Eigen::Vector3d& v, const Eigen::Vector3d& u) {
  return v - u * u.dot(v);
}

// Angle about the unit z from x_from to x_to (both normal to z).
double angle_about(const Eigen::Vector3d& z, const Eigen::Vector3d& x_from, const Eigen::Vector3d& x_to) {
  return std::atan2(x_from.cross(x_to).dot(z), x_from.dot(x_to));
}

// UR type, from the axes at q = 0: axis 1 meets axis 2 at a right angle, axes 2, 3, 4 are parallel (and distinct
// lines: the upper arm and forearm), axis 4 meets axis 5 and axis 5 meets axis 6, each at a right angle. The
// solver's DH chain is then built on those lines, so a model written in DH, as xyz/rpy origins or imported from URDF
// gets the same parameters: frame i - 1 has z along axis i (turned to keep axes 2, 3, 4 alike), frames 1, 4, 5 sit
// where the axes meet, frames 2 and 3 on the common normals from frame 1's origin (d2 = d3 = 0, all offsets along
// the parallel axes add up in d4), x on the common normal (x1 = z0 x z1, x4 = z3 x z4, x5 = z5 x z4 for the
// solver's alpha signs; on parallel axes the direction nearer the previous x). Frame 0 sits on axis 1 at the foot of
// the world origin with x0 = x1, frame 6 on axis 6 at the foot of the tool origin with x6 = x5 (d6 = 0.1 m when that
// foot is within 1 mm of axis 5: the solver needs a point on axis 6 off axis 5).
bool detect_ur(RobotModel& m) {
  KinData data;
  const std::array<AxisLine, 6> line = axis_lines_at_zero(m, data);
  const Eigen::Vector3d& w1 = line[0].direction;
  const Eigen::Vector3d& w2 = line[1].direction;
  if (!normal(w1, w2) || !parallel(w2, line[2].direction) || !parallel(w2, line[3].direction) ||
      !normal(line[3].direction, line[4].direction) || !normal(line[4].direction, line[5].direction)) {
    return false;
  }
  Eigen::Vector3d o1, o4, o5;
  if (!meeting_point(line[0], line[1], o1) || !meeting_point(line[3], line[4], o4) ||
      !meeting_point(line[4], line[5], o5)) {
    return false;
  }
  UrGeometry& g = m.ur;
  std::array<Eigen::Vector3d, 7> z, x, o;  // DH frames 0..6 at q = 0
  g.joint_sign = {1.0, 1.0, line[2].direction.dot(w2) > 0.0 ? 1.0 : -1.0, line[3].direction.dot(w2) > 0.0 ? 1.0 : -1.0,
                  1.0, 1.0};
  for (std::size_t k = 0; k < 6; ++k) z[k] = g.joint_sign[k] * line[k].direction;
  z[6] = z[5];
  o[0] = line[0].point - w1 * w1.dot(line[0].point);
  o[1] = o1;
  x[1] = z[0].cross(z[1]).normalized();
  x[0] = x[1];
  // The upper arm and forearm: common normals between the parallel axes, from the previous origin.
  for (std::size_t k = 2; k <= 3; ++k) {
    const Eigen::Vector3d step = normal_part(line[k].point - o[k - 1], z[k - 1]);
    if (step.norm() < 1e-9) return false;
    x[k] = step.normalized();
    if (x[k].dot(x[k - 1]) < 0.0) x[k] = -x[k];
    o[k] = o[k - 1] + step;
  }
  o[4] = o4;
  x[4] = z[3].cross(z[4]).normalized();
  o[5] = o5;
  x[5] = z[5].cross(z[4]).normalized();
  double d6 = z[5].dot(data.T_world_tool.t - o5);
  if (std::abs(d6) < 1e-3) d6 = 0.1;
  o[6] = o5 + d6 * z[5];
  x[6] = x[5];
  g.d1 = z[0].dot(o[1] - o[0]);
  g.a2 = x[2].dot(o[2] - o[1]);
  g.a3 = x[3].dot(o[3] - o[2]);
  g.d4 = z[3].dot(o[4] - o[3]);
  g.d5 = z[4].dot(o[5] - o[4]);
  g.d6 = d6;
  for (std::size_t k = 0; k < 6; ++k) g.theta_offset[k] = angle_about(z[k], x[k], x[k + 1]);
  if (std::abs(g.a2) < 1e-9 || std::abs(g.a3) < 1e-9) return false;
  const auto frame = [&](std::size_t k) {
    Pose3 T;
    T.R.col(0) = x[k];
    T.R.col(1) = z[k].cross(x[k]);
    T.R.col(2) = z[k];
    T.t = o[k];
    return T;
  };
  g.T_base_world = frame(0).inverse();
  g.T_tool_flange = data.T_world_tool.inverse() * frame(6);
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
  // A spherical wrist first: one whose first axis is parallel to the elbow's at q = 0 (a YXY wrist on a y elbow) also
  // passes the UR test, with d5 = 0, and is solved as the spherical wrist it is. No UR arm has a spherical wrist.
  if (detect_spherical_wrist(m)) {
    m.closed_form = ClosedFormKind::kSphericalWrist;
    if (verify_closed_form(m)) return;
  }
  if (detect_ur(m)) {
    m.closed_form = ClosedFormKind::kUrType;
    if (verify_closed_form(m)) return;
  }
  m.closed_form = ClosedFormKind::kNone;
}

}  // namespace arkin::kinematics
