// `arkin detect --family F [--calib cam.yaml --marker-size M] [--json] IMAGE...`: markers in image files.
// F is a coded family (tag36h11, ...) or ARToolKit pattern files: patt:a.patt,b.patt (ids in that order).
// One line per image; with --json this schema:
//   {"image":..., "width":..., "height":..., "ms":..., "markers":[{"id":..., "family":..., "hamming":...,
//    "corners":[[x,y],...x4], "pose":{"t":[x,y,z], "q":[w,x,y,z], "reproj_err_px":..., "ambiguity":...}}],
//    "decimated":..., "status":"ok" or the cap's message, "capped":true|false,
//    "rejected":{"size","frame_border","sparse","contour","shape","refine","contrast","border","code","duplicate"}}
// "capped": a cap was hit (--max-markers, quads, components, contour budget), so the image may hold more markers;
// "rejected": candidates dropped per stage (vision/detector.hpp, Rejections).
// Pattern markers add "pattern" (the file's name) and "confidence" (correlation 0..1) after "hamming".
// Corners: pixel centres at integer coordinates, TL, TR, BR, BL of the marker. "pose" only with --calib and
// --marker-size (metres, the black square's side); t in metres, q = T_cam_marker's rotation.
// "ms" is detection + pose time for that image. Images are read with OpenCV (host edge), converted to grey.
// Any image size: the detector's workspace is (re)built for the largest image so far, up to kMaxDetectPixels
// (3840 x 2160, ~105 MB); a larger image is area-averaged by the smallest integer factor that fits, detected at
// that size, and its corners are mapped back to the full image ("decimated": factor in the JSON, 1 = none).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "firmware_like/command_registry.hpp"
#include "firmware_like/commands/number_checks.hpp"
#include "hal/camera/image_file.hpp"
#include "vision/calibration_file.hpp"
#include "vision/detector.hpp"
#include "vision/pattern_file.hpp"
#include "vision/pose_ippe.hpp"

namespace arkin_detect_command {  // named: `arkin` is a unity build (CMakeLists.txt)

// Largest image detected without averaging it down first (pixels).
constexpr long kMaxDetectPixels = 3840L * 2160L;

struct Options {
  std::string family = "tag36h11";
  std::string calib;
  double marker_size_m = 0.0;
  bool json = false;
  int max_correction_bits = -1;
  int max_markers = arkin::vision::DetectorParams{}.max_markers;
  double min_pattern_confidence = arkin::vision::DetectorParams{}.min_pattern_confidence;
  std::vector<std::string> images;
};

std::string json_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}

