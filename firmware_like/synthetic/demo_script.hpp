// The demo's scripted hand: where the camera, marker 0 (robot base) and marker 1 (the hand-held target)
// are at time t, for the synthetic camera. One 24 s cycle walks through every case the loop must handle:
//
//   0 – 6 s   circle in the arm's reach, tool pointing down          (tracking)
//   6 – 9 s   figure-eight with a tilting tool                       (tracking, orientation)
//   9 – 12 s  out of reach (1.15x, away from the camera) and back    (unreachable -> nearest pose, flagged)
//  12 – 14 s  marker 1 covered by the hand                           (sensor lost -> hold)
//  14 – 14.1 s marker 1 appears 35 cm away for a few frames          (a jump -> rejected)
//  16 – 17 s  marker 0 covered                                       (base holds its last pose, then lost)
//  17 – 19 s  through the wrist-singular pose above the base          (singular IK)
//  19 – 24 s  circle again
//
// Frames: camera in OpenCV convention; markers lie on the table (z up out of the marker face).
#pragma once

#include "base/pose.hpp"

namespace arkin::demo {

struct ScriptedFrame {
  Pose3 T_cam_marker0;  // the robot base marker on the table
  Pose3 T_cam_marker1;  // the hand-held target marker
  Pose3 T_base_target;  // ground truth: the commanded tool pose in the base frame
  bool marker0_visible = true;
  bool marker1_visible = true;
  bool target_reachable = true;  // by construction of the script (reach given below)
  const char* phase = "";
};

inline constexpr double kCycleSeconds = 24.0;

// `reach_m`: the arm's reach (the script scales its paths to it). Deterministic, no heap.
ScriptedFrame demo_script(double t_seconds, double reach_m) noexcept;

// The fixed camera: 1.0 m from the base, looking down at 50 degrees.
Pose3 demo_camera_from_table() noexcept;

}  // namespace arkin::demo
