// `arkin calibrate --source SRC (--chessboard COLSxROWS | --charuco COLSxROWS --marker-m M [--dict D])
//                  --square-m S [--max-frames N] [--every K] [--min-views V] [--max-rms PX] --out calib.yaml`
// Camera calibration from views of a planar board, through OpenCV (host edge, start-up tool):
//   SRC: a V4L2 device (/dev/video0), a video file or a printf image pattern ("views/%02d.png"), read with
//        hal::OpenCvCamera.
//   --chessboard COLSxROWS: inner corners per row x per column (OpenCV's pattern size), squares S metres.
//   --charuco COLSxROWS: squares per row x per column, squares S and markers M metres, dictionary D.
// Each frame: board corners (findChessboardCorners + cornerSubPix, or detectMarkers +
// interpolateCornersCharuco); then cv::calibrateCamera (calibrateCameraCharuco) with the 5-coefficient
// model (k3 fixed at 0 unless --estimate-k3). Prints the RMS reprojection error (px) and the intrinsics; refuses (exit
// 1, nothing written) with fewer than --min-views usable views or an RMS above --max-rms. Writes OpenCV FileStorage
// YAML (image_width, image_height, camera_matrix, distortion_coefficients), which vision::load_calibration_file reads —
// the file is parsed back with it before it is written.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "base/output_path.hpp"
#include "firmware_like/command_registry.hpp"
#include "firmware_like/commands/number_checks.hpp"
#include "hal/camera/opencv_camera.hpp"
#include "vision/calibration_file.hpp"

