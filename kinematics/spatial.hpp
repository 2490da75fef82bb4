// Spatial (6D) algebra in Featherstone's convention, written out for speed: motion vectors
// [omega; v], force vectors [n; f], both about the origin of the frame they are expressed in.
// A Pose3 T relates two frames: the child's origin t and axes R in parent coordinates.
#pragma once

#include "base/pose.hpp"
#include "kinematics/joint_vector.hpp"
#include "kinematics/kin_data.hpp"
#include "kinematics/lanes.hpp"
#include "kinematics/robot_model.hpp"
#include "kinematics/sin_cos.hpp"

namespace arkin::kinematics::spatial {

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) noexcept {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Written out in scalars, and combined only through the scalar helpers below: a vector written one
// element at a time and then read by Eigen's packed (two-wide) operations makes each such read wait for
// a failed store forwarding, which cost the recursions more than their arithmetic.

inline void assign(Vector6& to, const Vector6& x) noexcept {
  to[0] = x[0], to[1] = x[1], to[2] = x[2], to[3] = x[3], to[4] = x[4], to[5] = x[5];
}
inline void add(Vector6& to, const Vector6& x) noexcept {
  to[0] += x[0], to[1] += x[1], to[2] += x[2], to[3] += x[3], to[4] += x[4], to[5] += x[5];
}
inline double dot(const Vector6& a, const Vector6& b) noexcept {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5];
}
inline void add_scaled(Vector6& to, double s, const Vector6& x) noexcept {
  to[0] += s * x[0], to[1] += s * x[1], to[2] += s * x[2], to[3] += s * x[3], to[4] += s * x[4], to[5] += s * x[5];
}

// Two motion vectors side by side, element by element in the two lanes of one vector (lanes.hpp): RNEA's velocity and
// acceleration go through the same transform and the same inertia, so one instruction does both (RNEA 5,090 -> 3,985
// instructions for the UR5). Lane 0 is the velocity, lane 1 the acceleration. The formulas are written once, for one
// vector and for a pair (namespace formula): the same bits on x86-64; a compiler that fuses multiply-adds, as GCC does
// for aarch64, may fuse the two forms differently. Pairs are written and read whole, so they do not meet the
// store-forwarding stall above.
struct MotionPair {
  Lanes e[6];
};

namespace formula {
// The formulas once, for the elements of one vector (E = double) or of a pair side by side (E = Lanes).

// Motion vector from parent to child coordinates: [R^T w; R^T (v - t x w)].
template <typename E>
inline void motion_to_child(const Pose3& T, const E* m, E* out) noexcept {
  const Eigen::Matrix3d& R = T.R;
  const Eigen::Vector3d& t = T.t;
  const E u0 = m[3] - (t[1] * m[2] - t[2] * m[1]);
  const E u1 = m[4] - (t[2] * m[0] - t[0] * m[2]);
  const E u2 = m[5] - (t[0] * m[1] - t[1] * m[0]);
  const E o0 = R(0, 0) * m[0] + R(1, 0) * m[1] + R(2, 0) * m[2], o1 = R(0, 1) * m[0] + R(1, 1) * m[1] + R(2, 1) * m[2],
          o2 = R(0, 2) * m[0] + R(1, 2) * m[1] + R(2, 2) * m[2], o3 = R(0, 0) * u0 + R(1, 0) * u1 + R(2, 0) * u2,
          o4 = R(0, 1) * u0 + R(1, 1) * u1 + R(2, 1) * u2, o5 = R(0, 2) * u0 + R(1, 2) * u1 + R(2, 2) * u2;
  out[0] = o0, out[1] = o1, out[2] = o2, out[3] = o3, out[4] = o4, out[5] = o5;
}

// Rigid-body inertia times a motion vector (momentum about the frame origin): [I w + h x u; m u - h x w].
template <typename E>
inline void inertia_times(const RigidInertia& b, const E* v, E* out) noexcept {
  const Eigen::Matrix3d& I = b.I;
  const Eigen::Vector3d& h = b.h;
  const E o0 = I(0, 0) * v[0] + I(0, 1) * v[1] + I(0, 2) * v[2] + (h[1] * v[5] - h[2] * v[4]),
          o1 = I(1, 0) * v[0] + I(1, 1) * v[1] + I(1, 2) * v[2] + (h[2] * v[3] - h[0] * v[5]),
          o2 = I(2, 0) * v[0] + I(2, 1) * v[1] + I(2, 2) * v[2] + (h[0] * v[4] - h[1] * v[3]),
          o3 = b.mass * v[3] - (h[1] * v[2] - h[2] * v[1]), o4 = b.mass * v[4] - (h[2] * v[0] - h[0] * v[2]),
          o5 = b.mass * v[5] - (h[0] * v[1] - h[1] * v[0]);
  out[0] = o0, out[1] = o1, out[2] = o2, out[3] = o3, out[4] = o4, out[5] = o5;
}
}  // namespace formula

