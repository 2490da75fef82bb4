// The synthetic pen world: ground truth for `arkin pen calibrate`, `arkin pen pick-frame` and
// `arkin registration check` on the synthetic camera (docs/REGISTRATION.md).
//
// World frame = the world marker's frame (flat on the table, z up out of the table). The camera looks down at it
// at about 45 degrees from 0.45 m. The pen is a marker on a stick: its marker frame (pose_ippe.hpp convention) has
// the stick along -y, so the tip sits 12 cm below the marker's centre and 6 mm behind its face (tip_pen).
//
// Pivot script (kPivotSeconds): the tip rests on pivot_world while the pen swings on a cone 12-24 degrees off its
// rest direction, turning about the stick by up to +-20 degrees.
// Pick script (kPickSeconds): the tip moves in, rests 1.6 s on each of the three points of T_world_flange (origin,
// a point on +x, a point in the xy-plane on +y), 0.9 s moves between them; while resting the pen tilts a few
// degrees about the resting tip (a hand does). `PickVariant` moves the third point to make a degenerate pick.
// Deterministic, no heap.
#pragma once

#include <array>

#include "base/pose.hpp"

namespace arkin::pen {

struct PenWorld {
  Pose3 T_cam_world;
  Eigen::Vector3d tip_pen{0.003, -0.120, -0.006};    // the pen's true tip in its marker frame, metres
  Eigen::Vector3d pivot_world{0.02, 0.10, 0.0};      // where the pivot script rests the tip
  Pose3 T_world_flange;                              // the true frame the pick script touches
  std::array<Eigen::Vector3d, 3> pick_points_world;  // origin, on +x, in the xy-plane (+y side)
};

enum class PickVariant { kGood, kCollinear, kTooClose, kWrongSide };

PenWorld pen_world(PickVariant variant = PickVariant::kGood) noexcept;

inline constexpr double kPivotSeconds = 12.0;
inline constexpr double kPickSeconds = 0.6 + 3 * 1.6 + 2 * 0.9 + 0.6;

// T_world_pen during the pivot script at time t (s).
Pose3 pivot_script(const PenWorld& world, double t) noexcept;

struct PickScriptFrame {
  Pose3 T_world_pen;
  int resting_at = -1;  // 0, 1, 2 while the tip rests on that point; -1 while moving
};
PickScriptFrame pick_script(const PenWorld& world, double t) noexcept;

}  // namespace arkin::pen
