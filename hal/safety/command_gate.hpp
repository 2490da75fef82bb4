// The one gate every joint target passes before it reaches a drive (ARCHITECTURE.md §6):
//   finite -> inside joint limits (clamped, counted) -> velocity and acceleration limited per joint,
//   which also rate-limits each step against the previous target (|dq| <= v_max * period); |dv| <= a_max * period
//   in every cycle, so a target that lands inside a moving joint's braking distance is passed and come back to
//   (the joint limits' clamp is the one exception, which the braking cap keeps from binding: a joint never moves
//   faster than it can stop on its previous target, inside the limits) ->
//   stale-target watchdog: a request older than stale_hold_ns is replaced by the last valid one (hold);
//   older than stale_stop_ns, the joints decelerate at a_max to a stop where they are.
// Per cycle: gate_targets() is a free function over GateModel (const) + GateState; no heap, no locks.
// Units: rad, rad/s, rad/s^2, ns.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "hal/limits.hpp"

namespace arkin::hal {

using JointArray = std::array<double, limits::kMaxNodes>;

struct JointLimits {
  double q_min = -3.0;  // rad
  double q_max = 3.0;   // rad
  double v_max = 1.0;   // rad/s, > 0
  double a_max = 5.0;   // rad/s^2, > 0
};

struct GateModel {
  std::size_t joints = 0;
  std::array<JointLimits, limits::kMaxNodes> limits{};
  std::int64_t period_ns = 4'000'000;        // the CAN cycle period
  std::int64_t stale_hold_ns = 50'000'000;   // request older than this: hold the last valid request
  std::int64_t stale_stop_ns = 200'000'000;  // older than this: decelerate to a stop
};

enum GateFlag : std::uint32_t {
  kGateNonFinite = 1u << 0,  // a NaN/inf request was replaced by the last valid one
  kGateClampedToLimits = 1u << 1,
  kGateVelocityLimited = 1u << 2,
  kGateAccelerationLimited = 1u << 3,
  kGateStaleHold = 1u << 4,
  kGateStaleStop = 1u << 5,
  kGateStopping = 1u << 6,  // gate_stop(): decelerating on command (safe state)
};

struct GateState {
  JointArray position{};      // last gated target, rad
  JointArray velocity{};      // its rate, rad/s
  JointArray last_request{};  // last valid (finite, clamped) request
  bool initialised = false;
  // Counters since reset (cycles in which the condition applied to at least one joint).
  std::uint64_t non_finite = 0, clamped = 0, velocity_limited = 0, acceleration_limited = 0, stale_hold = 0,
                stale_stop = 0;
};

// Start-up / after bring-up: the gate starts at the measured joint positions, at rest.
void gate_reset(const GateModel& model, GateState& state, const JointArray& measured) noexcept;

// One cycle: writes the target to send into `out` (model.joints entries) and returns GateFlag bits.
// `request_stamp_ns` is when the request was produced; `now_ns` this cycle's time (same clock).
std::uint32_t gate_targets(const GateModel& model, GateState& state, const JointArray& request,
                           std::int64_t request_stamp_ns, std::int64_t now_ns, JointArray& out) noexcept;

// One cycle of the safe state: decelerate every joint at a_max to rest and hold there.
std::uint32_t gate_stop(const GateModel& model, GateState& state, JointArray& out) noexcept;

}  // namespace arkin::hal