inline Vector6 motion_to_child(const Pose3& T, const Vector6& m) noexcept {
  Vector6 out;
  formula::motion_to_child(T, m.data(), out.data());
  return out;
}
inline MotionPair motion_to_child(const Pose3& T, const MotionPair& m) noexcept {
  MotionPair out;
  formula::motion_to_child(T, m.e, out.e);
  // cppcheck-suppress uninitvar ; the formula wrote every lane of out.e
  return out;
}
inline Vector6 inertia_times(const RigidInertia& b, const Vector6& v) noexcept {
  Vector6 out;
  formula::inertia_times(b, v.data(), out.data());
  return out;
}
inline MotionPair inertia_times(const RigidInertia& b, const MotionPair& v) noexcept {
  MotionPair out;
  formula::inertia_times(b, v.e, out.e);
  // cppcheck-suppress uninitvar ; the formula wrote every lane of out.e
  return out;
}

// Force vector from child to parent coordinates: [R n + t x R f; R f].
inline Vector6 force_to_parent(const Pose3& T, const Vector6& f) noexcept {
  const Eigen::Matrix3d& R = T.R;
  const Eigen::Vector3d& t = T.t;
  const double g0 = R(0, 0) * f[3] + R(0, 1) * f[4] + R(0, 2) * f[5];
  const double g1 = R(1, 0) * f[3] + R(1, 1) * f[4] + R(1, 2) * f[5];
  const double g2 = R(2, 0) * f[3] + R(2, 1) * f[4] + R(2, 2) * f[5];
  Vector6 out;
  out << R(0, 0) * f[0] + R(0, 1) * f[1] + R(0, 2) * f[2] + (t[1] * g2 - t[2] * g1),
      R(1, 0) * f[0] + R(1, 1) * f[1] + R(1, 2) * f[2] + (t[2] * g0 - t[0] * g2),
      R(2, 0) * f[0] + R(2, 1) * f[1] + R(2, 2) * f[2] + (t[0] * g1 - t[1] * g0), g0, g1, g2;
  return out;
}

// Force cross product v x* f = [w x n + u x g; w x g] for v = [w; u], f = [n; g]; `put(k, x)` receives element k.
namespace formula {
template <typename Motion, typename Force, typename Put>
inline void cross_force(const Motion& v, const Force& f, const Put& put) noexcept {
  put(0, v(1) * f(2) - v(2) * f(1) + (v(4) * f(5) - v(5) * f(4)));
  put(1, v(2) * f(0) - v(0) * f(2) + (v(5) * f(3) - v(3) * f(5)));
  put(2, v(0) * f(1) - v(1) * f(0) + (v(3) * f(4) - v(4) * f(3)));
  put(3, v(1) * f(5) - v(2) * f(4));
  put(4, v(2) * f(3) - v(0) * f(5));
  put(5, v(0) * f(4) - v(1) * f(3));
}
}  // namespace formula

inline Vector6 cross_force(const Vector6& v, const Vector6& f) noexcept {
  Vector6 out;
  formula::cross_force([&](int k) { return v[k]; }, [&](int k) { return f[k]; }, [&](int k, double x) { out[k] = x; });
  return out;
}

// f = I a + v x* I v from the pairs (v, a) and (I v, I a), read from their lanes where they are.
inline void momentum_rate(const MotionPair& va, const MotionPair& momenta, Vector6& f) noexcept {
  formula::cross_force([&](int k) { return va.e[k][0]; }, [&](int k) { return momenta.e[k][0]; },
                       [&](int k, double x) { f[k] = momenta.e[k][1] + x; });
}

// v x (e_k) for the unit motion e_k of a DOF (k = Segment::subspace_index): the velocity-product
// acceleration of a joint moving at unit rate, written out (e_2: rotation about z, e_5: along z).
inline Vector6 cross_unit_motion(const Vector6& v, int k) noexcept {
  Vector6 out;
  if (k == 2) {
    out << v[1], -v[0], 0.0, v[4], -v[3], 0.0;
  } else {
    out << 0.0, 0.0, 0.0, v[1], -v[0], 0.0;
  }
  return out;
}

