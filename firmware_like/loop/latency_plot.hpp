// The latency histogram PNG (out/latency.png): one row per stage, the fraction of frames per
// log-spaced latency bin, with p50 / p99 / max marks and the stage budget as a red line.
// Host side (OpenCV drawing), written once at exit.
#pragma once

#include <string>
#include <vector>

#include "base/latency_histogram.hpp"

namespace arkin::telemetry {

// False in the firmware build (no OpenCV drawing): the loop then skips the plot with a note.
bool latency_plot_in_build();

// False with `error` set when the image cannot be written.
bool write_latency_plot(const std::string& path, const std::vector<const StageCounter*>& stages, std::string& error);

}  // namespace arkin::telemetry
