// Fixed-step integrators of the model's equations of motion (with its viscous friction).
//
// `torque(t, q, qd, tau)` is any callable filling tau (model.dof, N m | N) with the applied joint forces
// at time t (s); it is called once per stage (RK4: four times per step, at t, t + dt/2, t + dt/2, t + dt).
// q, qd are advanced in place by one step of dt seconds. No allocation.
#pragma once

#include "base/status.hpp"
#include "kinematics/dynamics.hpp"

namespace arkin::kinematics {

enum class Integrator : std::uint8_t { kSemiImplicitEuler, kRk4 };
const char* to_string(Integrator integrator) noexcept;

// qd += dt qdd(q, qd); q += dt qd (symplectic Euler). `qdd_out` gets qdd at the start of the step.
template <typename TorqueFn>
Status step_semi_implicit_euler(const RobotModel& model, KinData& data, double t, double dt, JointVector& q,
                                JointVector& qd, TorqueFn&& torque, JointVector& qdd_out) noexcept {
  JointVector tau(model.dof);
  torque(t, q, qd, tau);
  if (Status st = forward_dynamics(model, data, q, qd, tau); !st) return st;
  qdd_out = data.qdd;
  qd += dt * data.qdd;
  q += dt * qd;
  return Status::ok();
}

// Classical fourth-order Runge-Kutta on (q, qd).
template <typename TorqueFn>
Status step_rk4(const RobotModel& model, KinData& data, double t, double dt, JointVector& q, JointVector& qd,
                TorqueFn&& torque, JointVector& qdd_out) noexcept {
  const int n = model.dof;
  JointVector tau(n), k1q(n), k1v(n), k2q(n), k2v(n), k3q(n), k3v(n), k4q(n), k4v(n), qs(n), vs(n);
  auto stage = [&](double ts, const JointVector& qi, const JointVector& vi, JointVector& kq, JointVector& kv) {
    torque(ts, qi, vi, tau);
    const Status st = forward_dynamics(model, data, qi, vi, tau);
    kq = vi;
    kv = data.qdd;
    return st;
  };
  if (Status st = stage(t, q, qd, k1q, k1v); !st) return st;
  qdd_out = k1v;
  qs = q + 0.5 * dt * k1q;
  vs = qd + 0.5 * dt * k1v;
  if (Status st = stage(t + 0.5 * dt, qs, vs, k2q, k2v); !st) return st;
  qs = q + 0.5 * dt * k2q;
  vs = qd + 0.5 * dt * k2v;
  if (Status st = stage(t + 0.5 * dt, qs, vs, k3q, k3v); !st) return st;
  qs = q + dt * k3q;
  vs = qd + dt * k3v;
  if (Status st = stage(t + dt, qs, vs, k4q, k4v); !st) return st;
  q += (dt / 6.0) * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
  qd += (dt / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  return Status::ok();
}

template <typename TorqueFn>
Status integrate_step(Integrator integrator, const RobotModel& model, KinData& data, double t, double dt,
                      JointVector& q, JointVector& qd, TorqueFn&& torque, JointVector& qdd_out) noexcept {
  return integrator == Integrator::kRk4 ? step_rk4(model, data, t, dt, q, qd, torque, qdd_out)
                                        : step_semi_implicit_euler(model, data, t, dt, q, qd, torque, qdd_out);
}

}  // namespace arkin::kinematics
