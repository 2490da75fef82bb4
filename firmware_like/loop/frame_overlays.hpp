// The on-frame information of the loop, drawn after the robot: marker and frame axes, the status panel
// (mode, base and sensor state, IK status and error), joint gauges, the tool velocity arrow, the replay's
// joint torques, the per-stage timing bar against the budgets and the CAN state per node.
// No heap (text goes through fixed stack buffers), bounded by the number of markers, joints and nodes.
#pragma once

#include <array>
#include <cstdint>

#include "firmware_like/loop/frame_pipeline.hpp"

namespace arkin::loop {

// `stage_ns`: the timings the bar shows (the previous frame's: this frame's are not finished yet).
void draw_frame_overlays(const PipelineModel& model, const PipelineWorkspace& ws, const CanSnapshot* can,
                         const std::array<std::int64_t, kStageCount>& stage_ns, ImageView<Rgb8> out) noexcept;

}  // namespace arkin::loop
