// `arkin pen`: the tracked pen (docs/REGISTRATION.md).
//   arkin pen calibrate --scene S.toml [--marker ID] (--camera | --synthetic | --poses poses.csv) [--dry-run]
//       pivot calibration of the pen's tip; writes [pen] (marker, tip, pivot_rms_m) into the scene.
//   arkin pen pick-frame --scene S.toml --name flange (--camera | --synthetic [--variant V] | --poses tips.csv)
//       [--no-handedness] [--out-frames DIR] [--view SINK] [--dry-run]
//       three still points (origin, +x, xy-plane on +y) -> a [[frames]] entry relative to the world marker.
// --camera reads the scene's [camera] source (a V4L2 device, a video file or an image pattern, through OpenCV),
// detects both markers in each frame and tracks the pen, until the pick is done, the source ends, or (a
// device) the calibration's 12 s of frames at --fps are in. --record DIR (with --synthetic) writes every
// synthetic frame as DIR/frame_NNNNN.png: a recording --camera can replay, frame for frame.
// Stillness: a 0.5 s window, 1 s of rest per point (frame_picking.hpp), counted in frames at --fps.
// --synthetic runs the pen world of firmware_like/pen/pen_script.hpp through the scene's camera (rendered, detected,
// IPPE); its ground truth is printed beside the result. --poses reads recorded poses, one per line:
//   t_s, tx, ty, tz, qw, qx, qy, qz      calibrate: T_ref_pen (pivot fixed in ref); pick-frame: T_world_pen
// ('#' lines are comments; a line "t_s, -" is a frame where the pen was not seen).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "base/output_path.hpp"
#include "firmware_like/command_registry.hpp"
#include "firmware_like/commands/number_checks.hpp"
#include "firmware_like/loop/loop_setup.hpp"
#include "firmware_like/pen/frame_picking.hpp"
#include "firmware_like/pen/pen_camera.hpp"
#include "firmware_like/pen/pen_script.hpp"
#include "firmware_like/pen/pivot_calibration.hpp"
#include "firmware_like/scene/scene.hpp"
#include "firmware_like/scene/scene_edit.hpp"
#include "hal/camera/camera_frame.hpp"
#include "hal/camera/opencv_camera.hpp"
#include "hal/sink/frame_sink.hpp"
#include "render/overlays.hpp"
#include "render/render_camera.hpp"
#include "vision/families.hpp"

namespace arkin_pen_command {  // named: `arkin` is a unity build (CMakeLists.txt)

using arkin::Pose3;
namespace pen = arkin::pen;
namespace scene = arkin::scene;

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

struct Options {
  std::string scene;
  int marker = -1;
  bool synthetic = false;
  std::string poses;
  double fps = 30.0;
  bool dry_run = false;
  std::string name;
  std::string variant = "good";
  bool no_handedness = false;
  std::string out_frames;
  bool camera = false;
  std::string record;
  std::string view;
};

// Writes frame `k` of a synthetic run as DIR/frame_NNNNN.png (1-based, as OpenCV's image-pattern source counts).
// False (reported) when the file cannot be written.
bool record_frame(const std::string& folder, int k, arkin::ImageView<const arkin::Gray8> gray) {
  if (folder.empty()) return true;
  const cv::Mat image(gray.height(), gray.width(), CV_8UC1, const_cast<arkin::Gray8*>(gray.row(0)),
                      static_cast<std::size_t>(gray.stride()));
  char path[512];
  std::snprintf(path, sizeof path, "%s/frame_%05d.png", folder.c_str(), k + 1);
  if (!cv::imwrite(path, image)) {
    std::fprintf(stderr, "arkin pen: --record: cannot write %s\n", path);
    return false;
  }
  return true;
}

// The pen seen by the scene's camera: frames from its source, both markers detected, the pen tracked.
class CameraPen {
 public:
  bool open(const arkin::scene::Scene& scene, const arkin::CameraIntrinsics& camera,
            const arkin::vision::MarkerFamily& family, const arkin::pen::PenMarkers& markers) {
    if (scene.camera.source == "synthetic") {
      std::fprintf(stderr,
                   "arkin pen: --camera: %s's [camera] source is \"synthetic\"; use --synthetic, or set the "
                   "source to a device, video or image pattern\n",
                   scene.file.c_str());
      return false;
    }
    const arkin::hal::CameraOpenResult opened = source_.open(scene.camera.source, camera.width, camera.height);
    if (!opened.ok) {
      std::fprintf(stderr, "arkin pen: %s\n", opened.error.c_str());
      return false;
    }
    if (opened.width != camera.width || opened.height != camera.height) {
      std::fprintf(stderr, "arkin pen: %s gives %dx%d frames but the camera model is %dx%d\n",
                   scene.camera.source.c_str(), opened.width, opened.height, camera.width, camera.height);
      return false;
    }
    device_ = scene.camera.source.rfind("/dev/", 0) == 0;
    if (!arkin::vision::make_detector(family, {}, detector_.get()).is_ok()) return false;
    tracker_.emplace(camera, markers);
    return true;
  }
  // False at the end of the source (or on a read error, which is reported).
  bool next(arkin::pen::PenObservation* obs) {
    const arkin::Status s = source_.read(*frame_);
    if (!s.is_ok()) {
      if (s.code() != arkin::StatusCode::kNotFound) std::fprintf(stderr, "arkin pen: camera: %s\n", s.message());
      return false;
    }
    *obs = tracker_->observe(arkin::vision::detect(*detector_, *workspace_, image()));
    return true;
  }
  [[nodiscard]] arkin::ImageView<const arkin::Gray8> image() const { return frame_->gray.view(); }
  [[nodiscard]] bool device() const { return device_; }