// The joint's own motion added to the pair [v, a] (k = Segment::subspace_index): v += qd e_k and
// a += qdd e_k + qd (v x e_k), with v x e_k as in cross_unit_motion(). Whole pairs at constant indices only: a lane
// written on its own and the pair then read whole waits for a failed store forwarding, and a variable index keeps the
// pair out of registers (both cost RNEA's forward recursion more than its arithmetic). The velocity lane adds 0 v.
inline void add_joint_motion(MotionPair& x, int k, double qd, double qdd) noexcept {
  const Lanes rate{0.0, qd};
  const auto velocity = [&](int i) { return Lanes{x.e[i][0], x.e[i][0]}; };
  const Lanes v0 = velocity(0), v1 = velocity(1);
  if (k == 2) {
    const Lanes v3 = velocity(3), v4 = velocity(4);
    x.e[0] += rate * v1;
    x.e[1] -= rate * v0;
    x.e[3] += rate * v4;
    x.e[4] -= rate * v3;
    x.e[2] += Lanes{qd, qdd};
  } else {
    x.e[3] += rate * v1;
    x.e[4] -= rate * v0;
    x.e[5] += Lanes{qd, qdd};
  }
}

// Column k of the 6x6 rigid-body inertia: the momentum of a unit motion e_k.
inline Vector6 inertia_column(const RigidInertia& b, int k) noexcept {
  Vector6 out;
  if (k == 2) {
    out << b.I.col(2), -b.h.y(), b.h.x(), 0.0;
  } else {
    out << b.h.y(), -b.h.x(), 0.0, 0.0, 0.0, b.mass;
  }
  return out;
}

// The rigid-body inertia as an articulated one: [I [h]x; [h]x^T m 1].
inline ArticulatedInertia articulated(const RigidInertia& b) noexcept {
  ArticulatedInertia out;
  out.A = b.I;
  out.B = skew(b.h);
  out.C = b.mass * Eigen::Matrix3d::Identity();
  return out;
}

// Ia x for an x with no z components (x[2] = x[5] = 0): the velocity product v x (qd e_k) of a DOF about or along z.
inline Vector6 articulated_times_xy(const ArticulatedInertia& Ia, const Vector6& x) noexcept {
  const Eigen::Matrix3d& A = Ia.A;
  const Eigen::Matrix3d& B = Ia.B;
  const Eigen::Matrix3d& C = Ia.C;
  Vector6 out;
  out << A(0, 0) * x[0] + A(0, 1) * x[1] + B(0, 0) * x[3] + B(0, 1) * x[4],
      A(1, 0) * x[0] + A(1, 1) * x[1] + B(1, 0) * x[3] + B(1, 1) * x[4],
      A(2, 0) * x[0] + A(2, 1) * x[1] + B(2, 0) * x[3] + B(2, 1) * x[4],
      B(0, 0) * x[0] + B(1, 0) * x[1] + C(0, 0) * x[3] + C(0, 1) * x[4],
      B(0, 1) * x[0] + B(1, 1) * x[1] + C(1, 0) * x[3] + C(1, 1) * x[4],
      B(0, 2) * x[0] + B(1, 2) * x[1] + C(2, 0) * x[3] + C(2, 1) * x[4];
  return out;
}

// Column k of Ia: the force of the unit motion e_k.
inline Vector6 articulated_column(const ArticulatedInertia& Ia, int k) noexcept {
  Vector6 out;
  if (k < 3) {
    out << Ia.A(0, k), Ia.A(1, k), Ia.A(2, k), Ia.B(k, 0), Ia.B(k, 1), Ia.B(k, 2);
  } else {
    out << Ia.B(0, k - 3), Ia.B(1, k - 3), Ia.B(2, k - 3), Ia.C(0, k - 3), Ia.C(1, k - 3), Ia.C(2, k - 3);
  }
  return out;
}

// Ia -= s U U^T. A and C stay symmetric: their lower triangles are copies of the upper ones.
inline void subtract_outer(ArticulatedInertia& Ia, const Vector6& U, double s) noexcept {
  const double u0 = U[0], u1 = U[1], u2 = U[2], u3 = U[3], u4 = U[4], u5 = U[5];
  const double s0 = s * u0, s1 = s * u1, s2 = s * u2, s3 = s * u3, s4 = s * u4, s5 = s * u5;
  Eigen::Matrix3d& A = Ia.A;
  Eigen::Matrix3d& B = Ia.B;
  Eigen::Matrix3d& C = Ia.C;
  const double a00 = A(0, 0) - s0 * u0, a01 = A(0, 1) - s1 * u0, a02 = A(0, 2) - s2 * u0;
  const double a11 = A(1, 1) - s1 * u1, a12 = A(1, 2) - s2 * u1, a22 = A(2, 2) - s2 * u2;
  const double c00 = C(0, 0) - s3 * u3, c01 = C(0, 1) - s4 * u3, c02 = C(0, 2) - s5 * u3;
  const double c11 = C(1, 1) - s4 * u4, c12 = C(1, 2) - s5 * u4, c22 = C(2, 2) - s5 * u5;
  A << a00, a01, a02, a01, a11, a12, a02, a12, a22;
  C << c00, c01, c02, c01, c11, c12, c02, c12, c22;
  B(0, 0) -= s3 * u0, B(1, 0) -= s3 * u1, B(2, 0) -= s3 * u2;
  B(0, 1) -= s4 * u0, B(1, 1) -= s4 * u1, B(2, 1) -= s4 * u2;
  B(0, 2) -= s5 * u0, B(1, 2) -= s5 * u1, B(2, 2) -= s5 * u2;
}

