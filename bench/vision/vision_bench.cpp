// vision_bench: our detector vs OpenCV 4.6 cv::aruco (DICT_APRILTAG_36h11, default and CORNER_REFINE_SUBPIX) vs
// libapriltag 3 (nthreads 1, quad_decimate 1 and 2), one core, the same synthetic 640x480 frames for all.
//
// Sets (vision/synthetic.hpp make_scene): easy, hard (250 frames each), empty (1000 frames), pose (250 frames,
// one 50 mm tag at 0.5 m). Prints one markdown table row per detector and set: median / p99 / max ms, recall,
// false positives, corner RMS (px) against ground truth, median pose error (rotation deg, translation mm; pose
// from each detector's corners through our IPPE so only corner quality differs).
//
// Times are thread CPU time per frame (see thread_cpu_ms).
// Usage: vision_bench [--frames N] [--empty N] [--only ours] [--apriltag-shift PX (default 0.5)]
//        [--repeat N: time = min over N runs of each frame, same for every detector]
//        [--sizes N: only the frame-size rows: the easy set's first N scenes seen by 640x480, 1280x720 and
//         1920x1080 cameras of the same field of view (markers scale with the frame), ours at decimate 1 and 2
//         and AprilTag 3 at quad_decimate 1]
//        [--photos N: only the photograph conditions of tests/vision/photo_scenes.hpp, N frames each, ours,
//         AprilTag 3 at quad_decimate 1 and OpenCV aruco CORNER_REFINE_SUBPIX on the same pixels, then one row per
//         condition of ratios: each reference's median time over ours, ours' recall over each reference's]
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <opencv2/aruco.hpp>
#include <opencv2/core/utility.hpp>
#include <string>
#include <vector>

#include "tests/vision/photo_scenes.hpp"
#include "vision/detector.hpp"
#include "vision/pattern_file.hpp"
#include "vision/pose_ippe.hpp"
#include "vision/synthetic.hpp"

namespace {

using arkin::vision::SceneSet;

struct Frame {
  std::vector<std::uint8_t> pixels;
  arkin::vision::SyntheticTruth truth;
};

struct Found {
  int id;
  std::array<Eigen::Vector2d, 4> corners;
};

struct Stats {
  std::vector<double> ms;
  int truths = 0, matched = 0, false_positives = 0;
  double corner_sq = 0.0;
  int corner_n = 0;
  Eigen::Vector2d offset_sum = Eigen::Vector2d::Zero();  // mean (detected - truth): convention check
  std::vector<double> rot_deg, trans_mm;
};

int g_repeat = 1;

// CPU time of this thread: the machine is shared, so wall time would count other processes' slices. Every
// detector runs on this thread only (OpenCV with setNumThreads(1), libapriltag with nthreads = 1).
double thread_cpu_ms() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i =
      std::min(v.size() - 1, static_cast<std::size_t>(std::llround(p * static_cast<double>(v.size() - 1))));
  return v[i];
}

