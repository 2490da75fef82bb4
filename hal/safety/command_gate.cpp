#include "hal/safety/command_gate.hpp"

#include <algorithm>
#include <cmath>

namespace arkin::hal {

namespace {

// Fastest speed for the next step of dt from which braking by a*dt per step lands exactly on `distance`: speeds
// v, v - a dt, ..., v - m a dt with the last one in [0, a dt], so the step onto the target (and the stop after it)
// stays within a. m is the whole number of steps with m(m+1)/2 <= distance / (a dt^2) <= (m+1)(m+2)/2; for a whole
// m this is m a dt, the discrete form of sqrt(2 a d).
double braking_speed(double distance, double a, double dt) noexcept {
  const double step = a * dt * dt;
  const double m = std::floor(std::sqrt(0.25 + 2.0 * distance / step) - 0.5);
  return distance / ((m + 1.0) * dt) + 0.5 * m * a * dt;
}

// Moves joint j of `state` toward `target` under its limits; returns the flags that applied.
std::uint32_t limit_step(const JointLimits& lim, double dt, double target, double& p, double& v) noexcept {
  std::uint32_t flags = 0;
  const double err = target - p;
  const double speed_cap = std::min(lim.v_max, braking_speed(std::fabs(err), lim.a_max, dt));
  double v_des = err / dt;
  if (std::fabs(v_des) > speed_cap) {
    v_des = std::copysign(speed_cap, v_des);
    if (speed_cap >= lim.v_max) flags |= kGateVelocityLimited;
  }
  double dv = v_des - v;
  const double dv_max = lim.a_max * dt;
  if (std::fabs(dv) > dv_max) {
    dv = std::copysign(dv_max, dv);
    flags |= kGateAccelerationLimited;
  }
  double v_new = v + dv;
  double p_new = p + v_new * dt;
  // Arrive without overshoot when stopping on the target stays within a_max (the braking cap's profile always
  // does). A target that came in closer than the joint's braking distance cannot be: the joint brakes at a_max past
  // it and comes back (the braking cap above then turns it round), rather than stopping in one cycle.
  const bool passes = (err >= 0.0 && p_new > target) || (err <= 0.0 && p_new < target);
  if (passes && std::fabs(err / dt - v) <= dv_max * (1.0 + 1e-9)) p_new = target;
  p_new = std::clamp(p_new, lim.q_min, lim.q_max);
  // Final rate check against the previous target: never more than v_max * dt in one step.
  const double step_max = lim.v_max * dt;
  p_new = std::clamp(p_new, p - step_max, p + step_max);
  v = (p_new - p) / dt;
  p = p_new;
  return flags;
}

}  // namespace

void gate_reset(const GateModel& model, GateState& state, const JointArray& measured) noexcept {
  state = GateState{};
  for (std::size_t j = 0; j < model.joints; ++j) {
    const JointLimits& lim = model.limits[j];
    const double q =
        std::isfinite(measured[j]) ? std::clamp(measured[j], lim.q_min, lim.q_max) : 0.5 * (lim.q_min + lim.q_max);
    state.position[j] = q;
    state.last_request[j] = q;
  }
  state.initialised = true;
}

std::uint32_t gate_targets(const GateModel& model, GateState& state, const JointArray& request,
                           std::int64_t request_stamp_ns, std::int64_t now_ns, JointArray& out) noexcept {
  const double dt = static_cast<double>(model.period_ns) * 1e-9;
  const std::int64_t age = now_ns - request_stamp_ns;
  if (age > model.stale_stop_ns) {
    const std::uint32_t flags = gate_stop(model, state, out);
    ++state.stale_stop;
    return (flags & ~static_cast<std::uint32_t>(kGateStopping)) | kGateStaleStop;
  }
  const bool hold = age > model.stale_hold_ns;
  std::uint32_t flags = hold ? static_cast<std::uint32_t>(kGateStaleHold) : 0u;
  for (std::size_t j = 0; j < model.joints; ++j) {
    const JointLimits& lim = model.limits[j];
    double target = state.last_request[j];
    if (!hold) {
      const double r = request[j];
      if (!std::isfinite(r)) {
        flags |= kGateNonFinite;
      } else {
        target = r;
        if (r < lim.q_min || r > lim.q_max) {
          target = std::clamp(r, lim.q_min, lim.q_max);
          flags |= kGateClampedToLimits;
        }
        state.last_request[j] = target;
      }
    }
    flags |= limit_step(lim, dt, target, state.position[j], state.velocity[j]);
    out[j] = state.position[j];
  }
  if (flags & kGateNonFinite) ++state.non_finite;
  if (flags & kGateClampedToLimits) ++state.clamped;
  if (flags & kGateVelocityLimited) ++state.velocity_limited;
  if (flags & kGateAccelerationLimited) ++state.acceleration_limited;
  if (flags & kGateStaleHold) ++state.stale_hold;
  return flags;
}

std::uint32_t gate_stop(const GateModel& model, GateState& state, JointArray& out) noexcept {
  const double dt = static_cast<double>(model.period_ns) * 1e-9;
  for (std::size_t j = 0; j < model.joints; ++j) {
    const JointLimits& lim = model.limits[j];
    double& v = state.velocity[j];
    const double dv = std::min(std::fabs(v), lim.a_max * dt);
    v -= std::copysign(dv, v);
    double p_new = std::clamp(state.position[j] + v * dt, lim.q_min, lim.q_max);
    v = (p_new - state.position[j]) / dt;
    state.position[j] = p_new;
    state.last_request[j] = p_new;
    out[j] = p_new;
  }
  return kGateStopping;
}

}  // namespace arkin::hal
