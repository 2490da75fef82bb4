// The live view's page: one self-contained HTML file (inline CSS and JS, no CDN, no downloads), embedded in the
// binary. It shows the MJPEG stream (<img>), per-stage latency sparklines (canvas, from the SSE stream) and
// percentiles (from /api/summary), deadline misses, IK status and joint values, detection counts, CAN node states
// and counters, the scene's name and mode.
#pragma once

#include <string_view>

namespace arkin::hal {

extern const std::string_view kLivePage;

}  // namespace arkin::hal
