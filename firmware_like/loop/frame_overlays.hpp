// The on-frame information of the loop, drawn after the robot: marker and frame axes, the status panel
// (mode, base and sensor state, IK status and error), the dynamics overlays the scene asks for ([overlays]:
// velocity and acceleration arrows at the tool and the links' centres of mass, torque arcs about the joint
// axes, reaction forces and moments at every joint and at the mount, effort gauges, the legend), joint
// gauges, the per-stage timing bar against the budgets and the CAN state per node. Labels never overlap.
// No heap (text goes through fixed stack buffers), bounded by the number of markers, joints and nodes.
#pragma once

#include <array>
#include <cstdint>

#include "firmware_like/loop/frame_pipeline.hpp"

namespace arkin::loop {

// Labels placed and labels left out for want of room (render/label_layout.hpp).
struct OverlayCounts {
  std::size_t labels_placed = 0, labels_dropped = 0;
};

// `stage_ns`: the timings the bar shows (the previous frame's: this frame's are not finished yet).
OverlayCounts draw_frame_overlays(const PipelineModel& model, const PipelineWorkspace& ws, const CanSnapshot* can,
                                  const std::array<std::int64_t, kStageCount>& stage_ns, ImageView<Rgb8> out) noexcept;

}  // namespace arkin::loop
