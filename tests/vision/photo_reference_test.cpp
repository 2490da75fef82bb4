// Ours against two references on the same photograph-like pixels, condition by condition (photo_scenes.hpp):
// libapriltag 3 (quad_decimate 1, one thread) and OpenCV 4.6's cv::aruco (DICT_APRILTAG_36h11,
// CORNER_REFINE_SUBPIX, one thread). Recall at least AprilTag's and ArUco's, no false positives, and corners that
// agree with AprilTag's to 0.25 px (median over the tags both find); the agreement with ArUco's corners is printed.
// Times are the bench's job (bench/vision --photos).
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <opencv2/aruco.hpp>
#include <opencv2/core/utility.hpp>
#include <vector>

#include "tests/vision/photo_scenes.hpp"
#include "vision/detector.hpp"
#include "vision/synthetic.hpp"

namespace arkin::vision {
namespace {

struct Found {
  int id;
  std::array<Eigen::Vector2d, 4> corners;
};

struct Score {
  int truths = 0, matched = 0, false_positives = 0;
};

// Matches `found` to the truth (id equal, every corner within a quarter side, in any cyclic order for
// AprilTag's corner order); returns the matched detection per truth (-1: none).
std::vector<int> match(const SyntheticTruth& truth, const std::vector<Found>& found, Score* s) {
  std::vector<int> of_truth(truth.size(), -1);
  std::vector<bool> used(found.size(), false);
  for (std::size_t t = 0; t < truth.size(); ++t) {
    for (std::size_t i = 0; i < found.size(); ++i) {
      if (used[i] || found[i].id != truth[t].id) continue;
      bool near = false;
      for (int order = 0; order < 8 && !near; ++order) {  // 4 cyclic shifts, both directions
        double e = 0.0;
        for (int j = 0; j < 4; ++j) {
          const int k = order < 4 ? (j + order) & 3 : (order - j + 8) & 3;
          e = std::max(e, (found[i].corners[k] - truth[t].corners[j]).norm());
        }
        near = e < 0.25 * truth[t].side_px;
      }
      if (!near) continue;
      used[i] = true;
      of_truth[t] = static_cast<int>(i);
      if (truth[t].in_frame) ++s->matched;
      break;
    }
    if (truth[t].in_frame) ++s->truths;
  }
  for (bool u : used) s->false_positives += u ? 0 : 1;
  return of_truth;
}

// Per corner of `ours`, the distance to the nearest corner of the reference's detection of the same truth, for
// the tags in view both found (the reference's corner order may differ).
void add_agreement(const SyntheticTruth& truth, const std::vector<int>& a, const std::vector<Found>& ours,
                   const std::vector<int>& b, const std::vector<Found>& reference, std::vector<double>* agreement) {
  for (std::size_t t = 0; t < truth.size(); ++t) {
    if (a[t] < 0 || b[t] < 0 || !truth[t].in_frame) continue;
    for (int j = 0; j < 4; ++j) {
      double best = 1e9;
      for (const Eigen::Vector2d& q : reference[static_cast<std::size_t>(b[t])].corners) {
        best = std::min(best, (ours[static_cast<std::size_t>(a[t])].corners[j] - q).norm());
      }
      agreement->push_back(best);
    }
  }
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

TEST(PhotoReference, RecallAtLeastAprilTagsAndArucosWithAgreeingCornersPerCondition) {
  const MarkerFamily& family = *find_family("tag36h11");
  auto detector = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(family, DetectorParams{}, detector.get()).is_ok());
  auto ws = std::make_unique<DetectorWorkspace>(1920, 1080);
  auto synth = std::make_unique<SyntheticWorkspace>();
  apriltag_family_t* tf = tag36h11_create();
  apriltag_detector_t* td = apriltag_detector_create();
  apriltag_detector_add_family(td, tf);
  td->nthreads = 1;
  td->quad_decimate = 1.0f;
  cv::setNumThreads(1);
  const cv::Ptr<cv::aruco::Dictionary> dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
  const cv::Ptr<cv::aruco::DetectorParameters> aruco_params = cv::aruco::DetectorParameters::create();
  aruco_params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  std::vector<Gray8> pixels(limits::kMaxFramePixels);
  for (int c = 0; c < static_cast<int>(photo::Condition::kCount); ++c) {
    const auto condition = static_cast<photo::Condition>(c);
    Score ours_score, april_score, aruco_score;
    std::vector<double> agree_april, agree_aruco;  // per corner, tags both found
    for (int i = 0; i < photo::frame_count(condition, 30); ++i) {
      SyntheticScene scene;
      photo::make_photo_scene(condition, family, i, &scene);
      const int w = scene.camera.width, h = scene.camera.height;
      ImageView<Gray8> frame(pixels.data(), w, h);
      SyntheticTruth truth;
      ASSERT_TRUE(render_synthetic(scene, *synth, frame, &truth).is_ok());
      std::vector<Found> ours, april, aruco;
      for (const Detection& d : detect(*detector, *ws, frame).markers) ours.push_back({d.id, d.corners});
      image_u8_t im{w, h, w, pixels.data()};
      zarray_t* dets = apriltag_detector_detect(td, &im);
      for (int k = 0; k < zarray_size(dets); ++k) {
        apriltag_detection_t* det;
        zarray_get(dets, k, &det);
        Found f{det->id, {}};
        // libapriltag's corners are 0.5 px larger than the pixel-centre convention (bench/vision).
        for (int j = 0; j < 4; ++j) f.corners[j] = {det->p[j][0] - 0.5, det->p[j][1] - 0.5};
        april.push_back(f);
      }
      apriltag_detections_destroy(dets);
      const cv::Mat image(h, w, CV_8UC1, pixels.data());
      std::vector<std::vector<cv::Point2f>> aruco_corners;
      std::vector<int> aruco_ids;
      cv::aruco::detectMarkers(image, dict, aruco_corners, aruco_ids, aruco_params);
      for (std::size_t k = 0; k < aruco_ids.size(); ++k) {
        Found f{aruco_ids[k], {}};  // OpenCV's corners are in the pixel-centre convention already
        for (int j = 0; j < 4; ++j) f.corners[j] = {aruco_corners[k][j].x, aruco_corners[k][j].y};
        aruco.push_back(f);
      }
      const std::vector<int> a = match(truth, ours, &ours_score);
      const std::vector<int> b = match(truth, april, &april_score);
      const std::vector<int> r = match(truth, aruco, &aruco_score);
      add_agreement(truth, a, ours, b, april, &agree_april);
      add_agreement(truth, a, ours, r, aruco, &agree_aruco);
    }
    // Every condition at least AprilTag d1's and ArUco's recall. The steep sheet (80 tags seen at 60-80 deg): 778 of
    // 778 as AprilTag d1 (777 before the quad fit tried the ends of near-tied corner points, 774 before refinement's
    // retrace of corners that move too far and of sides it finds no edge along, 769 without the second quad fit).
    // Tags of 12-20 px: 152 of 180 against AprilTag d1's 151 (149 without the small contours' hull quads, 147
    // without the small quads' second read either); the misses are ragged contours and reads that match no code, 3
    // tags merged into clutter (bench/vision/detect_misses.cpp).
    EXPECT_GE(ours_score.matched, april_score.matched)
        << photo::name(condition) << ": ours " << ours_score.matched << ", AprilTag d1 " << april_score.matched
        << " of " << ours_score.truths;
    EXPECT_GE(ours_score.matched, aruco_score.matched)
        << photo::name(condition) << ": ours " << ours_score.matched << ", ArUco " << aruco_score.matched << " of "
        << ours_score.truths;
    EXPECT_EQ(ours_score.false_positives, 0) << photo::name(condition);
    EXPECT_LE(median(agree_april), 0.25) << photo::name(condition);
    std::printf(
        "%-12s ours %d, AprilTag d1 %d, ArUco %d of %d; false positives %d / %d / %d; median corner agreement "
        "with AprilTag %.3f px, with ArUco %.3f px\n",
        photo::name(condition), ours_score.matched, april_score.matched, aruco_score.matched, ours_score.truths,
        ours_score.false_positives, april_score.false_positives, aruco_score.false_positives, median(agree_april),
        median(agree_aruco));
  }
  apriltag_detector_destroy(td);
  tag36h11_destroy(tf);
}

}  // namespace
}  // namespace arkin::vision