 private:
  arkin::hal::OpenCvCamera source_;
  std::unique_ptr<arkin::hal::CameraFrame> frame_ = std::make_unique<arkin::hal::CameraFrame>();
  std::unique_ptr<arkin::vision::Detector> detector_ = std::make_unique<arkin::vision::Detector>();
  std::unique_ptr<arkin::vision::DetectorWorkspace> workspace_ = std::make_unique<arkin::vision::DetectorWorkspace>();
  std::optional<arkin::pen::PenTracker> tracker_;
  bool device_ = false;
};

// One recorded pose per line; nullopt for a frame where the pen was not seen.
bool read_poses(const std::string& path, std::vector<std::optional<Pose3>>* out, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot read";
    return false;
  }
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    for (char& c : line) c = c == ',' ? ' ' : c;
    std::istringstream ss(line);
    double t = 0, v[7];
    std::string rest;
    if (!(ss >> t)) {
      *error = path + ":" + std::to_string(line_no) + ": expected t_s, tx, ty, tz, qw, qx, qy, qz";
      return false;
    }
    if (ss >> rest && rest == "-") {
      out->push_back(std::nullopt);
      continue;
    }
    std::istringstream values(line);
    values >> t;
    for (double& x : v) {
      if (!(values >> x) || !std::isfinite(x)) {
        *error = path + ":" + std::to_string(line_no) + ": expected t_s, tx, ty, tz, qw, qx, qy, qz";
        return false;
      }
    }
    out->push_back(Pose3::from_quaternion({v[0], v[1], v[2]}, Eigen::Quaterniond(v[3], v[4], v[5], v[6])));
  }
  return true;
}

struct Setup {
  scene::Scene scene;
  arkin::CameraIntrinsics camera;
  pen::PenMarkers markers;
  const arkin::vision::MarkerFamily* family = nullptr;
};

// Scene, camera, the world marker (role world, else base) and the pen marker.
bool load_setup(const Options& o, int pen_marker, Setup* s) {
  scene::LoadResult load = scene::load_scene(o.scene);
  if (!load.scene) {
    std::fprintf(stderr, "%s", load.errors.c_str());
    return false;
  }
  s->scene = std::move(*load.scene);
  std::string error;
  if (!arkin::loop::camera_from_scene(s->scene, s->camera, error)) {
    std::fprintf(stderr, "arkin pen: %s\n", error.c_str());
    return false;
  }
  const scene::Marker* world = s->scene.marker_with_role(scene::MarkerRole::kWorld);
  if (world == nullptr) world = s->scene.marker_with_role(scene::MarkerRole::kBase);
  const scene::Marker* pen_m = nullptr;
  for (const scene::Marker& m : s->scene.markers) pen_m = m.id == pen_marker ? &m : pen_m;
  if (world == nullptr || pen_m == nullptr) {
    std::fprintf(stderr, "arkin pen: %s needs a marker with role \"world\" (or \"base\") and the pen's marker %d\n",
                 o.scene.c_str(), pen_marker);
    return false;
  }
  s->markers = {world->id, world->size_m, pen_m->id, pen_m->size_m};
  s->family = arkin::vision::find_family(pen_m->family);
  if (s->family == nullptr || world->family != pen_m->family) {
    std::fprintf(stderr, "arkin pen: the world and pen markers must share one detectable family\n");
    return false;
  }
  return true;
}

