#include "kinematics/dynamics.hpp"

#include "kinematics/forward_kinematics.hpp"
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

double dof_value(const Segment& s, const JointVector& v) noexcept {
  return s.dof >= 0 ? v[s.dof] : 0.0;
}

}  // namespace

Status update_segment_transforms(const RobotModel& model, KinData& data, const JointVector& q) noexcept {
  if (!sized(model, q)) return {StatusCode::kInvalidArgument, "dynamics: q has the wrong size or is not finite"};
  for (std::size_t i = 0; i < model.segments.size(); ++i) {
    const Segment& s = model.segments[i];
    data.T_parent_child[i] = child_frame(s, joint_frame(s, s.dof >= 0 ? q[s.dof] : 0.0));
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
  for (std::size_t i = 0; i < n; ++i) {
    const Segment& s = model.segments[i];
    const Pose3& T = data.T_parent_child[i];
    const Vector6 vJ = s.S * dof_value(s, qd);
    if (s.parent < 0) {
      data.v[i] = vJ;
      data.a[i] = spatial::motion_to_child(T, a_world) + s.S * dof_value(s, qdd);
    } else {
      const auto p = static_cast<std::size_t>(s.parent);
      data.v[i] = spatial::motion_to_child(T, data.v[p]) + vJ;
      data.a[i] =
          spatial::motion_to_child(T, data.a[p]) + s.S * dof_value(s, qdd) + spatial::cross_motion(data.v[i], vJ);
    }
    data.f[i] =
        spatial::inertia_times(s, data.a[i]) + spatial::cross_force(data.v[i], spatial::inertia_times(s, data.v[i]));
  }
  data.tau.resize(model.dof);
  for (std::size_t i = n; i-- > 0;) {
    const Segment& s = model.segments[i];
    if (s.dof >= 0) data.tau[s.dof] = s.S.dot(data.f[i]) + model.armature[static_cast<std::size_t>(s.dof)] * qdd[s.dof];
    if (s.parent >= 0) {
      data.f[static_cast<std::size_t>(s.parent)] += spatial::force_to_parent(data.T_parent_child[i], data.f[i]);
    }
  }
  return Status::ok();
}

Status crba(const RobotModel& model, KinData& data, const JointVector& q) noexcept {
  if (Status st = update_segment_transforms(model, data, q); !st) return st;
  const std::size_t n = model.segments.size();
  for (std::size_t i = 0; i < n; ++i) data.IA[i] = spatial::inertia_matrix(model.segments[i]);
  for (std::size_t i = n; i-- > 0;) {
    const int p = model.segments[i].parent;
    if (p >= 0) {
      const Matrix6 X = spatial::motion_transform(data.T_parent_child[i]);
      data.IA[static_cast<std::size_t>(p)].noalias() += X.transpose() * data.IA[i] * X;
    }
  }
  data.M.setZero(model.dof, model.dof);
  for (std::size_t i = n; i-- > 0;) {
    const Segment& s = model.segments[i];
    if (s.dof < 0) continue;
    Vector6 F = data.IA[i] * s.S;
    data.M(s.dof, s.dof) = s.S.dot(F) + model.armature[static_cast<std::size_t>(s.dof)];
    std::size_t j = i;
    while (model.segments[j].parent >= 0) {
      F = spatial::force_to_parent(data.T_parent_child[j], F);
      j = static_cast<std::size_t>(model.segments[j].parent);
      const Segment& sj = model.segments[j];
      if (sj.dof >= 0) {
        data.M(s.dof, sj.dof) = sj.S.dot(F);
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
  for (std::size_t i = 0; i < n; ++i) {
    const Segment& s = model.segments[i];
    const Vector6 vJ = s.S * dof_value(s, qd);
    data.v[i] =
        s.parent < 0
            ? vJ
            : Vector6(spatial::motion_to_child(data.T_parent_child[i], data.v[static_cast<std::size_t>(s.parent)]) +
                      vJ);
    data.c[i] = spatial::cross_motion(data.v[i], vJ);
    data.IA[i] = spatial::inertia_matrix(s);
    data.pA[i] = spatial::cross_force(data.v[i], spatial::inertia_times(s, data.v[i]));
  }
  for (std::size_t i = n; i-- > 0;) {
    const Segment& s = model.segments[i];
    Matrix6 Ia = data.IA[i];
    Vector6 pa = data.pA[i];
    if (s.dof >= 0) {
      data.U[i] = data.IA[i] * s.S;
      data.D[i] = s.S.dot(data.U[i]) + model.armature[static_cast<std::size_t>(s.dof)];
      if (!(data.D[i] > 1e-12)) return {StatusCode::kInvalidArgument, "aba: a DOF moves no mass or inertia"};
      data.u[i] = tau[s.dof] - s.S.dot(data.pA[i]);
      Ia.noalias() -= data.U[i] * data.U[i].transpose() / data.D[i];
      pa += Ia * data.c[i] + data.U[i] * (data.u[i] / data.D[i]);
    }
    if (s.parent >= 0) {
      const auto p = static_cast<std::size_t>(s.parent);
      const Matrix6 X = spatial::motion_transform(data.T_parent_child[i]);
      data.IA[p].noalias() += X.transpose() * Ia * X;
      data.pA[p] += spatial::force_to_parent(data.T_parent_child[i], pa);
    }
  }
  data.qdd.resize(model.dof);
  const Vector6 a_world = base_acceleration(model);
  for (std::size_t i = 0; i < n; ++i) {
    const Segment& s = model.segments[i];
    const Vector6& a_parent = s.parent < 0 ? a_world : data.a[static_cast<std::size_t>(s.parent)];
    data.a[i] = spatial::motion_to_child(data.T_parent_child[i], a_parent) + data.c[i];
    if (s.dof >= 0) {
      const double qdd = (data.u[i] - data.U[i].dot(data.a[i])) / data.D[i];
      data.qdd[s.dof] = qdd;
      data.a[i] += s.S * qdd;
    }
  }
  return Status::ok();
}

Status forward_dynamics(const RobotModel& model, KinData& data, const JointVector& q, const JointVector& qd,
                        const JointVector& tau) noexcept {
  if (!sized(model, qd) || !sized(model, tau)) {
    return {StatusCode::kInvalidArgument, "forward_dynamics: qd or tau has the wrong size or is not finite"};
  }
  JointVector applied = tau;
  for (int k = 0; k < model.dof; ++k) applied[k] -= model.damping[static_cast<std::size_t>(k)] * qd[k];
  return aba(model, data, q, qd, applied);
}

Wrench joint_reaction(const RobotModel& model, const KinData& data, int joint) noexcept {
  const Joint& j = model.joints[static_cast<std::size_t>(joint)];
  const auto s = static_cast<std::size_t>(j.last_segment);
  const Vector6 f = spatial::force_to_parent(model.segments[s].T_joint_child, data.f[s]);
  return {f.tail<3>(), f.head<3>()};
}

Energy energy(const RobotModel& model, KinData& data, const JointVector& q, const JointVector& qd) noexcept {
  Energy e;
  if (!sized(model, q) || !sized(model, qd)) return e;
  (void)forward_kinematics(model, data, q);
  for (std::size_t i = 0; i < model.segments.size(); ++i) {
    const Segment& s = model.segments[i];
    const Vector6 vJ = s.S * dof_value(s, qd);
    data.v[i] =
        s.parent < 0
            ? vJ
            : Vector6(spatial::motion_to_child(data.T_parent_child[i], data.v[static_cast<std::size_t>(s.parent)]) +
                      vJ);
    e.kinetic += 0.5 * data.v[i].dot(spatial::inertia_times(s, data.v[i]));
    if (s.dof >= 0) e.kinetic += 0.5 * model.armature[static_cast<std::size_t>(s.dof)] * qd[s.dof] * qd[s.dof];
    const Pose3& T = data.T_world_child[i];
    e.potential -= model.gravity.dot(T.R * s.first_moment + s.mass * T.t);
  }
  return e;
}

}  // namespace arkin::kinematics