int run(const Options& o) {
  auto patterns = std::make_unique<arkin::vision::PatternSet>();
  std::string error;
  const arkin::vision::MarkerFamily* family = arkin::vision::resolve_family_spec(o.family, patterns.get(), &error);
  if (family == nullptr) {
    std::fprintf(stderr, "arkin detect: %s\n", error.c_str());
    return 2;
  }
  const bool with_pose = !o.calib.empty();
  arkin::CameraIntrinsics camera;
  if (with_pose) {
    if (!(o.marker_size_m > 0.0)) {
      std::fprintf(stderr, "arkin detect: --calib needs --marker-size (metres, > 0)\n");
      return 2;
    }
    const arkin::vision::CalibrationLoad load = arkin::vision::load_calibration_file(o.calib);
    if (!load.ok) {
      std::fprintf(stderr, "arkin detect: %s\n", load.error.c_str());
      return 1;
    }
    camera = load.camera;
  }
  arkin::vision::DetectorParams params;
  params.max_correction_bits = o.max_correction_bits;
  params.max_markers = o.max_markers;
  params.min_pattern_confidence = o.min_pattern_confidence;
  auto detector = std::make_unique<arkin::vision::Detector>();
  if (const arkin::Status s = arkin::vision::make_detector(*family, params, detector.get()); !s.is_ok()) {
    std::fprintf(stderr, "arkin detect: %s\n", s.message());
    return 2;
  }
  std::unique_ptr<arkin::vision::DetectorWorkspace> workspace;
  int failures = 0;
  for (const std::string& path : o.images) {
    std::string problem;
    const cv::Mat image = arkin::hal::read_image(path, cv::IMREAD_GRAYSCALE, problem);
    if (image.empty()) {
      std::fprintf(stderr, "arkin detect: %s\n", problem.c_str());
      ++failures;
      continue;
    }
    if (with_pose && (image.cols != camera.width || image.rows != camera.height)) {
      std::fprintf(stderr, "arkin detect: %s: image is %dx%d but %s calibrates %dx%d\n", path.c_str(), image.cols,
                   image.rows, o.calib.c_str(), camera.width, camera.height);
      ++failures;
      continue;
    }
    // Above kMaxDetectPixels: average down by the smallest integer factor that fits.
    int factor = 1;
    while (static_cast<long>(image.cols / factor) * (image.rows / factor) > kMaxDetectPixels) ++factor;
    cv::Mat small;
    if (factor > 1) cv::resize(image, small, cv::Size(image.cols / factor, image.rows / factor), 0, 0, cv::INTER_AREA);
    const cv::Mat& searched = factor > 1 ? small : image;
    if (!workspace || !workspace->fits(searched.cols, searched.rows)) {
      const int w = std::max(searched.cols, workspace ? workspace->max_width() : 0);
      const int h = std::max(searched.rows, workspace ? workspace->max_height() : 0);
      workspace.reset();
      workspace = std::make_unique<arkin::vision::DetectorWorkspace>(w, h);
    }
    const arkin::ImageView<const arkin::Gray8> view(searched.ptr<arkin::Gray8>(0), searched.cols, searched.rows,
                                                    static_cast<int>(searched.step[0]));
    const auto t0 = std::chrono::steady_clock::now();
    arkin::vision::Detections& d = workspace->result;
    (void)arkin::vision::detect(*detector, *workspace, view);
    if (factor > 1) {
      // Pixel (x, y) of the averaged image covers full-image pixels f x .. f x + f - 1: its centre is f x + (f-1)/2.
      for (arkin::vision::Detection& m : d.markers) {
        for (Eigen::Vector2d& c : m.corners) c = factor * c + Eigen::Vector2d::Constant(0.5 * (factor - 1));
      }
    }
    struct PoseOut {
      arkin::vision::SquarePoseSolutions solutions;
      bool ok = false;
    };
    std::vector<PoseOut> poses(d.markers.size());
    if (with_pose) {
      for (std::size_t i = 0; i < d.markers.size(); ++i) {
        poses[i].ok =
            arkin::vision::solve_square_pose(camera, d.markers[i].corners, o.marker_size_m, &poses[i].solutions)
                .is_ok();
        if (poses[i].ok) {
          arkin::Pose3& best = poses[i].solutions.T_cam_marker[0];
          best = arkin::vision::refine_square_pose(camera, d.markers[i].corners, o.marker_size_m, best);
          poses[i].solutions.reproj_err_px[0] =
              arkin::vision::square_reprojection_error(camera, d.markers[i].corners, o.marker_size_m, best);
        }
      }
    }
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (d.status.code() == arkin::StatusCode::kInvalidArgument) {
      std::fprintf(stderr, "arkin detect: %s: %s\n", path.c_str(), d.status.message());
      ++failures;
      continue;
    }
    if (!o.json) {
      // cppcheck-suppress invalidPrintfArgType_uint ; size() is std::size_t, which cppcheck takes for unsigned long
      std::printf("%s: %dx%d, %.3f ms, %zu marker(s)%s%s\n", path.c_str(), image.cols, image.rows, ms, d.markers.size(),
                  d.status.is_ok() ? "" : ", ", d.status.is_ok() ? "" : d.status.message());
    } else {
      std::printf("{\"image\":\"%s\",\"width\":%d,\"height\":%d,\"ms\":%.3f,\"markers\":[", json_escape(path).c_str(),
                  image.cols, image.rows, ms);
    }
    const bool pattern = family->patterns != nullptr;
    for (std::size_t i = 0; i < d.markers.size(); ++i) {
      const arkin::vision::Detection& m = d.markers[i];
      if (!o.json) {
        if (pattern) {
          std::printf("  id %d (pattern %s, confidence %.3f) corners", m.id, family->patterns->name(m.id),
                      m.confidence);
        } else {
          std::printf("  id %d (%s, %d bit(s) corrected) corners", m.id, family->name, m.hamming);
        }
        for (const auto& c : m.corners) std::printf(" (%.2f, %.2f)", c.x(), c.y());
        if (with_pose && poses[i].ok) {
          const arkin::Pose3& p = poses[i].solutions.best();
          std::printf(" t = (%.4f, %.4f, %.4f) m, reprojection %.3f px, ambiguity %.3f", p.t.x(), p.t.y(), p.t.z(),
                      poses[i].solutions.reproj_err_px[0], poses[i].solutions.ambiguity);
        }
        std::printf("\n");
        continue;
      }
      std::printf("%s{\"id\":%d,\"family\":\"%s\",\"hamming\":%d,", i ? "," : "", m.id, family->name, m.hamming);
      if (pattern) {
        std::printf("\"pattern\":\"%s\",\"confidence\":%.4f,", json_escape(family->patterns->name(m.id)).c_str(),
                    m.confidence);
      }
      std::printf("\"corners\":[");
      for (int j = 0; j < 4; ++j) std::printf("%s[%.3f,%.3f]", j ? "," : "", m.corners[j].x(), m.corners[j].y());
      std::printf("]");
      if (with_pose && poses[i].ok) {
        const arkin::Pose3& p = poses[i].solutions.best();
        const Eigen::Quaterniond q = p.quaternion();
        std::printf(
            ",\"pose\":{\"t\":[%.6f,%.6f,%.6f],\"q\":[%.6f,%.6f,%.6f,%.6f],\"reproj_err_px\":%.4f,"
            "\"ambiguity\":%.4f}",
            p.t.x(), p.t.y(), p.t.z(), q.w(), q.x(), q.y(), q.z(), poses[i].solutions.reproj_err_px[0],
            poses[i].solutions.ambiguity);
      }
      std::printf("}");
    }
    if (o.json) {
      const arkin::vision::Rejections& r = d.rejected;
      std::printf(
          "],\"decimated\":%d,\"status\":\"%s\",\"capped\":%s,\"rejected\":{\"size\":%lld,\"frame_border\":%lld,"
          "\"sparse\":%lld,\"contour\":%lld,\"shape\":%lld,\"refine\":%lld,\"contrast\":%lld,\"border\":%lld,"
          "\"code\":%lld,\"duplicate\":%lld}}\n",
          factor, d.status.is_ok() ? "ok" : json_escape(d.status.message()).c_str(), d.capped ? "true" : "false",
          static_cast<long long>(r.size), static_cast<long long>(r.frame_border), static_cast<long long>(r.sparse),
          static_cast<long long>(r.contour), static_cast<long long>(r.shape), static_cast<long long>(r.refine),
          static_cast<long long>(r.contrast), static_cast<long long>(r.border), static_cast<long long>(r.code),
          static_cast<long long>(r.duplicate));
    }
  }
  return failures == 0 ? 0 : 1;
}