// The folders the command will write frames into, proved writable before the first frame.
bool output_folders_ready(const char* command, const Options& o) {
  for (const auto& [folder, flag] : {std::pair{o.record, "--record"}, std::pair{o.out_frames, "--out-frames"}}) {
    if (folder.empty()) continue;
    if (std::string problem = arkin::prepare_output_folder(folder, std::string(flag)); !problem.empty()) {
      std::fprintf(stderr, "arkin pen %s: %s\n", command, problem.c_str());
      return false;
    }
  }
  return true;
}

int calibrate(const Options& o) {
  if (!output_folders_ready("calibrate", o)) return 1;
  int pen_marker = o.marker;
  if (pen_marker < 0) {
    scene::LoadResult peek = scene::load_scene(o.scene);
    if (peek.scene && peek.scene->pen) pen_marker = peek.scene->pen->marker_id;
  }
  if (pen_marker < 0) {
    std::fprintf(stderr, "arkin pen calibrate: --marker ID is needed (the scene has no [pen] table yet)\n");
    return 2;
  }
  Setup s;
  if (!load_setup(o, pen_marker, &s)) return 1;
  auto calibration = std::make_unique<pen::PivotCalibration>();
  int frames = 0, seen = 0;
  const pen::PenWorld world = pen::pen_world();
  if (o.camera) {
    CameraPen camera;
    if (!camera.open(s.scene, s.camera, *s.family, s.markers)) return 1;
    const int device_frames = static_cast<int>(pen::kPivotSeconds * o.fps);
    pen::PenObservation obs;
    while ((!camera.device() || frames < device_frames) && camera.next(&obs)) {
      ++frames;
      if (obs.pen_seen && calibration->add(obs.T_cam_pen)) ++seen;
    }
  } else if (o.synthetic) {
    pen::SyntheticPenCamera camera(s.camera, *s.family, s.markers);
    pen::PenTracker tracker(s.camera, s.markers);
    frames = static_cast<int>(pen::kPivotSeconds * o.fps);
    for (int k = 0; k < frames; ++k) {
      const Pose3 T_cam_pen = world.T_cam_world * pen::pivot_script(world, k / o.fps);
      const pen::PenObservation obs =
          tracker.observe(camera.capture(world.T_cam_world, T_cam_pen, static_cast<std::uint64_t>(k) + 1));
      if (!record_frame(o.record, k, camera.image())) return 1;
      if (obs.pen_seen && calibration->add(obs.T_cam_pen)) ++seen;
    }
  } else {
    std::vector<std::optional<Pose3>> poses;
    std::string error;
    if (!read_poses(o.poses, &poses, &error)) {
      std::fprintf(stderr, "arkin pen calibrate: %s\n", error.c_str());
      return 1;
    }
    frames = static_cast<int>(poses.size());
    for (const auto& p : poses) seen += p && calibration->add(*p) ? 1 : 0;
  }
  const pen::PivotResult r = calibration->solve();
  std::printf("pivot calibration: %d frames, pen seen in %d, %d poses used, %d rejected\n", frames, seen, r.poses_used,
              r.poses_rejected);
  std::printf("  tip (pen marker frame) = (%.5f, %.5f, %.5f) m, pivot = (%.5f, %.5f, %.5f) m\n", r.tip_pen.x(),
              r.tip_pen.y(), r.tip_pen.z(), r.pivot_ref.x(), r.pivot_ref.y(), r.pivot_ref.z());
  std::printf("  residual rms %.3f mm, max %.3f mm, condition %.1f\n", r.rms_m * 1e3, r.max_residual_m * 1e3,
              r.condition);
  if (o.synthetic) {
    std::printf("  synthetic truth: tip error %.3f mm\n", (r.tip_pen - world.tip_pen).norm() * 1e3);
  }
  if (!r.ok()) {
    std::fprintf(stderr, "arkin pen calibrate: refused: %s\n", r.status.message());
    return 1;
  }
  if (o.dry_run) return 0;
  scene::Pen p;
  p.marker_id = pen_marker;
  p.tip_m = r.tip_pen;
  p.pivot_rms_m = r.rms_m;
  if (const std::string e = scene::write_pen_table(o.scene, p); !e.empty()) {
    std::fprintf(stderr, "arkin pen calibrate: %s\n", e.c_str());
    return 1;
  }
  std::printf("  wrote [pen] to %s\n", o.scene.c_str());
  return 0;
}

