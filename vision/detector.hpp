// Square fiducial marker detector (AprilTag / ArUco families, ARToolKit-style pattern markers) with static memory
// and a bounded worst case.
//
// Pipeline, one file per stage:
//   threshold.cpp     tiled min/max adaptive threshold -> binary "dark" mask (integer arithmetic)
//   segmentation.cpp  run-length encoding + union-find -> components, size / border filters
//   quads.cpp         outer-contour trace of each candidate component -> quad fit, convexity / shape filters
//   refine.cpp        sub-pixel edge points across each side (mid-level crossing) -> line fits -> corners
//   decode.cpp        homography, cell sampling, border check, Hamming-distance decode against the family
//                     (pattern markers: correlation of the inner half with the patterns, pattern.hpp)
//   detect.cpp        drives the stages, caps, work counters, de-duplication
//
// Model / workspace split: `Detector` (family + parameters + rotated code table) is built once at start-up;
// `DetectorWorkspace` holds every per-frame buffer, allocated once at start-up for the largest frame it will see
// (default 1920 x 1080, either orientation). detect() never allocates, never throws and returns a Status when a
// cap is hit (the results found so far are kept).
//
// Output convention (as OpenCV): pixel centres at integer coordinates; corners ordered TL, TR, BR, BL of the
// upright marker.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "base/image_view.hpp"
#include "base/static_vector.hpp"
#include "base/status.hpp"
#include "vision/families.hpp"
#include "vision/limits.hpp"

