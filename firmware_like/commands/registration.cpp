// `arkin registration check`: how well the real world is registered, against the synthetic scenes' ground truth
// (docs/REGISTRATION.md).
//   arkin registration check --scene S.toml --frame flange [--max-mm 2 --max-deg 0.5]
//       the scene's communication frame (picked with `arkin pen pick-frame --synthetic`) against the true frame of
//       the synthetic pen world (firmware_like/pen/pen_script.hpp).
//   arkin registration check --board board.toml [--frames 40] [--hide 0.5] [--misplace ID] [--max-mm 1 --max-deg 0.3]
//       the board pose (vision/board.hpp) on synthetic frames of the board seen from varied poses, with a fraction of
//       its markers hidden (a different set each frame) and optionally one marker glued 8 mm off its place;
//       --save-frame F.png keeps the first frame (for `arkin marker --board B --calib C F.png`).
// Prints the position / orientation errors (mean, max); exits 1 when a --max-* bound is exceeded.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "firmware_like/command_registry.hpp"
#include "firmware_like/commands/number_checks.hpp"
#include "firmware_like/pen/pen_script.hpp"
#include "firmware_like/scene/scene.hpp"
#include "vision/board.hpp"
#include "vision/board_file.hpp"
#include "vision/detector.hpp"
#include "vision/synthetic.hpp"