namespace arkin_calibrate_command {  // named: `arkin` is a unity build (CMakeLists.txt)

struct Options {
  std::string source;
  std::string chessboard;
  std::string charuco;
  double square_m = 0.0;
  double marker_m = 0.0;
  std::string dict = "DICT_4X4_50";
  int max_frames = 0;  // 0: every frame of a file source; 500 for a live device
  int every = 1;
  int min_views = 10;
  double max_rms_px = 1.0;
  bool estimate_k3 = false;
  std::string out;
};

// A ChArUco view needs this many interpolated corners to constrain its pose (calibrateCameraCharuco
// itself rejects views under 4).
constexpr int kMinCharucoCorners = 6;
constexpr int kLiveDeviceFrames = 500;

bool parse_size(const std::string& text, int* cols, int* rows) {
  char x = 0;
  char rest = 0;
  return std::sscanf(text.c_str(), "%d%c%d%c", cols, &x, rows, &rest) == 3 && (x == 'x' || x == 'X');
}

struct DictionaryName {
  const char* name;
  cv::aruco::PREDEFINED_DICTIONARY_NAME id;
};
constexpr DictionaryName kDictionaries[] = {{"DICT_4X4_50", cv::aruco::DICT_4X4_50},
                                            {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
                                            {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
                                            {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
                                            {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
                                            {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
                                            {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
                                            {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
                                            {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
                                            {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
                                            {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
                                            {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
                                            {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
                                            {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
                                            {"DICT_7X7_250", cv::aruco::DICT_7X7_250},
                                            {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
                                            {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL}};

// The folder must exist (or be creatable) and be writable before minutes of capture are spent.
std::string output_problem(const std::string& path) {
  return arkin::prepare_output_file(path, "the calibration");
}

struct Board {
  bool charuco = false;
  cv::Size pattern;  // chessboard: inner corners; charuco: squares
  cv::Ptr<cv::aruco::Dictionary> dictionary;
  cv::Ptr<cv::aruco::CharucoBoard> charuco_board;
  std::vector<cv::Point3f> chessboard_points;  // board frame, metres, z = 0
};

// The views found so far, in the shape calibrateCamera / calibrateCameraCharuco take.
struct Views {
  std::vector<std::vector<cv::Point2f>> image_points;
  std::vector<std::vector<cv::Point3f>> object_points;  // chessboard
  std::vector<std::vector<int>> charuco_ids;            // charuco
  std::vector<long> frame_numbers;
  long corners = 0;
};

// Corners of the board in one grey frame; false when the board is not (usably) there.
bool find_board(const Board& board, const cv::Mat& gray, Views& views) {
  std::vector<cv::Point2f> corners;
  if (!board.charuco) {
    if (!cv::findChessboardCorners(gray, board.pattern, corners,
                                   cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
      return false;
    }
    cv::cornerSubPix(gray, corners, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 40, 0.001));
    views.object_points.push_back(board.chessboard_points);
  } else {
    std::vector<std::vector<cv::Point2f>> marker_corners;
    std::vector<int> marker_ids;
    cv::aruco::detectMarkers(gray, board.dictionary, marker_corners, marker_ids);
    if (marker_ids.empty()) return false;
    std::vector<int> ids;
    if (cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, gray, board.charuco_board, corners, ids) <
        kMinCharucoCorners) {
      return false;
    }
    views.charuco_ids.push_back(ids);
  }
  views.corners += static_cast<long>(corners.size());
  views.image_points.push_back(std::move(corners));
  return true;
}

std::string yaml_text(const cv::Mat& K, const cv::Mat& D, cv::Size image, const Options& o, int views, double rms) {
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  const std::time_t now = std::time(nullptr);
  char stamp[64];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  fs << "calibration_time" << stamp;
  fs << "board" << (o.charuco.empty() ? "chessboard " + o.chessboard : "charuco " + o.charuco + " " + o.dict);
  fs << "square_size_m" << o.square_m;
  if (!o.charuco.empty()) fs << "marker_size_m" << o.marker_m;
  fs << "views" << views;
  fs << "image_width" << image.width;
  fs << "image_height" << image.height;
  fs << "camera_matrix" << K;
  fs << "distortion_coefficients" << D;
  fs << "avg_reprojection_error" << rms;
  return fs.releaseAndGetString();
}

int run(const Options& o) {
  if (o.chessboard.empty() == o.charuco.empty()) {
    std::fprintf(stderr, "arkin calibrate: give exactly one of --chessboard COLSxROWS or --charuco COLSxROWS\n");
    return 2;
  }
  Board board;
  board.charuco = !o.charuco.empty();
  int cols = 0, rows = 0;
  if (!parse_size(board.charuco ? o.charuco : o.chessboard, &cols, &rows) || cols < 3 || rows < 3 || cols > 100 ||
      rows > 100) {
    std::fprintf(stderr, "arkin calibrate: %s '%s': expected COLSxROWS, each 3..100 (e.g. 9x6)\n",
                 board.charuco ? "--charuco" : "--chessboard", (board.charuco ? o.charuco : o.chessboard).c_str());
    return 2;
  }
  board.pattern = cv::Size(cols, rows);
  if (!(o.square_m > 0.0)) {
    std::fprintf(stderr, "arkin calibrate: --square-m: expected the square side in metres (> 0)\n");
    return 2;
  }
  if (board.charuco) {
    if (!(o.marker_m > 0.0) || !(o.marker_m < o.square_m)) {
      std::fprintf(stderr, "arkin calibrate: --marker-m: expected the marker side in metres, 0 < M < --square-m\n");
      return 2;
    }
    for (const DictionaryName& d : kDictionaries) {
      if (o.dict == d.name) board.dictionary = cv::aruco::getPredefinedDictionary(d.id);
    }
    if (!board.dictionary) {
      std::fprintf(stderr, "arkin calibrate: --dict: unknown dictionary '%s' (known:", o.dict.c_str());
      for (const DictionaryName& d : kDictionaries) std::fprintf(stderr, " %s", d.name);
      std::fprintf(stderr, ")\n");
      return 2;
    }
    board.charuco_board = cv::aruco::CharucoBoard::create(cols, rows, static_cast<float>(o.square_m),
                                                          static_cast<float>(o.marker_m), board.dictionary);
  } else {
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        board.chessboard_points.emplace_back(static_cast<float>(c * o.square_m), static_cast<float>(r * o.square_m),
                                             0.0f);
      }
    }
  }
  if (const std::string why = output_problem(o.out); !why.empty()) {
    std::fprintf(stderr, "arkin calibrate: --out %s: cannot write: %s\n", o.out.c_str(), why.c_str());
    return 1;
  }

  arkin::hal::OpenCvCamera camera;
  const arkin::hal::CameraOpenResult opened = camera.open(o.source);
  if (!opened.ok) {
    std::fprintf(stderr, "arkin calibrate: --source %s\n", opened.error.c_str());
    return 1;
  }
  const bool live = o.source.rfind("/dev/video", 0) == 0;
  const long max_frames = o.max_frames > 0 ? o.max_frames : (live ? kLiveDeviceFrames : 0);
  auto frame = std::make_unique<arkin::hal::CameraFrame>();
  Views views;
  cv::Size image_size;
  long frames = 0;
  while (max_frames == 0 || frames < max_frames) {
    const arkin::Status s = camera.read(*frame);
    if (s.code() == arkin::StatusCode::kNotFound) break;
    if (!s.is_ok()) {
      std::fprintf(stderr, "arkin calibrate: %s: frame %ld: %s\n", o.source.c_str(), frames, s.message());
      return 1;
    }
    const long number = frames++;
    const arkin::ImageView<arkin::Gray8> g = frame->gray.view();
    const cv::Mat gray(g.height(), g.width(), CV_8UC1, g.data(), static_cast<std::size_t>(g.stride()));
    if (image_size.empty()) image_size = gray.size();
    if (gray.size() != image_size) {
      std::fprintf(stderr, "arkin calibrate: %s: frame %ld is %dx%d, the first was %dx%d\n", o.source.c_str(), number,
                   gray.cols, gray.rows, image_size.width, image_size.height);
      return 1;
    }
    if (number % o.every != 0) continue;
    if (find_board(board, gray, views)) {
      views.frame_numbers.push_back(number);
      std::printf("frame %ld: %zu corners\n", number, views.image_points.back().size());
    } else {
      std::printf("frame %ld: no board\n", number);
    }
    std::fflush(stdout);
  }
  const char* kind = board.charuco ? "ChArUco board" : "chessboard";
  const int usable = static_cast<int>(views.image_points.size());
  if (frames == 0) {
    std::fprintf(stderr, "arkin calibrate: %s: no frames\n", o.source.c_str());
    return 1;
  }
  if (usable == 0) {
    std::fprintf(stderr, "arkin calibrate: no %s %dx%d found in any of %ld frames (check --%s and the lighting)\n",
                 kind, cols, rows, frames, board.charuco ? "charuco" : "chessboard");
    return 1;
  }
  if (usable < o.min_views) {
    std::fprintf(stderr,
                 "arkin calibrate: refusing: %d usable views of the %s in %ld frames, need at least %d "
                 "(--min-views); show the board at more angles and distances\n",
                 usable, kind, frames, o.min_views);
    return 1;
  }

  cv::Mat K, D, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  // k3 stays 0 unless asked: with views that do not fill the image corners it trades off against k2 and
  // extrapolates wildly there (a wide-angle lens may need it).
  const int flags = o.estimate_k3 ? 0 : cv::CALIB_FIX_K3;
  std::printf("solving the calibration from %d views of %ld frames ...\n", usable, frames);
  std::fflush(stdout);
  const double rms = board.charuco ? cv::aruco::calibrateCameraCharuco(
                                         views.image_points, views.charuco_ids, board.charuco_board, image_size, K, D,
                                         rvecs, tvecs, cv::noArray(), cv::noArray(), per_view, flags)
                                   : cv::calibrateCamera(views.object_points, views.image_points, image_size, K, D,
                                                         rvecs, tvecs, cv::noArray(), cv::noArray(), per_view, flags);
  K.convertTo(K, CV_64F);
  D.convertTo(D, CV_64F);
  D = D.reshape(1, 1);
  int worst = 0;
  for (int i = 1; i < per_view.rows; ++i) {
    if (per_view.at<double>(i) > per_view.at<double>(worst)) worst = i;
  }
  std::printf("views %d of %ld frames, %ld corners, image %dx%d\n", usable, frames, views.corners, image_size.width,
              image_size.height);
  std::printf("rms_reprojection_px %.4f (worst view: frame %ld, %.4f px)\n", rms, views.frame_numbers[worst],
              per_view.empty() ? rms : per_view.at<double>(worst));
  std::printf("fx %.6f fy %.6f cx %.6f cy %.6f\n", K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2),
              K.at<double>(1, 2));
  std::printf("distortion k1 %.6f k2 %.6f p1 %.6f p2 %.6f k3 %.6f\n", D.at<double>(0), D.at<double>(1), D.at<double>(2),
              D.at<double>(3), D.cols > 4 ? D.at<double>(4) : 0.0);
  if (!std::isfinite(rms) || rms > o.max_rms_px) {
    std::fprintf(stderr,
                 "arkin calibrate: refusing: RMS reprojection error %.4f px is above --max-rms %.4f px (blurred "
                 "views, a wrong board size, or a moving board); nothing written\n",
                 rms, o.max_rms_px);
    return 1;
  }

  const std::string text = yaml_text(K, D, image_size, o, usable, rms);
  // Only a file the project's own loader reads goes out.
  const arkin::vision::CalibrationLoad check = arkin::vision::parse_calibration(text, o.out);
  if (!check.ok) {
    std::fprintf(stderr, "arkin calibrate: the calibration does not read back: %s\n", check.error.c_str());
    return 1;
  }
  std::ofstream file(o.out, std::ios::binary | std::ios::trunc);
  file << text;
  file.close();
  if (!file) {
    std::fprintf(stderr, "arkin calibrate: --out %s: cannot write: %s\n", o.out.c_str(), std::strerror(errno));
    return 1;
  }
  std::printf("wrote %s\n", o.out.c_str());
  return 0;
}

arkin::cli::Action setup(CLI::App& app) {
  auto o = std::make_shared<Options>();
  app.add_option("--source", o->source, "camera: /dev/videoN, a video file or an image pattern (views/%02d.png)")
      ->required();
  app.add_option("--chessboard", o->chessboard, "chessboard inner corners COLSxROWS (e.g. 9x6)");
  app.add_option("--charuco", o->charuco, "ChArUco board squares COLSxROWS (e.g. 7x5)");
  app.add_option("--square-m", o->square_m, "square side in metres")->required();
  app.add_option("--marker-m", o->marker_m, "ChArUco marker side in metres");
  app.add_option("--dict", o->dict, "ChArUco dictionary (OpenCV name)")->capture_default_str();
  app.add_option("--max-frames", o->max_frames, "frames to read (0: all of a file source, 500 of a device)")
      ->check(arkin::cli::at_least(0));
  app.add_option("--every", o->every, "use every K-th frame")->check(arkin::cli::above(0))->capture_default_str();
  app.add_option("--min-views", o->min_views, "refuse with fewer usable views")
      ->check(arkin::cli::between(3, 10000))
      ->capture_default_str();
  app.add_option("--max-rms", o->max_rms_px, "refuse above this RMS reprojection error (px)")
      ->check(arkin::cli::above(0))
      ->capture_default_str();
  app.add_flag("--estimate-k3", o->estimate_k3, "also estimate k3 (wide-angle lenses; default k3 = 0)");
  app.add_option("--out", o->out, "calibration YAML to write (OpenCV FileStorage)")->required();
  return [o] {
    try {
      return run(*o);
    } catch (const cv::Exception& e) {  // OpenCV reports bad input by throwing; this is a start-up tool
      std::fprintf(stderr, "arkin calibrate: OpenCV: %s\n", e.what());
      return 1;
    }
  };
}

const bool registered =
    arkin::cli::register_command({"calibrate", "camera intrinsics from chessboard or ChArUco views", setup});

}  // namespace arkin_calibrate_command
