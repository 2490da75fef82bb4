// The firmware build draws no latency plot (OpenCV drawing); the summary carries the same percentiles.
#include "firmware_like/loop/latency_plot.hpp"

namespace arkin::telemetry {

bool latency_plot_in_build() {
  return false;
}

bool write_latency_plot(const std::string& path, const std::vector<const StageCounter*>& /*stages*/,
                        std::string& error) {
  error = path + ": the latency plot is not in this build (firmware build without OpenCV)";
  return false;
}

}  // namespace arkin::telemetry