namespace arkin_registration_command {  // named: `arkin` is a unity build (CMakeLists.txt)

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadToDeg = 180.0 / kPi;

struct Options {
  std::string scene;
  std::string frame;
  std::string board;
  int frames = 40;
  double hide = 0.0;
  int misplace = -1;
  double max_mm = 0.0;
  double max_deg = 0.0;
  std::string save_frame;
};

int verdict(const Options& o, double position_mm, double orientation_deg) {
  if ((o.max_mm > 0.0 && position_mm > o.max_mm) || (o.max_deg > 0.0 && orientation_deg > o.max_deg)) {
    std::printf("FAIL: above the bounds (%.3f mm, %.3f deg)\n", o.max_mm, o.max_deg);
    return 3;  // a check that failed (README's exit codes)
  }
  return 0;
}

int check_frame(const Options& o) {
  const arkin::scene::LoadResult load = arkin::scene::load_scene(o.scene);
  if (!load.scene) {
    std::fprintf(stderr, "%s", load.errors.c_str());
    return 1;
  }
  const arkin::scene::CommunicationFrame* f = load.scene->frame_named(o.frame);
  if (f == nullptr) {
    std::fprintf(stderr, "arkin registration check: %s has no frame \"%s\"\n", o.scene.c_str(), o.frame.c_str());
    return 1;
  }
  const arkin::pen::PenWorld world = arkin::pen::pen_world();
  const double mm = arkin::translation_distance(f->T_marker_frame, world.T_world_flange) * 1e3;
  const double deg = arkin::rotation_angle_between(f->T_marker_frame.R, world.T_world_flange.R) * kRadToDeg;
  std::printf(
      "frame \"%s\" (marker %d) vs the synthetic pen world's true frame: position error %.3f mm, "
      "orientation error %.3f deg\n",
      o.frame.c_str(), f->marker_id, mm, deg);
  return verdict(o, mm, deg);
}

int check_board(const Options& o) {
  const arkin::vision::BoardLoad load = arkin::vision::load_board_file(o.board);
  if (!load.board) {
    std::fprintf(stderr, "%s", load.errors.c_str());
    return 1;
  }
  const arkin::vision::Board& board = *load.board;
  if (o.misplace >= 0 && board.find(o.misplace) == nullptr) {
    std::fprintf(stderr, "arkin registration check: --misplace %d is not on the board\n", o.misplace);
    return 2;
  }
  // Board extent: the camera distance is chosen so the whole board spans ~40 % of the image width.
  double extent = 0.0;
  for (const arkin::vision::BoardMarker& m : board.markers) {
    for (const Eigen::Vector3d& c : m.corners_board) extent = std::max(extent, 2.0 * c.head<2>().norm());
  }
  const arkin::CameraIntrinsics camera;
  auto detector = std::make_unique<arkin::vision::Detector>();
  if (!arkin::vision::make_detector(*board.family, {}, detector.get()).is_ok()) return 2;
  auto workspace = std::make_unique<arkin::vision::DetectorWorkspace>();
  auto synthetic = std::make_unique<arkin::vision::SyntheticWorkspace>();
  std::vector<arkin::Gray8> pixels(static_cast<std::size_t>(camera.width * camera.height));
  arkin::vision::SyntheticScene scene;
  scene.camera = camera;
  scene.family = board.family;
  scene.blur_sigma_px = 0.6;
  scene.noise_sigma = 2.0;
  scene.clutter_shapes = 20;
  const int n = static_cast<int>(board.markers.size());
  const int hidden = std::clamp(static_cast<int>(std::lround(o.hide * n)), 0, n - 1);
  double sum_mm = 0, max_mm = 0, sum_deg = 0, max_deg = 0, sum_rms = 0;
  int solved = 0, used = 0, rejected = 0, misplaced_rejected = 0;
  for (int i = 0; i < o.frames; ++i) {
    const arkin::Pose3 truth = arkin::vision::marker_pose_for_pixel(
        camera, 260.0 + 25.0 * (i % 5), 200.0 + 20.0 * (i % 4), 250.0 + 10.0 * (i % 3), extent, 0.4 * i,
        (15 + 6 * (i % 6)) * kPi / 180.0, 0.7 * i);
    scene.markers.clear();
    for (int k = 0; k < n; ++k) {
      if (((k - i) % n + n) % n < hidden) continue;  // a different run of markers hidden each frame
      const arkin::vision::BoardMarker& m = board.markers[static_cast<std::size_t>(k)];
      arkin::Pose3 T_board_marker = m.T_board_marker;
      if (m.id == o.misplace) T_board_marker = T_board_marker * arkin::Pose3::translation({0.008, -0.003, 0.0});
      (void)scene.markers.push_back({m.id, m.side_m, truth * T_board_marker, 0});
    }
    scene.seed = static_cast<std::uint64_t>(i) + 1;
    if (!arkin::vision::render_synthetic(scene, *synthetic, {pixels.data(), camera.width, camera.height}, nullptr)
             .is_ok()) {
      continue;
    }
    if (i == 0 && !o.save_frame.empty() &&
        !cv::imwrite(o.save_frame, cv::Mat(camera.height, camera.width, CV_8UC1, pixels.data()))) {
      std::fprintf(stderr, "arkin registration check: cannot write %s\n", o.save_frame.c_str());
      return 1;
    }
    const arkin::vision::Detections& d =
        arkin::vision::detect(*detector, *workspace, {pixels.data(), camera.width, camera.height});
    const arkin::vision::BoardPose p =
        arkin::vision::estimate_board_pose(board, camera, {d.markers.begin(), d.markers.size()});
    if (!p.ok()) continue;
    ++solved;
    const double mm = arkin::translation_distance(p.T_cam_board, truth) * 1e3;
    const double deg = arkin::rotation_angle_between(p.T_cam_board.R, truth.R) * kRadToDeg;
    sum_mm += mm;
    sum_deg += deg;
    max_mm = std::max(max_mm, mm);
    max_deg = std::max(max_deg, deg);
    sum_rms += p.rms_px;
    used += static_cast<int>(p.used_ids.size());
    rejected += static_cast<int>(p.rejected_ids.size());
    for (int id : p.rejected_ids) misplaced_rejected += id == o.misplace ? 1 : 0;
  }
  std::printf("board %s: %d markers, %d hidden per frame; %d of %d synthetic frames solved\n", o.board.c_str(), n,
              hidden, solved, o.frames);
  if (solved == 0) return 1;
  std::printf("  position error mean %.3f mm, max %.3f mm; orientation error mean %.3f deg, max %.3f deg\n",
              sum_mm / solved, max_mm, sum_deg / solved, max_deg);
  std::printf("  markers used %.1f per frame, rejected %.2f per frame, reprojection rms %.3f px\n",
              static_cast<double>(used) / solved, static_cast<double>(rejected) / solved, sum_rms / solved);
  if (o.misplace >= 0) {
    std::printf("  misplaced marker %d rejected in %d of %d frames\n", o.misplace, misplaced_rejected, solved);
  }
  if (solved < o.frames) {
    std::printf("FAIL: %d frames without a board pose\n", o.frames - solved);
    return 1;
  }
  return verdict(o, max_mm, max_deg);
}

arkin::cli::Action setup(CLI::App& app) {
  auto o = std::make_shared<Options>();
  app.require_subcommand(1);
  CLI::App* check = app.add_subcommand("check", "registration error against the synthetic ground truth");
  auto* scene = check->add_option("--scene", o->scene, "scene file with the picked frame");
  check->add_option("--frame", o->frame, "the frame's name (with --scene)")->needs(scene);
  auto* board = check->add_option("--board", o->board, "board file (TOML)");
  board->excludes(scene);
  check->add_option("--frames", o->frames, "synthetic board frames")
      ->capture_default_str()
      ->check(arkin::cli::between(1, 10000));
  check->add_option("--hide", o->hide, "fraction of the board's markers hidden per frame")
      ->check(arkin::cli::between(0.0, 0.9));
  check->add_option("--misplace", o->misplace, "marker id glued 8 mm off its place on the board");
  check->add_option("--save-frame", o->save_frame, "with --board: write the first synthetic frame (PNG)");
  check->add_option("--max-mm", o->max_mm, "fail above this position error (mm)");
  check->add_option("--max-deg", o->max_deg, "fail above this orientation error (deg)");
  return [o] {
    if (!o->board.empty()) return check_board(*o);
    if (!o->scene.empty() && !o->frame.empty()) return check_frame(*o);
    std::fprintf(stderr, "arkin registration check: give --scene S --frame NAME, or --board B\n");
    return 2;
  };
}

const bool registered =
    arkin::cli::register_command({"registration", "check frame and board registration against ground truth", setup});

}  // namespace arkin_registration_command