namespace arkin::vision {

struct DetectorParams {
  // 2: find the quads on the frame averaged over 2 x 2 pixels (a quarter of the pixels to threshold, segment and
  // trace), then refine the corners and decode on the full frame. Markers under ~2 x min_marker_side_px are lost.
  int decimate = 1;  // 1 or 2
  // Adaptive threshold: a pixel is dark when below the mid-level of the min/max over the 3x3 tiles around it.
  int tile_size_px = 4;                 // tile side, 4..32
  int min_contrast = 20;                // grey levels; neighbourhoods with max - min below are not segmented
  bool smooth_before_threshold = true;  // [1 2 1]^2 / 16 low-pass first: sensor noise then makes no speckle
  // ... except where the tile neighbourhood's contrast (max - min, grey levels) reaches this: there the pixels
  // are binarised unsmoothed, so the 2 px white margin of a small tag does not close (256: always smoothed).
  int raw_binarize_contrast = 128;
  // Candidate filters.
  int min_marker_side_px = 12;  // smallest black-square side considered (bounding box), pixels
  int max_marker_side_px = 0;   // largest; 0 = the frame's smaller dimension
  // Components touching this margin of the frame are skipped. 0: a marker touching the frame's edge is found
  // (the side on the edge keeps its traced place, within 1 px; quiet-zone cells off the frame are not read).
  int border_margin_px = 0;
  double max_aspect = 10.0;  // longest / shortest side of the box and the quad: 10 is a square seen at ~84 deg
  // A contour whose farthest-point corners leave boundary points off their sides (or that runs longer than its cap)
  // gets one second fit: a thin one (a steep view, blurred corners) with its corners moved to the inscribed quad's
  // locally largest area (at most 3 passes over the contour); one of at most 32 rows (a small tag whose ring the
  // blur broke, a steep one) as the quad of its component's convex hull, kept only when each side runs over dark
  // pixels for 2/3 of its length (a thin one of at most 32 rows whose corner refit fails gets both fits). Only
  // components at least 2/3 of min_marker_side_px across in x and y get a second fit. Counted once a candidate in
  // WorkCounter::corner_refits; the runs the hull looks at are charged to the contour budget.
  bool refit_quad_corners = true;
  // Refinement: a first pass whose corners move up to twice the plausible, or that finds no edge along one side, is
  // checked by one more coarse pass instead of being dropped or keeping that side's traced line (refine.hpp; a steep
  // view's corner traced a thin cell or two inside, a decimated search's corners). Counted in
  // WorkCounter::retraced.
  bool retrace_corners = true;
  // Decoding.
  // Bit errors corrected, clamped to the family's guaranteed correction. -1: the family's default, 0 for the
  // 4 x 4 families (16 bits with distance 4: printed text reads as a 4 x 4 code with one bit corrected), 2 for
  // the others.
  int max_correction_bits = -1;
  // A read with corrected bits needs this many pixels per cell along the quad's shortest side: below, cells are
  // aliased and a "corrected" read is mostly luck (text, printed clutter).
  double min_corrected_cell_px = 2.0;
  double decode_sharpening = 0.25;  // Laplacian share added to each payload cell before thresholding (0 = off)
  // Small quads (under small_read_cell_px per cell along the mean side) whose read matches no code get a second read
  // of the same samples with this sharpening (0 = off): at 1.5-2.5 px per cell the blur spreads each cell over its
  // neighbours. Corrected reads still need min_corrected_cell_px along the shortest side. At most
  // max_small_second_reads a frame; more: kCapacityExceeded (capped).
  double small_read_sharpening = 1.0;
  double small_read_cell_px = 2.5;
  int max_small_second_reads = 64;
  int min_decode_contrast = 8;              // grey levels between the border (black) and quiet zone (white) samples
  double max_border_error_fraction = 0.25;  // black-border cells allowed to read white
  double max_quiet_error_fraction = 0.25;   // quiet-zone cells (the white ring around) allowed to read black
  double min_pattern_confidence = 0.6;      // pattern markers: least correlation with a pattern view, 0..1
  // Bounded work: traced contour points per frame (0 = 4 x frame pixels). Exhausting it returns kCapacityExceeded.
  std::int64_t max_contour_points_per_frame = 0;
  bool refine_corners = true;  // sub-pixel edge refinement (off: corners from the traced contour)
  // Markers reported per frame, 1..limits::kMaxMarkers; more in view: the first ones in raster order of their
  // top-left pixel are kept, Detections::capped is set and the status is kCapacityExceeded.
  int max_markers = 128;
};

// The immutable detector model. Build with make_detector (start-up).
struct Detector {
  const MarkerFamily* family = nullptr;
  DetectorParams params;
  // decimate 2: the parameters the quad search runs with on the half-resolution frame (sizes and margin halved).
  DetectorParams half_resolution_params;
  int correction_bits = 0;  // effective max_correction_bits (family default resolved, clamped)
  // rotated_codes[4 * id + k]: code `id` turned k quarter turns clockwise.
  std::array<std::uint64_t, 4 * limits::kMaxFamilyCodes> rotated_codes{};
};

// Checks the parameters (clear message naming the field) and precomputes the rotated codes. A pattern family
// (PatternSet::family) is referenced, not copied: its set must outlive the detector.
Status make_detector(const MarkerFamily& family, const DetectorParams& params, Detector* out) noexcept;

// The bit errors DetectorParams::max_correction_bits -1 stands for: 0 for 4 x 4 families, else 2.
int default_correction_bits(const MarkerFamily& family) noexcept;

// Per-frame work, for the documented bound (see work_bound()).
struct WorkCounter {
  std::int64_t pixels_visited = 0;   // threshold + run extraction passes
  std::int64_t runs = 0;             // dark runs
  std::int64_t components = 0;       // connected components (union-find roots)
  std::int64_t candidates = 0;       // components passing the size / border filter (<= kMaxComponents)
  std::int64_t contour_points = 0;   // boundary points traced (<= max_contour_points_per_frame)
  std::int64_t quads = 0;            // quads fitted (<= kMaxQuads)
  std::int64_t corner_refits = 0;    // contours fitted a second time (refit_quad_corners; <= candidates)
  std::int64_t retraced = 0;         // quads whose corners moved too far, checked by another pass (<= kMaxQuads)
  std::int64_t decode_attempts = 0;  // quads sampled and matched (<= kMaxQuads)
  std::int64_t second_reads = 0;     // small quads read again with small_read_sharpening (<= max_small_second_reads)
};

// Upper bounds every WorkCounter field obeys for a w x h frame with these parameters.
WorkCounter work_bound(const DetectorParams& params, int width, int height) noexcept;

// Candidates dropped per stage this frame (what a user reads when a marker in view is not reported).
struct Rejections {
  std::int64_t size = 0;          // components outside the size / aspect limits
  std::int64_t frame_border = 0;  // components touching the frame's border margin
  std::int64_t sparse = 0;        // components with too little area to hold a square ring
  std::int64_t contour = 0;       // boundaries longer than a square's (ragged or merged blobs)
  std::int64_t shape = 0;         // contours that are no plausible quad (sides, convexity, angles)
  std::int64_t refine = 0;        // quads whose sub-pixel edge refinement failed
  std::int64_t contrast = 0;      // decode: border vs quiet zone below min_decode_contrast
  std::int64_t border = 0;        // decode: black border or white quiet zone does not read as such
  std::int64_t code = 0;          // decode: no code of the family within the correction (or a tie)
  std::int64_t duplicate = 0;     // a marker already reported, found again
};

struct Detection {
  int id = -1;
  int hamming = 0;                           // bit errors corrected
  std::array<Eigen::Vector2d, 4> corners{};  // TL, TR, BR, BL, pixels
  double decision_margin = 0.0;              // codes: mean |cell - threshold| / (white - black), 0..0.5;
                                             // patterns: confidence over the next best pattern
  double contrast = 0.0;                     // white - black, grey levels
  double confidence = 0.0;                   // codes: 1 - hamming / bits; patterns: correlation with the pattern
};

struct Detections {
  StaticVector<Detection, limits::kMaxMarkers> markers;
  Status status;        // ok, kCapacityExceeded (a cap was hit; markers so far kept) or kInvalidArgument (frame)
  bool capped = false;  // some cap was hit (components, contour budget, quads or markers): the frame may hold more
  WorkCounter work;
  Rejections rejected;
};

// Stage buffers, in the workspace.
struct QuadCandidate {
  std::array<Eigen::Vector2d, 4> corners{};  // clockwise on screen (positive area with y down)
  double side_px = 0.0;                      // mean side
};

// Every per-frame buffer of the detector, allocated once, in one block, for the largest frame it will see:
// max_width x max_height in either orientation (a 1920 x 1080 workspace takes 1080 x 1920 portrait frames).
// ~12.6 bytes per pixel: ~12 MB for 1280 x 720, ~26 MB for 1920 x 1080. Build it at start-up (the loop: from
// the scene's camera); detect() refuses a frame that does not fit with kInvalidArgument, never regrows.
struct DetectorWorkspace {
  explicit DetectorWorkspace(int max_width = limits::kMaxFrameWidth, int max_height = limits::kMaxFrameHeight);
  DetectorWorkspace(const DetectorWorkspace&) = delete;
  DetectorWorkspace& operator=(const DetectorWorkspace&) = delete;