// Adds the inertia b of a child frame (T: the child frame in the parent's) to `parent`, in the parent frame:
// h' = R h + m t and, with [a]x[b]x = b a^T - (a.b) 1,
// I' = R I R^T - [Rh]x[t]x - [t]x[Rh]x - m [t]x^2. The 6x6 form X^T I X costs about three times more.
inline void add_to_parent(const Pose3& T, const RigidInertia& b, RigidInertia& parent) noexcept {
  const Eigen::Vector3d Rh = T.R * b.h;
  const Eigen::Vector3d& t = T.t;
  const Eigen::Matrix3d outer = t * Rh.transpose();
  parent.I.noalias() += T.R * b.I * T.R.transpose();
  parent.I -= outer + outer.transpose() + b.mass * (t * t.transpose());
  parent.I.diagonal().array() += 2.0 * Rh.dot(t) + b.mass * t.squaredNorm();
  parent.h += Rh + b.mass * t;
  parent.mass += b.mass;
}

// An articulated inertia [A B; B^T C] with its blocks turned into another frame's axes, R A R^T, R B R^T, R C R^T:
// A and C side by side (lane 0 and lane 1), as the congruences of two symmetric matrices.
struct TurnedArticulated {
  Lanes AC[3][3];
  double B[3][3];
};

// Turned by any rotation R.
inline void turn(const Eigen::Matrix3d& R, const ArticulatedInertia& Ia, TurnedArticulated& out) noexcept {
  Lanes N[3][3];  // [A; C] R^T
  for (int i = 0; i < 3; ++i) {
    const Lanes m0{Ia.A(i, 0), Ia.C(i, 0)}, m1{Ia.A(i, 1), Ia.C(i, 1)}, m2{Ia.A(i, 2), Ia.C(i, 2)};
    for (int j = 0; j < 3; ++j) N[i][j] = m0 * R(j, 0) + m1 * R(j, 1) + m2 * R(j, 2);
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = i; j < 3; ++j) {
      out.AC[i][j] = R(i, 0) * N[0][j] + R(i, 1) * N[1][j] + R(i, 2) * N[2][j];
      out.AC[j][i] = out.AC[i][j];
    }
  }
  const Eigen::Matrix3d B1 = R * Ia.B * R.transpose();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out.B[i][j] = B1(i, j);
  }
}