arkin::cli::Action setup(CLI::App& app) {
  auto o = std::make_shared<Options>();
  app.add_option("--family", o->family,
                 "marker family: tag36h11, tag25h9, aruco_4x4_50, aruco_5x5_100, aruco_6x6_250, or pattern files "
                 "patt:a.patt[,b.patt...]")
      ->capture_default_str();
  app.add_option("--min-confidence", o->min_pattern_confidence, "pattern markers: least correlation accepted, 0..1")
      ->check(arkin::cli::between(0, 1))
      ->capture_default_str();
  app.add_option("--calib", o->calib, "camera calibration (OpenCV FileStorage or ROS camera_info YAML)");
  app.add_option("--marker-size", o->marker_size_m, "black square side in metres (with --calib)")
      ->check(arkin::cli::above(0, 10));
  app.add_option("--max-correction", o->max_correction_bits,
                 "bit errors corrected (capped by the family); -1: the family's default, 0 for 4x4 families, else 2")
      ->check(arkin::cli::between(-1, 16))
      ->capture_default_str();
  app.add_option("--max-markers", o->max_markers, "markers reported per image, 1..256 (more: \"capped\")")
      ->capture_default_str();
  app.add_flag("--json", o->json, "one JSON object per image");
  app.add_option("images", o->images, "image files")->required();
  return [o] { return run(*o); };
}

const bool registered = arkin::cli::register_command({"detect", "detect markers (and poses) in image files", setup});

}  // namespace arkin_detect_command
