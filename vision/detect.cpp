// The detector's driver: validates the frame, runs the stages in order, keeps the caps, de-duplicates.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>

#include "vision/decode.hpp"
#include "vision/detector.hpp"
#include "vision/quads.hpp"
#include "vision/refine.hpp"
#include "vision/segmentation.hpp"
#include "vision/threshold.hpp"

namespace arkin::vision {

namespace {

// Hands out aligned pieces of one block: a first pass with no block measures, the second carves.
class Carver {
 public:
  explicit Carver(std::byte* base) noexcept : base_(base) {}
  template <typename T>
  T* take(std::size_t count) noexcept {
    offset_ = (offset_ + alignof(std::max_align_t) - 1) / alignof(std::max_align_t) * alignof(std::max_align_t);
    T* p = base_ != nullptr ? reinterpret_cast<T*>(base_ + offset_) : nullptr;
    offset_ += count * sizeof(T);
    return p;
  }
  [[nodiscard]] std::size_t size() const noexcept { return offset_; }

 private:
  std::byte* base_;
  std::size_t offset_ = 0;
};

// Whether p lies inside the convex quad `corners` (either winding).
bool inside_quad(const std::array<Eigen::Vector2d, 4>& corners, const Eigen::Vector2d& p) noexcept {
  int positive = 0, negative = 0;
  for (int j = 0; j < 4; ++j) {
    const Eigen::Vector2d e = corners[(j + 1) & 3] - corners[j], v = p - corners[j];
    const double cross = e.x() * v.y() - e.y() * v.x();
    positive += cross > 0.0 ? 1 : 0;
    negative += cross < 0.0 ? 1 : 0;
  }
  return positive == 0 || negative == 0;
}

}  // namespace

DetectorWorkspace::DetectorWorkspace(int max_width, int max_height)
    : max_width_(std::clamp(max_width, limits::kMinFrameSide, limits::kMaxDetectSide)),
      max_height_(std::clamp(max_height, limits::kMinFrameSide, limits::kMaxDetectSide)) {
  const std::size_t side = static_cast<std::size_t>(std::max(max_width_, max_height_));
  const std::size_t pixels = static_cast<std::size_t>(max_width_) * static_cast<std::size_t>(max_height_);
  const std::size_t perimeter = static_cast<std::size_t>(max_width_) + static_cast<std::size_t>(max_height_);
  // ceil(w / 4) * ceil(h / 4) <= (w + 3)(h + 3) / 16 tiles; a row of width w holds at most ceil(w / 2) runs, so
  // h * ceil(w / 2) <= pixels / 2 + side in either orientation.
  const std::size_t tiles = (pixels + 3 * perimeter + 9) / 16 + 1;
  const std::size_t runs = pixels / 2 + side + 1;
  auto carve = [&](Carver& c) {
    decimated = c.take<std::uint8_t>(pixels / 4 + side);
    tile_min = c.take<std::uint8_t>(tiles);
    tile_max = c.take<std::uint8_t>(tiles);
    tile_threshold = c.take<std::uint8_t>(tiles);
    scratch_min = c.take<std::uint8_t>(tiles);
    scratch_max = c.take<std::uint8_t>(tiles);
    row_threshold = c.take<std::uint8_t>(side);
    row_raw_mask = c.take<std::uint8_t>(side);
    tile_raw = c.take<std::uint8_t>(side);
    col_min = c.take<std::uint8_t>(side);
    col_max = c.take<std::uint8_t>(side);
    smooth_rows = c.take<std::uint16_t>(3 * side);
    smoothed = c.take<std::uint8_t>(2 * static_cast<std::size_t>(limits::kMaxTileSize) * side);
    dark = c.take<std::uint8_t>(pixels + 2 * perimeter + 4);
    row_bits = c.take<std::uint64_t>(side / 64 + 2);
    run_x0 = c.take<std::uint16_t>(runs);
    run_x1 = c.take<std::uint16_t>(runs);
    run_y = c.take<std::uint16_t>(runs);
    parent = c.take<std::int32_t>(runs);
    box_x0 = c.take<std::uint16_t>(runs);
    box_x1 = c.take<std::uint16_t>(runs);
    box_y0 = c.take<std::uint16_t>(runs);
    box_y1 = c.take<std::uint16_t>(runs);
    area = c.take<std::uint32_t>(runs);
    row_first_run = c.take<std::int32_t>(side + 1);
  };
  Carver measure(nullptr);
  carve(measure);
  storage_ = std::make_unique<std::byte[]>(measure.size());
  Carver place(storage_.get());
  carve(place);
}

int default_correction_bits(const MarkerFamily& family) noexcept {
  return family.bits_per_side <= 4 ? 0 : 2;
}

Status make_detector(const MarkerFamily& family, const DetectorParams& params, Detector* out) noexcept {
  const bool patterns = family.patterns != nullptr;
  if (patterns ? family.bits_per_side != 2
               : (family.bits_per_side < 3 || family.bits_per_side > 6 || family.codes == nullptr)) {
    return {StatusCode::kInvalidArgument, "make_detector: family must have 3..6 bits per side (patterns: 2)"};
  }
  if (family.code_count <= 0 ||
      static_cast<std::size_t>(family.code_count) > (patterns ? limits::kMaxPatterns : limits::kMaxFamilyCodes)) {
    return {StatusCode::kInvalidArgument,
            "make_detector: family code count outside 1..kMaxFamilyCodes (patterns: 1..kMaxPatterns)"};
  }
  if (params.tile_size_px < limits::kMinTileSize || params.tile_size_px > limits::kMaxTileSize) {
    return {StatusCode::kInvalidArgument, "make_detector: params.tile_size_px must be 4..32"};
  }
  if (params.min_contrast < 1 || params.min_contrast > 255) {
    return {StatusCode::kInvalidArgument, "make_detector: params.min_contrast must be 1..255"};
  }
  if (params.raw_binarize_contrast < 1 || params.raw_binarize_contrast > 256) {
    return {StatusCode::kInvalidArgument, "make_detector: params.raw_binarize_contrast must be 1..256"};
  }
  if (params.min_marker_side_px < 8) {
    return {StatusCode::kInvalidArgument, "make_detector: params.min_marker_side_px must be >= 8"};
  }
  if (params.max_marker_side_px != 0 && params.max_marker_side_px < params.min_marker_side_px) {
    return {StatusCode::kInvalidArgument, "make_detector: params.max_marker_side_px below min_marker_side_px"};
  }
  if (params.border_margin_px < 0 || params.max_aspect < 1.0 || params.max_correction_bits < -1 ||
      !(params.min_corrected_cell_px >= 0.0) || params.min_decode_contrast < 1 ||
      params.max_border_error_fraction < 0.0 || params.max_border_error_fraction > 0.5 ||
      !(params.max_quiet_error_fraction >= 0.0) || params.max_quiet_error_fraction > 0.5 ||
      params.max_contour_points_per_frame < 0 || params.decode_sharpening < 0.0 || params.decode_sharpening > 2.0 ||
      !(params.min_pattern_confidence >= 0.0 && params.min_pattern_confidence <= 1.0) ||
      (params.decimate != 1 && params.decimate != 2) || params.max_markers < 1 ||
      !(params.small_read_sharpening >= 0.0 && params.small_read_sharpening <= 4.0) ||
      !(params.small_read_cell_px >= 0.0) || params.max_small_second_reads < 0 ||
      static_cast<std::size_t>(params.max_markers) > limits::kMaxMarkers) {
    return {StatusCode::kInvalidArgument,
            "make_detector: border_margin_px >= 0, max_aspect >= 1, max_correction_bits >= -1, "
            "min_corrected_cell_px >= 0, "
            "min_decode_contrast >= 1, max_border_error_fraction and max_quiet_error_fraction in [0, 0.5], "
            "max_contour_points_per_frame >= 0, "
            "decode_sharpening in [0, 2], min_pattern_confidence in [0, 1], decimate 1 or 2, "
            "max_markers 1..256, small_read_sharpening in [0, 4], small_read_cell_px >= 0, "
            "max_small_second_reads >= 0"};
  }
  out->family = &family;
  out->params = params;
  out->half_resolution_params = params;
  out->half_resolution_params.min_marker_side_px /= 2;
  out->half_resolution_params.max_marker_side_px = (params.max_marker_side_px + 1) / 2;
  out->half_resolution_params.border_margin_px = (params.border_margin_px + 1) / 2;
  const int requested = params.max_correction_bits >= 0 ? params.max_correction_bits : default_correction_bits(family);
  out->correction_bits = std::min(requested, family.guaranteed_correction());
  out->rotated_codes.fill(0);
  for (int id = 0; !patterns && id < family.code_count; ++id) {
    std::uint64_t code = family.codes[id];
    for (int k = 0; k < 4; ++k) {
      out->rotated_codes[4 * static_cast<std::size_t>(id) + static_cast<std::size_t>(k)] = code;
      code = rotate_code_clockwise(code, family.bits_per_side);
    }
  }
  return Status::ok();
}

WorkCounter work_bound(const DetectorParams& params, int width, int height) noexcept {
  WorkCounter bound;
  const std::int64_t pixels = static_cast<std::int64_t>(width) * height;
  bound.pixels_visited = 2 * pixels;
  bound.runs = static_cast<std::int64_t>(height) * ((width + 1) / 2);
  bound.components = bound.runs;
  bound.candidates = static_cast<std::int64_t>(limits::kMaxComponents);
  // The budget may be overshot by the one contour in progress when it runs out.
  bound.contour_points = (params.max_contour_points_per_frame > 0 ? params.max_contour_points_per_frame : 4 * pixels) +
                         static_cast<std::int64_t>(limits::kMaxContourPoints);
  bound.quads = static_cast<std::int64_t>(limits::kMaxQuads);
  bound.corner_refits = bound.candidates;
  bound.retraced = static_cast<std::int64_t>(limits::kMaxQuads);
  bound.decode_attempts = static_cast<std::int64_t>(limits::kMaxQuads);
  bound.second_reads = std::max(0, params.max_small_second_reads);
  return bound;
}

const Detections& detect(const Detector& detector, DetectorWorkspace& ws, ImageView<const Gray8> frame,
                         Search search_mode) noexcept {
  Detections& out = ws.result;
  out.markers.clear();
  out.work = WorkCounter{};
  out.rejected = Rejections{};
  out.capped = false;
  out.status = Status::ok();
  if (detector.family == nullptr) {
    out.status = Status(StatusCode::kInvalidArgument, "detect: detector not built (make_detector)");
    return out;
  }
  if (frame.data() == nullptr || frame.width() < limits::kMinFrameSide || frame.height() < limits::kMinFrameSide) {
    out.status = Status(StatusCode::kInvalidArgument, "detect: frame empty or smaller than 16x16");
    return out;
  }
  if (!ws.fits(frame.width(), frame.height())) {
    out.status = Status(StatusCode::kInvalidArgument, "detect: frame larger than the workspace's capacity");
    return out;
  }
  WorkCounter& work = out.work;
  // The quads are found on the frame or, decimated, on its half-resolution copy with the size limits halved.
  const bool decimated = detector.params.decimate == 2 && search_mode == Search::kAsConfigured;
  const DetectorParams& find = decimated ? detector.half_resolution_params : detector.params;
  ImageView<const Gray8> search = frame;
  if (decimated) {
    if (frame.width() < 2 * limits::kMinFrameSide || frame.height() < 2 * limits::kMinFrameSide) {
      out.status = Status(StatusCode::kInvalidArgument, "detect: frame smaller than 32x32 (decimate 2)");
      return out;
    }
    search = decimate_2x(ws, frame, work);
  }
  const int w = search.width(), h = search.height();
  adaptive_threshold(find, ws, search, work);
  Status status = segment_components(find, ws, w, h, work);
  const Status quads_status = fit_quads(find, ws, w, h, work);
  if (status.is_ok()) status = quads_status;
  if (decimated) {
    for (QuadCandidate& quad : ws.quads) {
      for (Eigen::Vector2d& c : quad.corners) c = 2.0 * c + Eigen::Vector2d(0.5, 0.5);
      quad.side_px *= 2.0;
    }
  }

  const int cells = detector.family->cells_per_side();
  for (QuadCandidate& quad : ws.quads) {
    bool retraced = false;
    const Refinement refinement = detector.params.refine_corners
                                      ? refine_quad(frame, cells, quad, &retraced, detector.params.retrace_corners)
                                      : Refinement::kPartial;
    work.retraced += retraced ? 1 : 0;
    if (refinement == Refinement::kFailed) {
      ++out.rejected.refine;
      continue;
    }
    // Refined corners are good to ~0.3 px, traced ones to ~1 px.
    const double corner_error_px = refinement == Refinement::kRefined ? 1.0 : 2.0;
    if (!plausible_square_projection(quad.corners, frame.width(), frame.height(), corner_error_px)) {
      ++out.rejected.shape;
      continue;
    }
    ++work.decode_attempts;
    DecodeResult decoded;
    const bool ok =
        decode_quad(detector, frame, quad, &decoded, work.second_reads < detector.params.max_small_second_reads);
    work.second_reads += decoded.second_read ? 1 : 0;
    if (decoded.second_read_skipped && status.is_ok()) {
      status =
          Status(StatusCode::kCapacityExceeded, "detect: more small quads to read again than max_small_second_reads");
    }
    if (!ok) {
      std::int64_t& count = decoded.reject == DecodeReject::kContrast ? out.rejected.contrast
                            : decoded.reject == DecodeReject::kBorder ? out.rejected.border
                                                                      : out.rejected.code;
      ++count;
      continue;
    }
    Detection detection;
    detection.id = decoded.id;
    detection.hamming = decoded.hamming;
    detection.decision_margin = decoded.decision_margin;
    detection.contrast = decoded.contrast;
    detection.confidence = decoded.confidence;
    for (int j = 0; j < 4; ++j) detection.corners[j] = quad.corners[(j + decoded.rotation) & 3];
    // The same marker found twice (e.g. through a dark payload blob): keep the better read. Each centre must lie
    // inside the other's quad (a distance of half the mean side would join neighbours of a sheet seen steeply,
    // whose rows are closer than their tags are wide).
    const Eigen::Vector2d centre =
        0.25 * (detection.corners[0] + detection.corners[1] + detection.corners[2] + detection.corners[3]);
    bool duplicate = false;
    for (Detection& other : out.markers) {
      const Eigen::Vector2d oc = 0.25 * (other.corners[0] + other.corners[1] + other.corners[2] + other.corners[3]);
      if (inside_quad(other.corners, centre) && inside_quad(detection.corners, oc)) {
        duplicate = true;
        if (detection.hamming < other.hamming ||
            (detection.hamming == other.hamming && detection.confidence > other.confidence)) {
          other = detection;
        }
        break;
      }
    }
    if (duplicate) {
      ++out.rejected.duplicate;
      continue;
    }
    if (out.markers.size() >= static_cast<std::size_t>(detector.params.max_markers)) {
      if (status.is_ok()) status = Status(StatusCode::kCapacityExceeded, "detect: more markers than max_markers");
      break;
    }
    (void)out.markers.push_back(detection);
  }
  out.status = status;
  out.capped = status.code() == StatusCode::kCapacityExceeded;
  return out;
}

}  // namespace arkin::vision