// Turned by P Rz(q), P a signed permutation: the axis frames of DH and URDF arms. Rz mixes only x and y: the
// symmetric part of each x-y block turns through the double angle, its antisymmetric part not at all. P moves entry
// (a, b) of Rz X Rz^T to (row_of[a], row_of[b]) and flips its sign where P does; those signs go into six of the
// turn's coefficients, so that the permutation costs nothing but where the entries are written.
// (UR5 ABA: 8,560 -> 7,910 instructions per call, 5-8 % less time.)
inline void turn(const SignedPermutation& P, const SinCos& about_z, const ArticulatedInertia& Ia,
                 TurnedArticulated& out) noexcept {
  const double c = about_z.cos;
  const double s = about_z.sin;
  const double c2 = (c - s) * (c + s);
  const double s2 = 2.0 * c * s;
  // Coefficients of the entries (0, 1), (0, 2), (1, 2) and their mirrors, with P's signs in them.
  const double c2_01 = P.sign_xy * c2, s2_01 = P.sign_xy * s2;
  const double c_02 = P.sign_xz * c, s_02 = P.sign_xz * s;
  const double c_12 = P.sign_yz * c, s_12 = P.sign_yz * s;
  const std::size_t r0 = P.row_of[0], r1 = P.row_of[1], r2 = P.row_of[2];
  const Lanes x00{Ia.A(0, 0), Ia.C(0, 0)}, x01{Ia.A(0, 1), Ia.C(0, 1)}, x02{Ia.A(0, 2), Ia.C(0, 2)};
  const Lanes x11{Ia.A(1, 1), Ia.C(1, 1)}, x12{Ia.A(1, 2), Ia.C(1, 2)}, x22{Ia.A(2, 2), Ia.C(2, 2)};
  const Lanes mean = 0.5 * (x00 + x11);
  const Lanes half_difference = 0.5 * (x00 - x11);
  const Lanes turned_difference = c2 * half_difference - s2 * x01;
  out.AC[r0][r0] = mean + turned_difference;
  out.AC[r1][r1] = mean - turned_difference;
  out.AC[r0][r1] = out.AC[r1][r0] = s2_01 * half_difference + c2_01 * x01;
  out.AC[r0][r2] = out.AC[r2][r0] = c_02 * x02 - s_02 * x12;
  out.AC[r1][r2] = out.AC[r2][r1] = s_12 * x02 + c_12 * x12;
  out.AC[r2][r2] = x22;
  const Eigen::Matrix3d& B = Ia.B;
  const double b_mean = 0.5 * (B(0, 0) + B(1, 1));
  const double b_half_difference = 0.5 * (B(0, 0) - B(1, 1));
  const double b_symmetric = 0.5 * (B(0, 1) + B(1, 0));
  const double b_antisymmetric = 0.5 * (B(0, 1) - B(1, 0));
  const double b_turned_difference = c2 * b_half_difference - s2 * b_symmetric;
  const double b_turned_symmetric = s2_01 * b_half_difference + c2_01 * b_symmetric;
  const double b_signed_antisymmetric = P.sign_xy * b_antisymmetric;
  out.B[r0][r0] = b_mean + b_turned_difference;
  out.B[r1][r1] = b_mean - b_turned_difference;
  out.B[r0][r1] = b_turned_symmetric + b_signed_antisymmetric;
  out.B[r1][r0] = b_turned_symmetric - b_signed_antisymmetric;
  out.B[r0][r2] = c_02 * B(0, 2) - s_02 * B(1, 2);
  out.B[r1][r2] = s_12 * B(0, 2) + c_12 * B(1, 2);
  out.B[r2][r0] = c_02 * B(2, 0) - s_02 * B(2, 1);
  out.B[r2][r1] = s_12 * B(2, 0) + c_12 * B(2, 1);
  out.B[r2][r2] = B(2, 2);
}

// Adds a turned child inertia (t: the child's origin in the parent frame) to the parent's: X^T Ia X with the motion
// transform X = blockdiag(R^T, R^T) [1 0; -K 1], K = [t]x, in 3x3 blocks. With the turned blocks A1, B1, C1:
// C' = C1, B' = B1 + K C1, A' = A1 + K B1^T - B' K. K C1 and K B1^T go side by side in lanes; - B' K = (K B'^T)^T.
// (With Eigen's 3 x 3 products ABA took 9,970 instructions per UR5 call instead of 8,920.)
inline void add_moved_to_parent(const Eigen::Vector3d& t, const TurnedArticulated& turned,
                                ArticulatedInertia& parent) noexcept {
  // K C1 and K B1^T side by side: K x = t x (column of x).
  Lanes KX[3][3];
  for (int j = 0; j < 3; ++j) {
    const Lanes x0{turned.AC[0][j][1], turned.B[j][0]}, x1{turned.AC[1][j][1], turned.B[j][1]},
        x2{turned.AC[2][j][1], turned.B[j][2]};
    KX[0][j] = t[1] * x2 - t[2] * x1;
    KX[1][j] = t[2] * x0 - t[0] * x2;
    KX[2][j] = t[0] * x1 - t[1] * x0;
  }
  double B2[3][3];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) B2[i][j] = turned.B[i][j] + KX[i][j][0];
  }
  // B2 K = -(K B2^T)^T, K^T = -K.
  double KB2t[3][3];
  for (int j = 0; j < 3; ++j) {
    KB2t[0][j] = t[1] * B2[j][2] - t[2] * B2[j][1];
    KB2t[1][j] = t[2] * B2[j][0] - t[0] * B2[j][2];
    KB2t[2][j] = t[0] * B2[j][1] - t[1] * B2[j][0];
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = i; j < 3; ++j) {
      const Lanes& ac = turned.AC[i][j];
      const double a = ac[0] + KX[i][j][1] + KB2t[j][i];
      parent.A(i, j) += a;
      if (j != i) parent.A(j, i) += a;
      parent.C(i, j) += ac[1];
      if (j != i) parent.C(j, i) += ac[1];
    }
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) parent.B(i, j) += B2[i][j];
  }
}

}  // namespace arkin::kinematics::spatial