// The live view: the frame in colour, the world marker's axes, the tip, the picked points, the picked axes.
// Goes to `folder` as pick_NNNN.png (every third frame, and the last) and, every frame, to `sink` when given.
struct ViewOut {
  std::string folder;
  std::unique_ptr<arkin::hal::FrameSink> sink;
  std::uint64_t written = 0;
};

void write_view(ViewOut& out, int k, arkin::ImageView<const arkin::Gray8> gray,
                const arkin::render::RenderCamera& camera, const pen::PenObservation& obs, const Eigen::Vector3d* tip,
                const pen::ThreePointPick& pick, const pen::PickedFrame* frame) {
  const bool png = !out.folder.empty() && (k % 3 == 0 || frame != nullptr);
  if (!png && !out.sink) return;
  cv::Mat rgb(gray.height(), gray.width(), CV_8UC3);
  for (int y = 0; y < gray.height(); ++y) {
    for (int x = 0; x < gray.width(); ++x) {
      const auto g = gray.row(y)[x];
      rgb.at<cv::Vec3b>(y, x) = cv::Vec3b(g, g, g);
    }
  }
  arkin::ImageView<arkin::Rgb8> view(reinterpret_cast<arkin::Rgb8*>(rgb.data), rgb.cols, rgb.rows,
                                     static_cast<int>(rgb.step[0] / 3));
  if (obs.world_seen) {
    arkin::render::draw_axes(view, camera, obs.T_cam_world, 0.05, 2.0f, "world");
    for (int i = 0; i < pick.picked(); ++i) {
      const Eigen::Vector3d p = obs.T_cam_world * pick.points()[static_cast<std::size_t>(i)];
      arkin::render::draw_segment_3d(view, camera, p - Eigen::Vector3d(0.004, 0, 0), p + Eigen::Vector3d(0.004, 0, 0),
                                     {255, 220, 0}, 2.0f);
      arkin::render::draw_segment_3d(view, camera, p - Eigen::Vector3d(0, 0.004, 0), p + Eigen::Vector3d(0, 0.004, 0),
                                     {255, 220, 0}, 2.0f);
    }
    if (tip != nullptr) {
      const Eigen::Vector3d p = obs.T_cam_world * *tip;
      arkin::render::draw_segment_3d(view, camera, obs.T_cam_pen.t, p, {0, 255, 255}, 2.0f);
    }
    if (frame != nullptr && frame->ok()) {
      arkin::render::draw_axes(view, camera, obs.T_cam_world * frame->T_ref_frame, 0.05, 2.5f, "picked");
    }
  }
  char text[96];
  std::snprintf(text, sizeof text, "pick %d/3%s", pick.picked(), pick.still().needs_motion() ? "  move on" : "");
  arkin::render::draw_text(view, 8, 8, text, {.scale = 2});
  if (out.sink) {
    if (const arkin::Status s = out.sink->write(view, ++out.written); !s.is_ok()) {
      std::fprintf(stderr, "arkin pen: view: %s\n", s.message());
      out.sink.reset();
    }
  }
  if (!png) return;
  char path[512];
  if (frame != nullptr) {
    std::snprintf(path, sizeof path, "%s/pick_final.png", out.folder.c_str());
  } else {
    std::snprintf(path, sizeof path, "%s/pick_%05d.png", out.folder.c_str(), k);
  }
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  cv::imwrite(path, bgr);
}