// Matches detections to truth (same id, centre within half a side). Corners of reference detectors are compared
// under the cyclic order that fits best (conventions differ); ours must match in the documented order.
void score(const Frame& frame, const std::vector<Found>& found, bool any_order, const arkin::CameraIntrinsics& cam,
           Stats* s) {
  std::vector<bool> used(found.size(), false);
  for (const arkin::vision::MarkerTruth& t : frame.truth) {
    if (!t.in_frame) continue;
    ++s->truths;
    const Eigen::Vector2d tc = 0.25 * (t.corners[0] + t.corners[1] + t.corners[2] + t.corners[3]);
    for (std::size_t i = 0; i < found.size(); ++i) {
      if (used[i] || found[i].id != t.id) continue;
      const Eigen::Vector2d fc =
          0.25 * (found[i].corners[0] + found[i].corners[1] + found[i].corners[2] + found[i].corners[3]);
      if ((fc - tc).norm() > 0.5 * t.side_px) continue;
      double best = 1e18;
      std::array<Eigen::Vector2d, 4> best_corners{};
      Eigen::Vector2d best_offset = Eigen::Vector2d::Zero();
      for (int reversed = 0; reversed < (any_order ? 2 : 1); ++reversed) {
        for (int shift = 0; shift < (any_order ? 4 : 1); ++shift) {
          std::array<Eigen::Vector2d, 4> c;
          double e = 0.0;
          for (int j = 0; j < 4; ++j) {
            const int k = reversed ? (shift - j + 8) % 4 : (shift + j) % 4;
            c[j] = found[i].corners[k];
            e += (c[j] - t.corners[j]).squaredNorm();
          }
          if (e < best) {
            best_offset = Eigen::Vector2d::Zero();
            for (int j = 0; j < 4; ++j) best_offset += c[j] - t.corners[j];
          }
          if (e < best) best = e, best_corners = c;
        }
      }
      if (best > 4.0 * (0.25 * t.side_px) * (0.25 * t.side_px)) continue;  // wrong order: not this marker
      used[i] = true;
      ++s->matched;
      s->corner_sq += best;
      s->corner_n += 4;
      s->offset_sum += best_offset;
      arkin::vision::SquarePoseSolutions pose;
      if (arkin::vision::solve_square_pose(cam, best_corners, 0.05, &pose).is_ok()) {
        const arkin::Pose3& p = pose.best();
        s->rot_deg.push_back(arkin::rotation_angle_between(p.R, t.T_cam_marker.R) * 180.0 / M_PI);
        s->trans_mm.push_back((p.t - t.T_cam_marker.t).norm() * 1000.0);
      }
      break;
    }
  }
  // A marker whose quiet zone runs off the frame is not asked for (in_frame false), but finding it is no false
  // positive either: the pattern markers' quarter-side quiet zone leaves the frame before their square does.
  for (const arkin::vision::MarkerTruth& t : frame.truth) {
    if (t.in_frame) continue;
    const Eigen::Vector2d tc = 0.25 * (t.corners[0] + t.corners[1] + t.corners[2] + t.corners[3]);
    for (std::size_t i = 0; i < found.size(); ++i) {
      const Eigen::Vector2d fc =
          0.25 * (found[i].corners[0] + found[i].corners[1] + found[i].corners[2] + found[i].corners[3]);
      if (!used[i] && found[i].id == t.id && (fc - tc).norm() < 0.5 * t.side_px) used[i] = true;
    }
  }
  for (std::size_t i = 0; i < found.size(); ++i) s->false_positives += used[i] ? 0 : 1;
}

void print_row(const char* detector, const char* set, const Stats& s) {
  const double recall = s.truths > 0 ? 100.0 * s.matched / s.truths : 0.0;
  const double rms = s.corner_n > 0 ? std::sqrt(s.corner_sq / s.corner_n) : 0.0;
  const Eigen::Vector2d offset = s.corner_n > 0 ? Eigen::Vector2d(s.offset_sum / s.corner_n) : Eigen::Vector2d::Zero();
  std::printf(
      "| %-28s | %-5s | %7.3f | %7.3f | %7.3f | %6.1f %% (%d/%d) | %4d | %6.3f | %+.2f, %+.2f | %6.3f | %6.2f |\n",
      detector, set, percentile(s.ms, 0.5), percentile(s.ms, 0.99), percentile(s.ms, 1.0), recall, s.matched, s.truths,
      s.false_positives, rms, offset.x(), offset.y(), percentile(s.rot_deg, 0.5), percentile(s.trans_mm, 0.5));
  std::fflush(stdout);
}

void print_sized_row(const char* detector, const char* frame, const Stats& s) {
  const double recall = s.truths > 0 ? 100.0 * s.matched / s.truths : 0.0;
  const double rms = s.corner_n > 0 ? std::sqrt(s.corner_sq / s.corner_n) : 0.0;
  std::printf("| %-28s | %-12s | %7.3f | %7.3f | %7.3f | %6.1f %% (%d/%d) | %4d | %6.3f |\n", detector, frame,
              percentile(s.ms, 0.5), percentile(s.ms, 0.99), percentile(s.ms, 1.0), recall, s.matched, s.truths,
              s.false_positives, rms);
  std::fflush(stdout);
}

template <typename Fn>
Stats run(const std::vector<Frame>& frames, bool any_order, const arkin::CameraIntrinsics& cam, Fn&& detect_fn) {
  Stats s;
  std::vector<Found> found;
  for (const Frame& f : frames) {
    found.clear();
    double best = 1e300;
    for (int r = 0; r < g_repeat; ++r) {  // min over repeats filters other processes' cache / SMT interference
      found.clear();
      const double t0 = thread_cpu_ms();
      detect_fn(f, found);
      best = std::min(best, thread_cpu_ms() - t0);
    }
    s.ms.push_back(best);
    score(f, found, any_order, cam, &s);
  }
  return s;
}

