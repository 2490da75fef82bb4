#include "kinematics/dynamics.hpp"

#include "kinematics/sin_cos.hpp"
#include "kinematics/spatial.hpp"

namespace arkin::kinematics {

namespace {

bool sized(const RobotModel& model, const JointVector& v) noexcept {
  return v.size() == model.dof && v.allFinite();
}

Vector6 base_acceleration(const RobotModel& model) noexcept {
  Vector6 a;
  a << Eigen::Vector3d::Zero(), -model.gravity;  // gravity as an upward acceleration of the world
  return a;
}

// Its parent is the world or fixed to it: the segment starts from rest.
bool parent_at_rest(const RobotModel& model, const Segment& s) noexcept {
  return s.parent < 0 || model.segments[static_cast<std::size_t>(s.parent)].fixed_to_world;
}

// A segment's axis frame after its motion by `value`, in its parent's axis frame, written in place.
void set_axis_frame(const Segment& s, double value, const SinCos& sc, Pose3& T) noexcept {
  const Pose3& F = s.T_parent_axis_zero;
  if (s.motion == SegmentMotion::kRevolute) {
    const double sn = sc.sin;
    const double c = sc.cos;
    T.R.col(0).noalias() = c * F.R.col(0) + sn * F.R.col(1);  // F * Rz: columns 0 and 1 mix
    T.R.col(1).noalias() = c * F.R.col(1) - sn * F.R.col(0);
    T.R.col(2) = F.R.col(2);
    T.t = F.t;
    return;
  }
  T = F;
  if (s.motion == SegmentMotion::kPrismatic) T.t += value * F.R.col(2);
}

}  // namespace

Status update_segment_transforms(const RobotModel& model, KinData& data, const JointVector& q) noexcept {
  if (!sized(model, q)) return {StatusCode::kInvalidArgument, "dynamics: q has the wrong size or is not finite"};
  std::array<SinCos, kMaxDof>& turns = data.turns;  // all first: pairs of angles cost what one does
  sin_cos_each(q.data(), model.dof, turns.data());
  for (std::size_t i = 0; i < model.segments.size(); ++i) {
    const Segment& s = model.segments[i];
    const auto k = static_cast<std::size_t>(s.dof >= 0 ? s.dof : 0);
    set_axis_frame(s, s.dof >= 0 ? q[s.dof] : 0.0, turns[k], data.T_parent_axis[i]);
  }
  return Status::ok();
}

Status rnea(const RobotModel& model, KinData& data, const JointVector& q, const JointVector& qd,
            const JointVector& qdd) noexcept {
  if (!sized(model, qd) || !sized(model, qdd)) {
    return {StatusCode::kInvalidArgument, "rnea: qd or qdd has the wrong size or is not finite"};
  }
  if (Status st = update_segment_transforms(model, data, q); !st) return st;
  const Vector6 a_world = base_acceleration(model);
  const std::size_t n = model.segments.size();
  // Velocity and acceleration in the two lanes of one pair: the world is at rest and accelerates upwards.
  spatial::MotionPair world;
  for (int k = 0; k < 6; ++k) world.e[k] = Lanes{0.0, a_world[k]};
  std::array<spatial::MotionPair, kMaxSegments> va;
  for (std::size_t i = 0; i < n; ++i) {
    const Segment& s = model.segments[i];
    if (s.fixed_to_world) {
      // At rest with the world: no velocity and no angular acceleration, only the world's upward acceleration,
      // turned into this frame (the general products' own sums, without their terms in zeros).
      const Lanes* parent = s.parent < 0 ? world.e : va[static_cast<std::size_t>(s.parent)].e;
      const Eigen::Matrix3d& R = data.T_parent_axis[i].R;
      double l[3];
      for (int k = 0; k < 3; ++k) l[k] = R(0, k) * parent[3][1] + R(1, k) * parent[4][1] + R(2, k) * parent[5][1];
      spatial::MotionPair& rest = va[i];
      for (int k = 0; k < 3; ++k) {
        rest.e[k] = Lanes{0.0, 0.0};
        rest.e[3 + k] = Lanes{0.0, l[k]};
      }
      const RigidInertia& body = s.inertia;
      Vector6& f = data.f[i];  // I a = [h x l; m l]
      f << body.h[1] * l[2] - body.h[2] * l[1], body.h[2] * l[0] - body.h[0] * l[2],
          body.h[0] * l[1] - body.h[1] * l[0], body.mass * l[0], body.mass * l[1], body.mass * l[2];
      continue;
    }
    // A parent at rest hands on a zero velocity (its lane is zero), so there is no velocity product to add.
    spatial::MotionPair x =
        spatial::motion_to_child(data.T_parent_axis[i], s.parent < 0 ? world : va[static_cast<std::size_t>(s.parent)]);
    if (s.dof >= 0) spatial::add_joint_motion(x, s.subspace_index, qd[s.dof], qdd[s.dof]);
    const RigidInertia& body = s.inertia;
    const spatial::MotionPair momenta = spatial::inertia_times(body, x);  // I v and I a
    spatial::momentum_rate(x, momenta, data.f[i]);
    va[i] = x;
  }
  data.tau.resize(model.dof);
  for (std::size_t i = n; i-- > 0;) {
    const Segment& s = model.segments[i];
    if (s.dof >= 0) {
      data.tau[s.dof] = data.f[i][s.subspace_index] + model.armature[static_cast<std::size_t>(s.dof)] * qdd[s.dof];
    }
    if (s.parent >= 0) {
      spatial::add(data.f[static_cast<std::size_t>(s.parent)],
                   spatial::force_to_parent(data.T_parent_axis[i], data.f[i]));
    }
  }
  return Status::ok();
}

Status crba(const RobotModel& model, KinData& data, const JointVector& q) noexcept {
  if (Status st = update_segment_transforms(model, data, q); !st) return st;
  const std::size_t n = model.segments.size();
  // Nothing of M lives in a segment fixed to the world: composites stop below those.
  auto moves = [&](int segment) {
    return segment >= 0 && !model.segments[static_cast<std::size_t>(segment)].fixed_to_world;
  };
  for (std::size_t i = 0; i < n; ++i) data.IC[i] = model.segments[i].inertia;
  for (std::size_t i = n; i-- > 0;) {
    const int p = model.segments[i].parent;
    if (moves(p)) {
      spatial::add_to_parent(data.T_parent_axis[i], data.IC[i], data.IC[static_cast<std::size_t>(p)]);
    }
  }
  data.M.setZero(model.dof, model.dof);
  for (std::size_t i = n; i-- > 0;) {
    const Segment& s = model.segments[i];
    if (s.dof < 0) continue;
    Vector6 F = spatial::inertia_column(data.IC[i], s.subspace_index);
    data.M(s.dof, s.dof) = F[s.subspace_index] + model.armature[static_cast<std::size_t>(s.dof)];
    std::size_t j = i;
    while (moves(model.segments[j].parent)) {
      spatial::assign(F, spatial::force_to_parent(data.T_parent_axis[j], F));
      j = static_cast<std::size_t>(model.segments[j].parent);
      const Segment& sj = model.segments[j];
      if (sj.dof >= 0) {
        data.M(s.dof, sj.dof) = F[sj.subspace_index];
        data.M(sj.dof, s.dof) = data.M(s.dof, sj.dof);
      }
    }
  }
  return Status::ok();
}

Status aba(const RobotModel& model, KinData& data, const JointVector& q, const JointVector& qd,
           const JointVector& tau) noexcept {
  if (!sized(model, qd) || !sized(model, tau)) {
    return {StatusCode::kInvalidArgument, "aba: qd or tau has the wrong size or is not finite"};
  }
  if (Status st = update_segment_transforms(model, data, q); !st) return st;
  const std::size_t n = model.segments.size();
  // Segments fixed to the world take no part: their acceleration is the world's, moved.
  for (std::size_t i = 0; i < n; ++i) {
    const Segment& s = model.segments[i];
    if (s.fixed_to_world) continue;
    Vector6 v;
    Vector6 c;
    c.setZero();
    if (parent_at_rest(model, s)) {
      v.setZero();
    } else {
      v = spatial::motion_to_child(data.T_parent_axis[i], data.v[static_cast<std::size_t>(s.parent)]);
      if (s.dof >= 0) spatial::add_scaled(c, qd[s.dof], spatial::cross_unit_motion(v, s.subspace_index));
    }
    if (s.dof >= 0) v[s.subspace_index] += qd[s.dof];
    const RigidInertia& body = s.inertia;
    spatial::assign(data.v[i], v);
    spatial::assign(data.c[i], c);
    data.IA[i] = spatial::articulated(body);
    spatial::assign(data.pA[i], spatial::cross_force(v, spatial::inertia_times(body, v)));
  }
  for (std::size_t i = n; i-- > 0;) {
    const Segment& s = model.segments[i];
    if (s.fixed_to_world) continue;
    ArticulatedInertia& Ia = data.IA[i];  // complete: every child has added itself
    Vector6& pa = data.pA[i];
    if (s.dof >= 0) {
      const int k = s.subspace_index;
      Vector6& U = data.U[i];
      U = spatial::articulated_column(Ia, k);
      const double D = U[k] + model.armature[static_cast<std::size_t>(s.dof)];
      if (!(D > 1e-12)) return {StatusCode::kInvalidArgument, "aba: a DOF moves no mass or inertia"};
      data.D[i] = D;
      data.u[i] = tau[s.dof] - pa[k];
      spatial::add(pa, spatial::articulated_times_xy(Ia, data.c[i]));  // c has no z components
      spatial::subtract_outer(Ia, U, 1.0 / D);
      // pa of the projected inertia: (Ia - U U^T / D) c + U u / D = Ia c + U (u - U.c) / D.
      spatial::add_scaled(pa, (data.u[i] - spatial::dot(U, data.c[i])) / D, U);
    }
    if (!parent_at_rest(model, s)) {
      const auto p = static_cast<std::size_t>(s.parent);
      const Pose3& T = data.T_parent_axis[i];
      spatial::TurnedArticulated turned;
      if (s.axis_origin_permutation && s.motion == SegmentMotion::kRevolute) {
        spatial::turn(*s.axis_origin_permutation, data.turns[static_cast<std::size_t>(s.dof)], Ia,
                      turned);  // T.R = P Rz(q)
      } else {
        spatial::turn(T.R, Ia, turned);
      }
      spatial::add_moved_to_parent(T.t, turned, data.IA[p]);
      spatial::add(data.pA[p], spatial::force_to_parent(T, pa));
    }
  }
  data.qdd.resize(model.dof);
  const Vector6 a_world = base_acceleration(model);
  for (std::size_t i = 0; i < n; ++i) {
    const Segment& s = model.segments[i];
    const Vector6& a_parent = s.parent < 0 ? a_world : data.a[static_cast<std::size_t>(s.parent)];
    Vector6 a = spatial::motion_to_child(data.T_parent_axis[i], a_parent);
    if (!s.fixed_to_world) spatial::add(a, data.c[i]);
    if (s.dof >= 0) {
      const double qdd = (data.u[i] - spatial::dot(data.U[i], a)) / data.D[i];
      data.qdd[s.dof] = qdd;
      a[s.subspace_index] += qdd;
    }
    spatial::assign(data.a[i], a);
  }
  return Status::ok();
}

Status forward_dynamics(const RobotModel& model, KinData& data, const JointVector& q, const JointVector& qd,
                        const JointVector& tau) noexcept {
  if (!sized(model, qd) || !sized(model, tau)) {
    return {StatusCode::kInvalidArgument, "forward_dynamics: qd or tau has the wrong size or is not finite"};
  }
  JointVector applied(model.dof);
  for (int k = 0; k < model.dof; ++k) applied[k] = tau[k] - model.damping[static_cast<std::size_t>(k)] * qd[k];
  return aba(model, data, q, qd, applied);
}

Wrench joint_reaction(const RobotModel& model, const KinData& data, int joint) noexcept {
  const Joint& j = model.joints[static_cast<std::size_t>(joint)];
  const auto s = static_cast<std::size_t>(j.last_segment);
  const Vector6 f = spatial::force_to_parent(model.segments[s].T_joint_axis, data.f[s]);
  return {f.tail<3>(), f.head<3>()};
}

Energy energy(const RobotModel& model, KinData& data, const JointVector& q, const JointVector& qd) noexcept {
  Energy e;
  if (!sized(model, qd) || !update_segment_transforms(model, data, q)) return e;
  std::array<Pose3, kMaxSegments> T_world_axis;
  for (std::size_t i = 0; i < model.segments.size(); ++i) {
    const Segment& s = model.segments[i];
    const Pose3& T = data.T_parent_axis[i];
    Vector6& v = data.v[i];
    if (s.parent < 0) {
      T_world_axis[i] = T;
      v.setZero();
    } else {
      const auto p = static_cast<std::size_t>(s.parent);
      T_world_axis[i] = T_world_axis[p] * T;
      v = spatial::motion_to_child(T, data.v[p]);
    }
    if (s.dof >= 0) {
      v[s.subspace_index] += qd[s.dof];
      e.kinetic += 0.5 * model.armature[static_cast<std::size_t>(s.dof)] * qd[s.dof] * qd[s.dof];
    }
    e.kinetic += 0.5 * v.dot(spatial::inertia_times(s.inertia, v));
    e.potential -= model.gravity.dot(T_world_axis[i].R * s.inertia.h + s.inertia.mass * T_world_axis[i].t);
  }
  return e;
}

}  // namespace arkin::kinematics