int pick_frame(const Options& o) {
  if (!output_folders_ready("pick-frame", o)) return 1;
  scene::LoadResult peek = scene::load_scene(o.scene);
  if (!peek.scene) {
    std::fprintf(stderr, "%s", peek.errors.c_str());
    return 1;
  }
  if (!peek.scene->pen) {
    std::fprintf(stderr, "arkin pen pick-frame: %s has no [pen] table: run arkin pen calibrate first\n",
                 o.scene.c_str());
    return 1;
  }
  const scene::Pen pen_table = *peek.scene->pen;
  Setup s;
  if (!load_setup(o, pen_table.marker_id, &s)) return 1;
  pen::PickVariant variant = pen::PickVariant::kGood;
  if (o.variant == "collinear")
    variant = pen::PickVariant::kCollinear;
  else if (o.variant == "too-close")
    variant = pen::PickVariant::kTooClose;
  else if (o.variant == "wrong-side")
    variant = pen::PickVariant::kWrongSide;
  else if (o.variant != "good") {
    std::fprintf(stderr, "arkin pen pick-frame: --variant is good, collinear, too-close or wrong-side\n");
    return 2;
  }
  const pen::PenWorld world = pen::pen_world(variant);
  pen::ThreePointPick pick(pen::stillness_for_fps(o.fps));
  const char* names[3] = {"origin", "+x point", "xy-plane point"};
  const auto report = [&](int done) {
    if (done < 0) return;
    const Eigen::Vector3d& p = pick.points()[static_cast<std::size_t>(done)];
    std::printf("  %s: (%.5f, %.5f, %.5f) m in marker %d, mean of %d still frames (%d rejected)\n", names[done], p.x(),
                p.y(), p.z(), s.markers.world_id, pick.still().samples(), pick.still().rejected());
  };
  std::printf("pick-frame \"%s\": rest the tip on the origin, then on +x, then in the xy-plane on +y\n",
              o.name.c_str());
  std::unique_ptr<pen::SyntheticPenCamera> camera;
  const arkin::Expected<arkin::render::RenderCamera> render_camera =
      arkin::render::make_render_camera(s.camera, 0.01, 10.0);
  pen::PenObservation last;
  ViewOut view;
  view.folder = o.out_frames;
  if (!o.view.empty()) {
    arkin::hal::SinkOpenResult opened = arkin::hal::open_sink(o.view, s.camera.width, s.camera.height);
    if (!opened.sink) {
      std::fprintf(stderr, "arkin pen pick-frame: --view %s: %s\n", o.view.c_str(), opened.error.c_str());
      return 1;
    }
    view.sink = std::move(opened.sink);
  }
  // One frame seen (camera or synthetic): the tip, when both markers are, into the pick, and the live view.
  auto observed = [&](int k, arkin::ImageView<const arkin::Gray8> image) {
    Eigen::Vector3d tip;
    const bool both = last.world_seen && last.pen_seen;
    if (both) tip = last.tip_world(pen_table.tip_m);
    report(pick.push(both ? &tip : nullptr));
    if (render_camera.has_value()) {
      write_view(view, k, image, render_camera.value(), last, both ? &tip : nullptr, pick, nullptr);
    }
  };
  std::unique_ptr<CameraPen> live;
  if (o.camera) {
    live = std::make_unique<CameraPen>();
    if (!live->open(s.scene, s.camera, *s.family, s.markers)) return 1;
    // A device runs until the third point is picked, at most 2 minutes of frames; a file until it ends.
    const int device_frames = static_cast<int>(120.0 * o.fps);
    for (int k = 0; !pick.done() && (!live->device() || k < device_frames) && live->next(&last); ++k) {
      observed(k, live->image());
    }
  } else if (o.synthetic) {
    camera = std::make_unique<pen::SyntheticPenCamera>(s.camera, *s.family, s.markers);
    pen::PenTracker tracker(s.camera, s.markers);
    const int frames = static_cast<int>(pen::kPickSeconds * o.fps);
    for (int k = 0; k < frames; ++k) {
      const pen::PickScriptFrame f = pen::pick_script(world, k / o.fps);
      last = tracker.observe(
          camera->capture(world.T_cam_world, world.T_cam_world * f.T_world_pen, static_cast<std::uint64_t>(k) + 1));
      observed(k, camera->image());
      if (!record_frame(o.record, k, camera->image())) return 1;
    }
  } else {
    std::vector<std::optional<Pose3>> poses;
    std::string error;
    if (!read_poses(o.poses, &poses, &error)) {
      std::fprintf(stderr, "arkin pen pick-frame: %s\n", error.c_str());
      return 1;
    }
    for (const auto& p : poses) {
      const Eigen::Vector3d tip = p ? (*p * pen_table.tip_m) : Eigen::Vector3d::Zero();
      report(pick.push(p ? &tip : nullptr));
    }
  }
  if (!pick.done()) {
    std::fprintf(stderr, "arkin pen pick-frame: refused: only %d of 3 points were still long enough to pick\n",
                 pick.picked());
    return 1;
  }
  pen::FrameFromPointsParams params;
  if (!o.no_handedness) params.expected_z = Eigen::Vector3d::UnitZ();  // the world marker's +z, out of the table
  const pen::PickedFrame frame = pen::frame_from_points(pick.points()[0], pick.points()[1], pick.points()[2], params);
  if (!frame.ok()) {
    std::fprintf(stderr, "arkin pen pick-frame: refused: %s\n", frame.status.message());
    return 1;
  }
  if ((camera || live) && render_camera.has_value()) {  // the last view, with the picked axes
    write_view(view, 9999, camera ? camera->image() : live->image(), render_camera.value(), last, nullptr, pick,
               &frame);
  }
  const Eigen::Quaterniond q = frame.T_ref_frame.quaternion();
  std::printf("  frame \"%s\" in marker %d: t = (%.5f, %.5f, %.5f) m, q = (%.6f, %.6f, %.6f, %.6f)\n", o.name.c_str(),
              s.markers.world_id, frame.T_ref_frame.t.x(), frame.T_ref_frame.t.y(), frame.T_ref_frame.t.z(), q.w(),
              q.x(), q.y(), q.z());
  if (o.synthetic) {
    std::printf("  synthetic truth: position error %.3f mm, orientation error %.3f deg\n",
                arkin::translation_distance(frame.T_ref_frame, world.T_world_flange) * 1e3,
                arkin::rotation_angle_between(frame.T_ref_frame.R, world.T_world_flange.R) * kRadToDeg);
  }
  if (o.dry_run) return 0;
  scene::CommunicationFrame f;
  f.name = o.name;
  f.marker_id = s.markers.world_id;
  f.T_marker_frame = frame.T_ref_frame;
  if (const std::string e = scene::write_frame(o.scene, f); !e.empty()) {
    std::fprintf(stderr, "arkin pen pick-frame: %s\n", e.c_str());
    return 1;
  }
  std::printf("  wrote [[frames]] \"%s\" to %s\n", o.name.c_str(), o.scene.c_str());
  return 0;
}

