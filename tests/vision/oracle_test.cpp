// Host-only oracles: OpenCV's own marker images decode to the same ids and corners with our detector,
// libapriltag reads our synthetic tag36h11 frames as the ids we rendered, and our IPPE agrees with
// cv::solvePnP(SOLVEPNP_IPPE_SQUARE).
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <gtest/gtest.h>

#include <memory>
#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <vector>

#include "vision/detector.hpp"
#include "vision/pose_ippe.hpp"
#include "vision/synthetic.hpp"

namespace arkin::vision {
namespace {

TEST(VisionOracle, OpenCvDrawnMarkersDecodeToTheSameIdsAndCorners) {
  const struct {
    const char* ours;
    cv::aruco::PREDEFINED_DICTIONARY_NAME cv_name;
  } pairs[] = {{"tag36h11", cv::aruco::DICT_APRILTAG_36h11},
               {"tag25h9", cv::aruco::DICT_APRILTAG_25h9},
               {"aruco_4x4_50", cv::aruco::DICT_4X4_50},
               {"aruco_5x5_100", cv::aruco::DICT_5X5_100},
               {"aruco_6x6_250", cv::aruco::DICT_6X6_250}};
  auto ws = std::make_unique<DetectorWorkspace>();
  auto detector = std::make_unique<Detector>();
  for (const auto& p : pairs) {
    const MarkerFamily& f = *find_family(p.ours);
    ASSERT_TRUE(make_detector(f, DetectorParams{}, detector.get()).is_ok());
    const cv::Ptr<cv::aruco::Dictionary> dict = cv::aruco::getPredefinedDictionary(p.cv_name);
    const int cell = 8, side = cell * f.cells_per_side();
    for (int id = 0; id < f.code_count; id += 7) {
      cv::Mat frame(side + 4 * cell, side + 4 * cell, CV_8UC1, cv::Scalar(255));
      cv::Mat marker;
      dict->drawMarker(id, side, marker, 1);
      marker.copyTo(frame(cv::Rect(2 * cell, 2 * cell, side, side)));
      const Detections& d = detect(*detector, *ws, ImageView<const Gray8>(frame.ptr<Gray8>(0), frame.cols, frame.rows));
      ASSERT_EQ(d.markers.size(), 1U) << p.ours << " id " << id;
      EXPECT_EQ(d.markers[0].id, id) << p.ours;
      // The black square spans pixels [2 cell, 2 cell + side): its corners sit half a pixel outside those centres.
      const double lo = 2 * cell - 0.5, hi = 2 * cell + side - 0.5;
      const Eigen::Vector2d expected[4] = {{lo, lo}, {hi, lo}, {hi, hi}, {lo, hi}};
      for (int j = 0; j < 4; ++j) EXPECT_LT((d.markers[0].corners[j] - expected[j]).norm(), 0.1) << p.ours << " " << j;
    }
  }
}

TEST(VisionOracle, LibApriltagReadsOurSyntheticFramesAsTheRenderedIds) {
  const MarkerFamily& f = *find_family("tag36h11");
  auto synth = std::make_unique<SyntheticWorkspace>();
  std::vector<Gray8> pixels(640 * 480);
  apriltag_family_t* tf = tag36h11_create();
  apriltag_detector_t* td = apriltag_detector_create();
  apriltag_detector_add_family(td, tf);
  td->nthreads = 1;
  int matched = 0, total = 0;
  for (int i = 0; i < 20; ++i) {
    SyntheticScene scene;
    make_scene(SceneSet::kEasy, f, 300 + i, &scene);
    SyntheticTruth truth;
    ASSERT_TRUE(render_synthetic(scene, *synth, ImageView<Gray8>(pixels.data(), 640, 480), &truth).is_ok());
    image_u8_t im{640, 480, 640, pixels.data()};
    zarray_t* dets = apriltag_detector_detect(td, &im);
    for (const MarkerTruth& t : truth) {
      ++total;
      for (int k = 0; k < zarray_size(dets); ++k) {
        apriltag_detection_t* det;
        zarray_get(dets, k, &det);
        Eigen::Vector2d c = Eigen::Vector2d::Zero();
        for (int j = 0; j < 4; ++j) c += 0.25 * Eigen::Vector2d(det->p[j][0] - 0.5, det->p[j][1] - 0.5);
        const Eigen::Vector2d tc = 0.25 * (t.corners[0] + t.corners[1] + t.corners[2] + t.corners[3]);
        if ((c - tc).norm() < 0.25 * t.side_px) {
          EXPECT_EQ(det->id, t.id);
          ++matched;
        }
      }
    }
    apriltag_detections_destroy(dets);
  }
  apriltag_detector_destroy(td);
  tag36h11_destroy(tf);
  EXPECT_EQ(matched, total);
}

TEST(VisionOracle, IppeAgreesWithOpenCvSolvePnpIppeSquare) {
  CameraIntrinsics cam;
  cam.distortion = {-0.1, 0.02, 0.0005, -0.0003, 0.0};
  const cv::Matx33d K(cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  const std::vector<double> D(cam.distortion.begin(), cam.distortion.end());
  const double s = 0.05, h = s / 2;
  const std::vector<cv::Point3d> object = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
  for (int i = 0; i < 20; ++i) {
    const Pose3 T = marker_pose_for_pixel(cam, 150.0 + 15.0 * i, 120.0 + 11.0 * i, 50.0 + 4.0 * i, s, 0.3 * i,
                                          (8.0 + 2.0 * i) * 3.14159265358979 / 180.0, 0.7 * i);
    std::array<Eigen::Vector2d, 4> corners;
    std::vector<cv::Point2d> image;
    for (int j = 0; j < 4; ++j) {
      corners[j] = project(cam, T * Eigen::Vector3d(object[j].x, object[j].y, 0.0));
      // A little deterministic noise so the problem is not exact.
      corners[j] += Eigen::Vector2d(0.1 * std::sin(7.0 * i + j), 0.1 * std::cos(5.0 * i + 2 * j));
      image.emplace_back(corners[j].x(), corners[j].y());
    }
    SquarePoseSolutions ours;
    ASSERT_TRUE(solve_square_pose(cam, corners, s, &ours).is_ok());
    std::vector<cv::Mat> rvecs, tvecs;
    cv::Mat errors;
    cv::solvePnPGeneric(object, image, K, D, rvecs, tvecs, false, cv::SOLVEPNP_IPPE_SQUARE, cv::noArray(),
                        cv::noArray(), errors);
    ASSERT_GE(rvecs.size(), 1U);
    cv::Matx33d R;
    cv::Rodrigues(rvecs[0], R);
    Eigen::Matrix3d Rcv;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) Rcv(r, c) = R(r, c);
    }
    const Eigen::Vector3d tcv(tvecs[0].at<double>(0), tvecs[0].at<double>(1), tvecs[0].at<double>(2));
    EXPECT_LT(rotation_angle_between(ours.best().R, Rcv), 2e-3) << i;  // rad
    EXPECT_LT((ours.best().t - tcv).norm(), 1e-4) << i;                // m
  }
}

}  // namespace
}  // namespace arkin::vision
