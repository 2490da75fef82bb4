#include "firmware_like/loop/latency_plot.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "base/output_path.hpp"

namespace arkin::telemetry {
namespace {

constexpr int kWidth = 900;
constexpr int kRowHeight = 110;
constexpr int kLeft = 130;
constexpr int kRight = 20;
constexpr double kMinNs = 1e3;  // axis: 1 us ...
constexpr double kMaxNs = 1e8;  // ... 100 ms

int x_of(double ns) {
  const double clamped = std::clamp(ns, kMinNs, kMaxNs);
  const double f = (std::log10(clamped) - std::log10(kMinNs)) / (std::log10(kMaxNs) - std::log10(kMinNs));
  return kLeft + static_cast<int>(f * (kWidth - kLeft - kRight));
}

std::string format_us(double ns) {
  char text[32];
  std::snprintf(text, sizeof(text), ns >= 1e6 ? "%.1f ms" : "%.0f us", ns >= 1e6 ? ns / 1e6 : ns / 1e3);
  return text;
}

}  // namespace

bool latency_plot_in_build() {
  return true;
}

bool write_latency_plot(const std::string& path, const std::vector<const StageCounter*>& stages, std::string& error) {
  const int height = 40 + kRowHeight * static_cast<int>(std::max<std::size_t>(stages.size(), 1));
  cv::Mat image(height, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar axis(90, 90, 90), bar(200, 120, 40), budget(40, 40, 220), text(20, 20, 20);
  // Decade grid and labels.
  for (double ns = kMinNs; ns <= kMaxNs * 1.01; ns *= 10) {
    cv::line(image, {x_of(ns), 10}, {x_of(ns), height - 30}, cv::Scalar(225, 225, 225), 1);
    cv::putText(image, format_us(ns), {x_of(ns) - 18, height - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.4, axis, 1,
                cv::LINE_AA);
  }
  for (std::size_t row = 0; row < stages.size(); ++row) {
    const StageCounter& stage = *stages[row];
    const LatencyHistogram& h = stage.elapsed;
    const int top = 15 + static_cast<int>(row) * kRowHeight;
    const int base = top + kRowHeight - 25;
    cv::line(image, {kLeft, base}, {kWidth - kRight, base}, axis, 1);
    cv::putText(image, stage.name, {8, top + 30}, cv::FONT_HERSHEY_SIMPLEX, 0.5, text, 1, cv::LINE_AA);
    cv::putText(image, "n=" + std::to_string(h.count()), {8, top + 50}, cv::FONT_HERSHEY_SIMPLEX, 0.4, axis, 1,
                cv::LINE_AA);
    if (h.count() == 0) {
      continue;
    }
    // Bars: the fraction of samples per bin, bins merged per pixel column; square-root scale so rare slow
    // frames stay visible next to the bulk.
    std::vector<double> columns(static_cast<std::size_t>(kWidth), 0.0);
    for (int bin = 0; bin < LatencyHistogram::kBins; ++bin) {
      const std::uint64_t count = h.bin_count(bin);
      if (count != 0) {
        columns[static_cast<std::size_t>(x_of(static_cast<double>(LatencyHistogram::upper_edge(bin))))] +=
            static_cast<double>(count) / static_cast<double>(h.count());
      }
    }
    const double peak = std::sqrt(*std::max_element(columns.begin(), columns.end()));
    for (int x = kLeft; x < kWidth - kRight; ++x) {
      const double f = columns[static_cast<std::size_t>(x)];
      if (f > 0.0) {
        const int bar_height = std::max(1, static_cast<int>((kRowHeight - 45) * std::sqrt(f) / peak));
        cv::line(image, {x, base}, {x, base - bar_height}, bar, 1);
      }
    }
    if (stage.budget_ns > 0) {
      const int bx = x_of(static_cast<double>(stage.budget_ns));
      cv::line(image, {bx, top + 5}, {bx, base}, budget, 2);
      cv::putText(image, "budget " + format_us(static_cast<double>(stage.budget_ns)), {bx + 4, top + 14},
                  cv::FONT_HERSHEY_SIMPLEX, 0.4, budget, 1, cv::LINE_AA);
    }
    const std::string marks = "p50 " + format_us(static_cast<double>(h.percentile(0.5))) + "   p99 " +
                              format_us(static_cast<double>(h.percentile(0.99))) + "   max " +
                              format_us(static_cast<double>(h.max())) + "   overruns " + std::to_string(stage.overruns);
    cv::putText(image, marks, {kLeft, base + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4, text, 1, cv::LINE_AA);
  }
  error = prepare_output_file(path, "the latency plot");
  if (!error.empty()) return false;
  if (!cv::imwrite(path, image)) {
    error = path + ": cannot write the latency plot";
    return false;
  }
  return true;
}

}  // namespace arkin::telemetry