arkin::cli::Action setup(CLI::App& app) {
  auto o = std::make_shared<Options>();
  app.require_subcommand(1);
  CLI::App* cal = app.add_subcommand("calibrate", "pivot calibration of the pen tip; writes [pen] into the scene");
  CLI::App* pick = app.add_subcommand("pick-frame", "pick a communication frame with the pen; writes [[frames]]");
  for (CLI::App* sub : {cal, pick}) {
    sub->add_option("--scene", o->scene, "scene file (TOML)")->required();
    auto* camera = sub->add_flag("--camera", o->camera, "frames from the scene's [camera] source");
    auto* synthetic = sub->add_flag("--synthetic", o->synthetic, "the synthetic pen world through the scene camera");
    auto* poses = sub->add_option("--poses", o->poses, "recorded poses CSV: t_s, tx, ty, tz, qw, qx, qy, qz");
    synthetic->excludes(poses);
    camera->excludes(poses);
    camera->excludes(synthetic);
    sub->add_option("--record", o->record, "with --synthetic: write each frame as DIR/frame_NNNNN.png")
        ->needs(synthetic);
    sub->add_option("--fps", o->fps, "frames per second of the synthetic run or the camera")
        ->capture_default_str()
        ->check(arkin::cli::between(5.0, 240.0));
    sub->add_flag("--dry-run", o->dry_run, "print the result, do not write the scene");
  }
  cal->add_option("--marker", o->marker, "the pen's marker id (default: the scene's [pen] marker)");
  pick->add_option("--name", o->name, "the frame's name in the scene")->required();
  pick->add_option("--variant", o->variant, "synthetic picks: good, collinear, too-close, wrong-side")
      ->capture_default_str();
  pick->add_flag("--no-handedness", o->no_handedness, "accept z pointing into the world marker's surface");
  pick->add_option("--out-frames", o->out_frames, "write the live view as PNG frames into this folder");
  pick->add_option("--view", o->view,
                   "show the live view in a sink: window[:TITLE], fb:/dev/fbN, mp4:FILE, png:PATTERN");
  return [o, cal, pick] {
    std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress and refusals (stderr) stay in order when piped
    if (!o->synthetic && !o->camera && o->poses.empty()) {
      std::fprintf(stderr, "arkin pen: give --camera, --synthetic or --poses FILE\n");
      return 2;
    }
    if (cal->parsed()) return calibrate(*o);
    if (pick->parsed()) return pick_frame(*o);
    return 2;
  };
}

const bool registered =
    arkin::cli::register_command({"pen", "the tracked pen: pivot calibration, frame picking", setup});

}  // namespace arkin_pen_command