  // The capacity (as built, clamped to 16 .. limits::kMaxDetectSide per side).
  [[nodiscard]] int max_width() const noexcept { return max_width_; }
  [[nodiscard]] int max_height() const noexcept { return max_height_; }
  [[nodiscard]] bool fits(int width, int height) const noexcept {
    return arkin::limits::frame_fits(width, height, max_width_, max_height_);
  }

  // decimate 2: the half-resolution frame
  std::uint8_t* decimated;
  // threshold
  std::uint8_t* tile_min;
  std::uint8_t* tile_max;
  std::uint8_t* tile_threshold;
  std::uint8_t* scratch_min;
  std::uint8_t* scratch_max;
  std::uint8_t* row_threshold;  // one row
  std::uint8_t* row_raw_mask;   // one row: 0xFF where the unsmoothed pixel is binarised
  std::uint8_t* tile_raw;       // one tile band: 0xFF for tiles binarised unsmoothed
  std::uint8_t* col_min;        // one row: per-column extremes of a tile band
  std::uint8_t* col_max;
  std::uint16_t* smooth_rows;  // horizontal [1 2 1] pass: a ring of three rows
  // The low-passed rows the threshold reads: a ring of two tile bands (the band being binarised and the next,
  // whose extremes its threshold needs), never the whole frame.
  std::uint8_t* smoothed;
  // binary dark mask with a one-pixel clear frame: (w + 2) x (h + 2), row stride w + 2
  std::uint8_t* dark;
  // segmentation: one row packed into bits; runs in raster order; parent[i] <= i (the root is a component's
  // first run)
  std::uint64_t* row_bits;
  std::uint16_t* run_x0;
  std::uint16_t* run_x1;  // inclusive
  std::uint16_t* run_y;
  std::int32_t* parent;
  std::uint16_t* box_x0;
  std::uint16_t* box_x1;
  std::uint16_t* box_y0;
  std::uint16_t* box_y1;
  std::uint32_t* area;
  std::int32_t* row_first_run;  // one per row + 1
  std::int32_t run_count = 0;
  std::int32_t candidates[limits::kMaxComponents];
  std::int32_t candidate_count = 0;
  // quads
  std::int16_t contour_x[limits::kMaxContourPoints];
  std::int16_t contour_y[limits::kMaxContourPoints];
  StaticVector<QuadCandidate, limits::kMaxQuads> quads;
  // output
  Detections result;

 private:
  int max_width_ = 0, max_height_ = 0;
  std::unique_ptr<std::byte[]> storage_;
};

// Where detect() looks for quads: as the parameters say, or at full resolution whatever DetectorParams::decimate
// says (the loop's windows around a marker the decimated search lost).
enum class Search : std::uint8_t { kAsConfigured, kFullResolution };

// Detects markers of detector.family in `frame` (kMinFrameSide .. the workspace's capacity, either orientation;
// a larger frame: kInvalidArgument, nothing detected). The returned reference points into
// `workspace` and stays valid until the next call with it. Same frame + same detector -> bit-identical output.
const Detections& detect(const Detector& detector, DetectorWorkspace& workspace, ImageView<const Gray8> frame,
                         Search search = Search::kAsConfigured) noexcept;

}  // namespace arkin::vision