// Renders `scene` into a new frame with its ground truth.
bool render_frame(const arkin::vision::SyntheticScene& scene, arkin::vision::SyntheticWorkspace& synth,
                  const arkin::CameraIntrinsics& cam, std::vector<Frame>* frames) {
  Frame f;
  f.pixels.resize(static_cast<std::size_t>(cam.width) * cam.height);
  arkin::ImageView<arkin::Gray8> view(f.pixels.data(), cam.width, cam.height);
  if (!arkin::vision::render_synthetic(scene, synth, view, &f.truth).is_ok()) return false;
  frames->push_back(std::move(f));
  return true;
}

// Our detector on one frame, as the bench's detection callback.
auto ours(const arkin::vision::Detector& detector, arkin::vision::DetectorWorkspace& ws,
          const arkin::CameraIntrinsics& cam) {
  return [&detector, &ws, &cam](const Frame& f, std::vector<Found>& out) {
    const arkin::vision::Detections& d = arkin::vision::detect(
        detector, ws, arkin::ImageView<const arkin::Gray8>(f.pixels.data(), cam.width, cam.height));
    for (const auto& m : d.markers) out.push_back({m.id, m.corners});
  };
}

// AprilTag 3 (tag36h11, one thread) at quad_decimate `decimate`, as the bench's detection callback.
struct AprilTag {
  apriltag_family_t* family = tag36h11_create();
  apriltag_detector_t* detector = apriltag_detector_create();
  explicit AprilTag(int decimate) {
    apriltag_detector_add_family(detector, family);
    detector->nthreads = 1;
    detector->quad_decimate = static_cast<float>(decimate);
  }
  ~AprilTag() {
    apriltag_detector_destroy(detector);
    tag36h11_destroy(family);
  }
  AprilTag(const AprilTag&) = delete;
  AprilTag& operator=(const AprilTag&) = delete;
  void detect(const Frame& f, const arkin::CameraIntrinsics& cam, double shift, std::vector<Found>& out) const {
    image_u8_t im{cam.width, cam.height, cam.width, const_cast<std::uint8_t*>(f.pixels.data())};
    zarray_t* dets = apriltag_detector_detect(detector, &im);
    for (int i = 0; i < zarray_size(dets); ++i) {
      apriltag_detection_t* det;
      zarray_get(dets, i, &det);
      Found x{det->id, {}};
      for (int j = 0; j < 4; ++j) x.corners[j] = {det->p[j][0] - shift, det->p[j][1] - shift};
      out.push_back(x);
    }
    apriltag_detections_destroy(dets);
  }
};

// OpenCV 4.6 cv::aruco (DICT_APRILTAG_36h11, CORNER_REFINE_SUBPIX), as the bench's detection callback. Call
// cv::setNumThreads(1) first.
struct Aruco {
  cv::Ptr<cv::aruco::Dictionary> dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
  cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  Aruco() { params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX; }
  void detect(const Frame& f, const arkin::CameraIntrinsics& cam, std::vector<Found>& out) const {
    const cv::Mat image(cam.height, cam.width, CV_8UC1, const_cast<std::uint8_t*>(f.pixels.data()));
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(image, dict, corners, ids, params);
    for (std::size_t i = 0; i < ids.size(); ++i) {
      Found x{ids[i], {}};
      for (int j = 0; j < 4; ++j) x.corners[j] = {corners[i][j].x, corners[i][j].y};
      out.push_back(x);
    }
  }
};

// The easy set's first n scenes through 640x480, 1280x720 and 1920x1080 cameras of one horizontal field of view.
int run_sizes(int n, double apriltag_shift) {
  const arkin::vision::MarkerFamily& family = *arkin::vision::find_family("tag36h11");
  auto synth = std::make_unique<arkin::vision::SyntheticWorkspace>();
  auto detector = std::make_unique<arkin::vision::Detector>();
  auto ws = std::make_unique<arkin::vision::DetectorWorkspace>(1920, 1080);
  std::printf("| detector | frame | median ms | p99 ms | max ms | recall | false pos | corner RMS px |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  const int sizes[3][2] = {{640, 480}, {1280, 720}, {1920, 1080}};
  for (const auto& size : sizes) {
    arkin::CameraIntrinsics cam;
    const double scale = size[0] / 640.0;
    cam.width = size[0];
    cam.height = size[1];
    cam.fx = cam.fy = 600.0 * scale;
    cam.cx = 0.5 * (size[0] - 1);
    cam.cy = 0.5 * (size[1] - 1);
    std::vector<Frame> frames;
    for (int i = 0; i < n; ++i) {
      arkin::vision::SyntheticScene scene;
      arkin::vision::make_scene(SceneSet::kEasy, family, 1000 + i, &scene);
      scene.camera = cam;  // same poses: the markers scale with the frame
      if (!render_frame(scene, *synth, cam, &frames)) return 1;
    }
    char label[32];
    std::snprintf(label, sizeof label, "%dx%d", size[0], size[1]);
    for (int decimate = 1; decimate <= 2; ++decimate) {
      arkin::vision::DetectorParams params;
      params.decimate = decimate;
      if (!arkin::vision::make_detector(family, params, detector.get()).is_ok()) return 1;
      const Stats s = run(frames, false, cam, ours(*detector, *ws, cam));
      print_sized_row(decimate == 1 ? "arkin (ours)" : "arkin (ours) decimate 2", label, s);
    }
    const AprilTag apriltag(1);
    const Stats s = run(frames, true, cam,
                        [&](const Frame& f, std::vector<Found>& out) { apriltag.detect(f, cam, apriltag_shift, out); });
    print_sized_row("AprilTag 3 quad_decimate 1", label, s);
  }
  return 0;
}

// Each photograph condition (tests/vision/photo_scenes.hpp), n frames: ours, AprilTag 3 d1 and OpenCV aruco on
// the same pixels, then the ratios per condition.
int run_photos(int n, double apriltag_shift) {
  namespace photo = arkin::vision::photo;
  const arkin::vision::MarkerFamily& family = *arkin::vision::find_family("tag36h11");
  auto synth = std::make_unique<arkin::vision::SyntheticWorkspace>();
  auto detector = std::make_unique<arkin::vision::Detector>();
  auto ws = std::make_unique<arkin::vision::DetectorWorkspace>(1920, 1080);
  if (!arkin::vision::make_detector(family, arkin::vision::DetectorParams{}, detector.get()).is_ok()) return 1;
  cv::setNumThreads(1);
  const AprilTag apriltag(1);
  const Aruco aruco;
  struct Ratios {
    const char* condition;
    Stats ours, april, aruco;
  };
  std::vector<Ratios> ratios;
  std::printf("| detector | condition | median ms | p99 ms | max ms | recall | false pos | corner RMS px |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (int c = 0; c < static_cast<int>(photo::Condition::kCount); ++c) {
    const auto condition = static_cast<photo::Condition>(c);
    std::vector<Frame> frames;
    arkin::CameraIntrinsics cam;
    for (int i = 0; i < photo::frame_count(condition, n); ++i) {
      arkin::vision::SyntheticScene scene;
      photo::make_photo_scene(condition, family, i, &scene);
      cam = scene.camera;  // one camera per condition
      if (!render_frame(scene, *synth, cam, &frames)) return 1;
    }
    Ratios r{photo::name(condition), run(frames, false, cam, ours(*detector, *ws, cam)),
             run(frames, true, cam,
                 [&](const Frame& f, std::vector<Found>& out) { apriltag.detect(f, cam, apriltag_shift, out); }),
             run(frames, true, cam, [&](const Frame& f, std::vector<Found>& out) { aruco.detect(f, cam, out); })};
    print_sized_row("arkin (ours)", r.condition, r.ours);
    print_sized_row("AprilTag 3 quad_decimate 1", r.condition, r.april);
    print_sized_row("OpenCV aruco CORNER_REFINE_SUBPIX", r.condition, r.aruco);
    ratios.push_back(std::move(r));
  }
  // Time ratios: the reference's median over ours (how many times slower); recall ratios: ours over the
  // reference's (1.00 = as many tags, "-" when the reference found none).
  auto recall_ratio = [](const Stats& a, const Stats& b, char* out, std::size_t size) {
    if (b.matched == 0) {
      std::snprintf(out, size, "%s", a.matched == 0 ? "-" : "inf");
    } else {
      std::snprintf(out, size, "%.2f", static_cast<double>(a.matched) / b.matched);
    }
  };
  std::printf(
      "\n| condition | ours ms | AprilTag d1 / ours time | ArUco / ours time | ours / AprilTag d1 recall | "
      "ours / ArUco recall |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (const Ratios& r : ratios) {
    const double t = percentile(r.ours.ms, 0.5);
    char ra[16], rb[16];
    recall_ratio(r.ours, r.april, ra, sizeof ra);
    recall_ratio(r.ours, r.aruco, rb, sizeof rb);
    std::printf("| %-12s | %7.3f | %6.1f | %6.1f | %s | %s |\n", r.condition, t, percentile(r.april.ms, 0.5) / t,
                percentile(r.aruco.ms, 0.5) / t, ra, rb);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int n_frames = 250, n_empty = 1000, n_sizes = 0, n_photos = 0;
  bool only_ours = false;
  std::string pattern_dir = "scenes/patterns";
  double apriltag_shift = 0.5;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--frames") && i + 1 < argc)
      n_frames = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--empty") && i + 1 < argc)
      n_empty = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--only") && i + 1 < argc)
      only_ours = !std::strcmp(argv[++i], "ours");
    else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc)
      g_repeat = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--patterns") && i + 1 < argc)
      pattern_dir = argv[++i];
    else if (!std::strcmp(argv[i], "--apriltag-shift") && i + 1 < argc)
      apriltag_shift = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--sizes") && i + 1 < argc)
      n_sizes = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--photos") && i + 1 < argc)
      n_photos = std::atoi(argv[++i]);
  }
  if (n_photos > 0) return run_photos(n_photos, apriltag_shift);
  if (n_sizes > 0) return run_sizes(n_sizes, apriltag_shift);
  const arkin::vision::MarkerFamily& family = *arkin::vision::find_family("tag36h11");
  auto synth = std::make_unique<arkin::vision::SyntheticWorkspace>();
  arkin::CameraIntrinsics cam;

  struct Set {
    const char* name;
    std::vector<Frame> frames;
  } sets[4] = {{"easy", {}}, {"hard", {}}, {"empty", {}}, {"pose", {}}};
  for (int si = 0; si < 4; ++si) {
    const int count = si == 2 ? n_empty : n_frames;
    for (int i = 0; i < count; ++i) {
      arkin::vision::SyntheticScene scene;
      if (si < 3) {
        arkin::vision::make_scene(si == 0   ? SceneSet::kEasy
                                  : si == 1 ? SceneSet::kHard
                                            : SceneSet::kEmpty,
                                  family, 1000 + i, &scene);
      } else {
        // One 50 mm tag at 0.5 m (60 px), tilt up to 40 deg, mild blur and noise.
        arkin::vision::make_scene(SceneSet::kEasy, family, 5000 + i, &scene);
        scene.markers.clear();
        arkin::vision::SyntheticMarker m;
        m.id = (i * 37) % family.code_count;
        m.side_m = 0.05;
        const double u = 200.0 + (i * 7919 % 240), v = 150.0 + (i * 104729 % 180);
        m.T_cam_marker =
            arkin::vision::marker_pose_for_pixel(cam, u, v, 60.0, 0.05, i * 0.7, (i % 9) * 5.0 * M_PI / 180.0, i * 1.3);
        (void)scene.markers.push_back(m);
      }
      if (!render_frame(scene, *synth, cam, &sets[si].frames)) return 1;
    }
  }
  std::printf(
      "| detector | set | median ms | p99 ms | max ms | recall | false pos | corner RMS px | mean corner offset px (x, "
      "y) | rot err deg (median) | trans err mm (median) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");

  auto detector = std::make_unique<arkin::vision::Detector>();
  auto ws = std::make_unique<arkin::vision::DetectorWorkspace>();
  for (int decimate = 1; decimate <= 2; ++decimate) {
    arkin::vision::DetectorParams params;
    params.decimate = decimate;
    if (!arkin::vision::make_detector(family, params, detector.get()).is_ok()) return 1;
    for (auto& set : sets) {
      const Stats s = run(set.frames, false, cam, ours(*detector, *ws, cam));
      print_row(decimate == 1 ? "arkin (ours)" : "arkin (ours) decimate 2", set.name, s);
    }
  }
  if (!arkin::vision::make_detector(family, arkin::vision::DetectorParams{}, detector.get()).is_ok()) return 1;
  // ARToolKit-style pattern markers (the shipped A, R, K patterns) on the same seeds: ours only, as no pattern
  // matcher is packaged to compare with. Rows are left out when the patterns are not found (run from the repo).
  auto patterns = std::make_unique<arkin::vision::PatternSet>();
  std::string error;
  const arkin::vision::MarkerFamily* patt = arkin::vision::resolve_family_spec(
      "patt:" + pattern_dir + "/a.patt," + pattern_dir + "/r.patt," + pattern_dir + "/k.patt", patterns.get(), &error);
  if (patt == nullptr) {
    std::fprintf(stderr, "vision_bench: no pattern rows: %s\n", error.c_str());
  } else {
    auto patt_detector = std::make_unique<arkin::vision::Detector>();
    if (!arkin::vision::make_detector(*patt, arkin::vision::DetectorParams{}, patt_detector.get()).is_ok()) return 1;
    // The empty set holds no marker, so its frames are the same for every family: reused, not rendered again.
    for (int si = 0; si < 3; ++si) {
      std::vector<Frame> frames;
      for (int i = 0; si < 2 && i < n_frames; ++i) {
        arkin::vision::SyntheticScene scene;
        arkin::vision::make_scene(si == 0 ? SceneSet::kEasy : SceneSet::kHard, *patt, 1000 + i, &scene);
        if (!render_frame(scene, *synth, cam, &frames)) return 1;
      }
      const Stats s = run(si < 2 ? frames : sets[2].frames, false, cam, ours(*patt_detector, *ws, cam));
      print_row("arkin (ours), patterns A R K", sets[si].name, s);
    }
  }
  if (only_ours) return 0;

  cv::setNumThreads(1);
  const cv::Ptr<cv::aruco::Dictionary> dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
  for (int refine = 0; refine < 2; ++refine) {
    cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
    if (refine) params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
    for (auto& set : sets) {
      const Stats s = run(set.frames, false, cam, [&](const Frame& f, std::vector<Found>& out) {
        const cv::Mat image(cam.height, cam.width, CV_8UC1, const_cast<std::uint8_t*>(f.pixels.data()));
        std::vector<std::vector<cv::Point2f>> corners;
        std::vector<int> ids;
        cv::aruco::detectMarkers(image, dict, corners, ids, params);
        for (std::size_t i = 0; i < ids.size(); ++i) {
          Found x{ids[i], {}};
          for (int j = 0; j < 4; ++j) x.corners[j] = {corners[i][j].x, corners[i][j].y};
          out.push_back(x);
        }
      });
      print_row(refine ? "OpenCV aruco CORNER_REFINE_SUBPIX" : "OpenCV aruco default", set.name, s);
    }
  }
  for (int decimate = 2; decimate >= 1; --decimate) {
    apriltag_family_t* tf = tag36h11_create();
    apriltag_detector_t* td = apriltag_detector_create();
    apriltag_detector_add_family(td, tf);
    td->nthreads = 1;
    td->quad_decimate = static_cast<float>(decimate);
    for (auto& set : sets) {
      const Stats s = run(set.frames, true, cam, [&](const Frame& f, std::vector<Found>& out) {
        image_u8_t im{cam.width, cam.height, cam.width, const_cast<std::uint8_t*>(f.pixels.data())};
        zarray_t* dets = apriltag_detector_detect(td, &im);
        for (int i = 0; i < zarray_size(dets); ++i) {
          apriltag_detection_t* det;
          zarray_get(dets, i, &det);
          // libapriltag reports corners 0.5 px larger than OpenCV's pixel-centre convention (measured here: the
          // mean offset column is ~+0.5 without this shift); shift into the ground truth's convention.
          Found x{det->id, {}};
          for (int j = 0; j < 4; ++j) x.corners[j] = {det->p[j][0] - apriltag_shift, det->p[j][1] - apriltag_shift};
          out.push_back(x);
        }
        apriltag_detections_destroy(dets);
      });
      print_row(decimate == 2 ? "AprilTag 3 quad_decimate 2" : "AprilTag 3 quad_decimate 1", set.name, s);
    }
    apriltag_detector_destroy(td);
    tag36h11_destroy(tf);
  }
  return 0;
}
