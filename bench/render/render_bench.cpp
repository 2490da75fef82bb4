// Renderer benchmark: ours vs Mesa through OSMesa (GL 1.x vertex arrays, fixed-function Lambert), the same
// triangles, light, camera and per-frame poses. 640x480. The Gallium driver is chosen when OSMesa loads
// (GALLIUM_DRIVER=llvmpipe|softpipe, LP_NUM_THREADS), so each Mesa configuration is its own process; see
// run_render_bench.sh.
//
//   render_bench <arkin|osmesa|both> [--frames N] [--scene seed_arm|seed_arm_overlays|ur5|dense|all] [--repeat R]
//
// arkin: ours alone (every scene, overlays too), then a reference line: fixed integer work timed the same way, the
// host's own steadiness (run_reference). osmesa: Mesa alone. both: ours and Mesa in one process, each frame drawn by
// one and then the other, so both meet the same moments of a host whose speed drifts; then their ratio.
//
// --repeat R draws each frame R times in a row and keeps its fastest: that takes out single interruptions of a draw,
// not a host whose speed drifts over seconds.
//
// Each scene is timed twice: as an animation (frame f drawn in view f: the robot moves, so its size on screen and
// with it the frame's work change) and held (every frame drawn in the animation's first view: the same work each
// time, so what varies is the timing alone).
//
// Prints per scene and backend: backend scene triangles median_ms max_ms cpu_median_ms cpu_max_ms
// allocations_per_frame held_median_ms held_max_ms; for ours a line work_max_over_median (triangles drawn + pixels
// written over the animation: how much the frames' work itself varies, whatever the timing); with both, a line
// speedup (Mesa's median over ours, animated and held). Wall time (steady_clock) and process CPU time (all threads,
// CLOCK_PROCESS_CPUTIME_ID: it counts llvmpipe's worker threads too). Ours: copy of the camera background into the
// frame + draw (+ overlays). OSMesa: glClear + draw + glFinish (no read-back, which a real overlay would also need:
// this favours Mesa).
#include <GL/gl.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <functional>
#include <string>
#include <vector>

#include "base/heap_guard.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/model_toml.hpp"
#include "render/overlays.hpp"
#include "render/rasterizer.hpp"
#include "render/vrml_loader.hpp"

namespace {

using namespace arkin;
using namespace arkin::render;

constexpr int kWidth = 640, kHeight = 480;

struct Scene {
  std::string name;
  MeshSet meshes;
  std::vector<std::vector<Pose3>> T_cam_body;  // per frame, per body
  bool overlays = false;
};

bool robot_scene(const std::string& model_path, bool standin_geometry, const Pose3& T_cam_world, int frames,
                 Scene& scene) {
  const kinematics::BuiltModel built = kinematics::load_model(model_path);
  if (!built.model) {
    std::fprintf(stderr, "%s\n", built.error_text().c_str());
    return false;
  }
  const kinematics::RobotModel& model = *built.model;
  kinematics::KinData data;
  if (!kinematics::forward_kinematics(model, data, model.zero()).is_ok()) {
    return false;
  }
  MeshSetBuilder builder;
  for (std::size_t b = 0; b < model.bodies.size(); ++b) {
    const kinematics::Body& body = model.bodies[b];
    if (!standin_geometry) {
      if (body.visual_file.empty()) {
        continue;
      }
      const LoadReport r = load_vrml_file(body.visual_file, builder, static_cast<std::uint16_t>(b), body.T_body_visual);
      if (!r.ok) {
        std::fprintf(stderr, "%s\n", r.error.c_str());
        return false;
      }
      continue;
    }
    // No published visuals in the model: a tube from this body's origin to the next body's, and a joint housing.
    const Pose3 T_world_body = kinematics::body_pose(model, data, static_cast<int>(b));
    std::string text =
        "#VRML V2.0 utf8\nShape { appearance Appearance { material Material { diffuseColor 0.3 0.5 0.8 } }"
        " geometry Cylinder { radius 0.06 height 0.13 } }\n";
    if (b + 1 < model.bodies.size()) {
      const Eigen::Vector3d d = T_world_body.inverse() * kinematics::body_pose(model, data, static_cast<int>(b + 1)).t;
      const double length = d.norm();
      if (length > 1e-3) {
        const Eigen::Vector3d y = Eigen::Vector3d::UnitY(), u = d / length;
        Eigen::Vector3d axis = y.cross(u);
        const double angle = std::acos(std::clamp(y.dot(u), -1.0, 1.0));
        if (axis.norm() < 1e-9) {
          axis = Eigen::Vector3d::UnitX();
        }
        axis.normalize();
        char buffer[512];
        std::snprintf(buffer, sizeof buffer,
                      "Transform { translation %g %g %g rotation %g %g %g %g children Shape { appearance Appearance "
                      "{ material Material { diffuseColor 0.8 0.8 0.82 } } geometry Cylinder { radius 0.045 height "
                      "%g } } }\n",
                      d.x() / 2, d.y() / 2, d.z() / 2, axis.x(), axis.y(), axis.z(), angle, length);
        text += buffer;
      }
    }
    const LoadReport r = load_vrml_string(text, body.name, "", builder, static_cast<std::uint16_t>(b));
    if (!r.ok) {
      std::fprintf(stderr, "%s\n", r.error.c_str());
      return false;
    }
  }
  scene.meshes = builder.build();
  const kinematics::JointVector mid = model.mid_limits();
  for (int f = 0; f < frames; ++f) {
    kinematics::JointVector q = mid;
    for (int i = 0; i < model.dof; ++i) {
      q[i] += 0.6 * std::sin(0.05 * f + 0.7 * i);
    }
    if (!kinematics::forward_kinematics(model, data, q).is_ok()) {
      return false;
    }
    std::vector<Pose3> poses(model.bodies.size());
    for (std::size_t b = 0; b < model.bodies.size(); ++b) {
      poses[b] = T_cam_world * kinematics::body_pose(model, data, static_cast<int>(b));
    }
    scene.T_cam_body.push_back(poses);
  }
  return true;
}

void dense_scene(int frames, Scene& scene) {
  // A bumpy sphere of exactly 40000 triangles, radius 0.3 m at 1 m: about a third of the VGA frame.
  constexpr int kSegments = 200, kStacks = 101;
  std::vector<MeshVertex> vertices;
  std::vector<MeshTriangle> triangles;
  for (int s = 0; s <= kStacks; ++s) {
    const double phi = M_PI * s / kStacks;
    for (int i = 0; i <= kSegments; ++i) {
      const double theta = 2 * M_PI * i / kSegments;
      const Eigen::Vector3d n(std::sin(phi) * std::cos(theta), std::cos(phi), std::sin(phi) * std::sin(theta));
      const double r = 0.3 * (1.0 + 0.04 * std::sin(7 * theta) * std::sin(5 * phi));
      MeshVertex v;
      for (int k = 0; k < 3; ++k) {
        v.position[k] = static_cast<float>(r * n[k]);
        v.normal[k] = static_cast<float>(n[k]);
      }
      v.color[0] = 0.9f;
      v.color[1] = 0.6f;
      v.color[2] = 0.2f;
      vertices.push_back(v);
    }
  }
  for (int s = 0; s < kStacks; ++s) {
    for (int i = 0; i < kSegments; ++i) {
      const std::uint32_t a = static_cast<std::uint32_t>(s * (kSegments + 1) + i), b = a + 1, c = a + kSegments + 1,
                          d = c + 1;
      // Counter-clockwise seen from outside (normal = n): a, b, d / a, d, c with theta growing towards +z.
      if (s != kStacks - 1) {
        triangles.push_back({{a, d, c}});
      }
      if (s != 0) {
        triangles.push_back({{a, b, d}});
      }
    }
  }
  MeshSetBuilder builder;
  builder.add_mesh(Mesh{}, vertices, triangles);
  scene.meshes = builder.build();
  for (int f = 0; f < frames; ++f) {
    scene.T_cam_body.push_back({Pose3::from_axis_angle({0.2, 1, 0.1}, 0.02 * f, {0, 0, 1.0})});
  }
}

double cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void draw_overlays(ImageView<Rgb8> frame, const RenderCamera& camera, const Scene& scene, int f) {
  const std::vector<Pose3>& poses = scene.T_cam_body[static_cast<std::size_t>(f)];
  draw_axes(frame, camera, poses.front(), 0.1, 2.0f, "base");
  draw_axes(frame, camera, poses.back(), 0.06, 2.0f, "tool");
  ArrowStyle velocity;
  velocity.name = "v";
  velocity.unit = "m/s";
  velocity.metres_per_unit = 0.3;
  draw_arrow(frame, camera, poses.back().t, poses.back().R.col(0) * 0.4, velocity);
  ArrowStyle force;
  force.color = {255, 80, 80};
  force.name = "F";
  force.unit = "N";
  force.metres_per_unit = 0.01;
  draw_arrow(frame, camera, poses.back().t, {0, 6.0, 2.0}, force);
  char text[64];
  for (int j = 0; j < 6; ++j) {
    std::snprintf(text, sizeof text, "q%d", j + 1);
    draw_bar(frame, 8, 380 + 14 * j, 120, 9, std::sin(0.05 * f + j), -3.14, 3.14, text);
  }
  std::snprintf(text, sizeof text, "frame %d  status OK", f);
  draw_text(frame, 8, 8, text);
}

// One frame's wall and CPU time, the fastest of `repeat` draws; ok = false when a draw failed.
struct FrameTime {
  double wall_ms = 1e300;
  double cpu_ms = 1e300;
  bool ok = true;
};
template <typename Draw>
FrameTime fastest_of(int repeat, const Draw& draw) {
  FrameTime best;
  for (int r = 0; r < repeat && best.ok; ++r) {
    const double c0 = cpu_ms();
    const auto t0 = std::chrono::steady_clock::now();
    best.ok = draw();
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = cpu_ms();
    best.wall_ms = std::min(best.wall_ms, std::chrono::duration<double, std::milli>(t1 - t0).count());
    best.cpu_ms = std::min(best.cpu_ms, c1 - c0);
  }
  return best;
}

// Ours: the camera background copied into the frame, then begin_frame + draw_meshes (+ overlays), in place.
class OursBackend {
 public:
  OursBackend() : target_(kWidth, kHeight), background_(kWidth * kHeight), pixels_(kWidth * kHeight) {
    for (int i = 0; i < kWidth * kHeight; ++i) {
      background_[static_cast<std::size_t>(i)] = {static_cast<std::uint8_t>(i % 251), 90, 120};
    }
  }
  // Draws `view` of the scene; counts its heap allocations into allocations().
  bool draw(const Scene& scene, int view, RenderStats* stats = nullptr) {
    heap_guard::Scope guard;
    const std::vector<Pose3>& poses = scene.T_cam_body[static_cast<std::size_t>(view)];
    const ImageView<Rgb8> frame(pixels_.data(), kWidth, kHeight);
    std::memcpy(pixels_.data(), background_.data(), pixels_.size() * sizeof(Rgb8));
    const bool ok = target_.begin_frame(kWidth, kHeight, camera_.far_m).is_ok() &&
                    draw_meshes(scene.meshes, poses, camera_, DrawOptions{}, target_, frame, stats).is_ok();
    if (ok && scene.overlays) draw_overlays(frame, camera_, scene, view);
    allocations_ += guard.allocations();
    return ok;
  }
  [[nodiscard]] std::uint64_t allocations() const { return allocations_; }

 private:
  RenderCamera camera_ = make_render_camera(CameraIntrinsics{}, 0.05, 20.0).value();
  RasterTarget target_;
  std::vector<Rgb8> background_, pixels_;
  std::uint64_t allocations_ = 0;
};

// Mesa through OSMesa: GL 1.x client vertex arrays, fixed-function Lambert; glClear + draws + glFinish.
class MesaBackend {
 public:
  bool open() {
    context_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    if (context_ == nullptr) {
      std::fprintf(stderr, "OSMesaCreateContextExt failed\n");
      return false;
    }
    buffer_.resize(kWidth * kHeight * 4);
    if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, kWidth, kHeight)) {
      std::fprintf(stderr, "OSMesaMakeCurrent failed\n");
      return false;
    }
    const CameraIntrinsics c;
    const double n = 0.05, far = 20.0;
    // OpenCV intrinsics -> GL projection (eye = camera with y and z flipped, window y up); column-major.
    const double P[16] = {2 * c.fx / kWidth,
                          0,
                          0,
                          0,
                          0,
                          2 * c.fy / kHeight,
                          0,
                          0,
                          1 - 2 * (c.cx + 0.5) / kWidth,
                          2 * (c.cy + 0.5) / kHeight - 1,
                          -(far + n) / (far - n),
                          -1,
                          0,
                          0,
                          -2 * far * n / (far - n),
                          0};
    glViewport(0, 0, kWidth, kHeight);
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixd(P);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    const DirectionalLight light;
    const GLfloat direction[4] = {light.towards_light_cam.x(), -light.towards_light_cam.y(),
                                  -light.towards_light_cam.z(), 0.0f};
    const GLfloat diffuse[4] = {light.diffuse, light.diffuse, light.diffuse, 1};
    const GLfloat ambient[4] = {light.ambient, light.ambient, light.ambient, 1};
    const GLfloat zero[4] = {0, 0, 0, 1};
    glLightfv(GL_LIGHT0, GL_POSITION, direction);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, diffuse);
    glLightfv(GL_LIGHT0, GL_AMBIENT, zero);
    glLightfv(GL_LIGHT0, GL_SPECULAR, zero);
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glEnable(GL_COLOR_MATERIAL);
    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    glShadeModel(GL_SMOOTH);
    glEnable(GL_DEPTH_TEST);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glClearColor(0.3f, 0.35f, 0.45f, 1);
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_NORMAL_ARRAY);
    glEnableClientState(GL_COLOR_ARRAY);
    return true;
  }
  ~MesaBackend() {
    if (context_ != nullptr) OSMesaDestroyContext(context_);
  }
  MesaBackend() = default;
  MesaBackend(const MesaBackend&) = delete;
  MesaBackend& operator=(const MesaBackend&) = delete;

  // Points the vertex arrays at the scene's meshes, once per scene, before its frames are timed.
  void use(const Scene& scene) {
    const MeshVertex* vertices = scene.meshes.vertices().data();
    glVertexPointer(3, GL_FLOAT, sizeof(MeshVertex), vertices->position);
    glNormalPointer(GL_FLOAT, sizeof(MeshVertex), vertices->normal);
    glColorPointer(3, GL_FLOAT, sizeof(MeshVertex), vertices->color);
  }
  // Draws `view` of the scene last given to use().
  bool draw(const Scene& scene, int view) {
    const GLuint* indices = &scene.meshes.triangles().data()->v[0];
    const std::vector<Pose3>& poses = scene.T_cam_body[static_cast<std::size_t>(view)];
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    for (const Mesh& mesh : scene.meshes.meshes()) {
      const Pose3& T = poses[mesh.body];
      // Eye = diag(1, -1, -1) * camera; column-major.
      double M[16];
      for (int col = 0; col < 3; ++col) {
        M[col * 4 + 0] = T.R(0, col);
        M[col * 4 + 1] = -T.R(1, col);
        M[col * 4 + 2] = -T.R(2, col);
        M[col * 4 + 3] = 0;
      }
      M[12] = T.t.x();
      M[13] = -T.t.y();
      M[14] = -T.t.z();
      M[15] = 1;
      glLoadMatrixd(M);
      if (mesh.solid) {
        glEnable(GL_CULL_FACE);
      } else {
        glDisable(GL_CULL_FACE);
      }
      glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(mesh.triangle_count * 3), GL_UNSIGNED_INT,
                     indices + std::size_t{mesh.first_triangle} * 3);
    }
    glFinish();
    return true;
  }

 private:
  OSMesaContext context_ = nullptr;
  std::vector<std::uint8_t> buffer_;
};

struct Timing {
  std::vector<double> ms, cpu;
  [[nodiscard]] double median_ms() const { return median(ms); }
  [[nodiscard]] double max_ms() const { return *std::max_element(ms.begin(), ms.end()); }
  [[nodiscard]] double cpu_median_ms() const { return median(cpu); }
  [[nodiscard]] double cpu_max_ms() const { return *std::max_element(cpu.begin(), cpu.end()); }
};
using DrawView = std::function<bool(int view)>;

// Times `frames` frames after 30 warm-up frames: the animation (frame f in view f) or held (the first view every
// frame). With several backends, every frame is drawn by each in turn, so they all meet the same moments of the
// host, whose speed drifts by tens of per cent over seconds: their ratio is then read under the same conditions.
bool time_frames(int frames, bool held, int repeat, const std::vector<DrawView>& draws, std::vector<Timing>& out) {
  out.assign(draws.size(), Timing{});
  for (int f = -30; f < frames; ++f) {
    const int view = held ? 0 : std::max(f, 0);
    for (std::size_t b = 0; b < draws.size(); ++b) {
      const FrameTime time = fastest_of(repeat, [&] { return draws[b](view); });
      if (!time.ok) {
        std::fprintf(stderr, "draw failed\n");
        return false;
      }
      if (f >= 0) {
        out[b].ms.push_back(time.wall_ms);
        out[b].cpu.push_back(time.cpu_ms);
      }
    }
  }
  return true;
}

// The frames' own work over the animation, whatever the timing: triangles rasterized plus pixels written, max over
// median.
double work_spread(OursBackend& ours, const Scene& scene) {
  std::vector<double> work;
  for (std::size_t view = 0; view < scene.T_cam_body.size(); ++view) {
    RenderStats stats;
    ours.draw(scene, static_cast<int>(view), &stats);
    work.push_back(static_cast<double>(stats.triangles_drawn) + static_cast<double>(stats.pixels_written));
  }
  return *std::max_element(work.begin(), work.end()) / median(work);
}

// The host's own steadiness, as a yardstick for the scenes' max over median: the same fixed integer work every
// frame (eight independent multiply-xorshift chains, 30,000 steps each: about as long as a robot scene's frame, and
// like a rasterizer bound by how many instructions the core starts per cycle, not by one chain's latency), timed
// like a frame, with the same frame count and repeat. Whatever its max over median is, no frame of that length can
// do better in this run. Prints: reference fixed_work 0 median_ms max_ms cpu_median_ms cpu_max_ms.
void run_reference(int frames, int repeat) {
  std::uint64_t checksum = 0;
  const DrawView fixed_work = [&](int view) {
    std::uint64_t x[8];
    for (int k = 0; k < 8; ++k) x[k] = static_cast<std::uint64_t>(view + 40) * 8 + static_cast<std::uint64_t>(k);
    for (int step = 0; step < 30000; ++step) {
      for (std::uint64_t& v : x) {
        v = v * 6364136223846793005ULL + 1442695040888963407ULL;
        v ^= v >> 29;
      }
    }
    for (const std::uint64_t v : x) checksum += v;
    return true;
  };
  std::vector<Timing> t;
  time_frames(frames, false, repeat, {fixed_work}, t);
  std::printf("reference fixed_work 0 %.3f %.3f %.3f %.3f (checksum %llu)\n", t[0].median_ms(), t[0].max_ms(),
              t[0].cpu_median_ms(), t[0].cpu_max_ms(), static_cast<unsigned long long>(checksum % 1000));
}

void print_line(const char* backend, const Scene& scene, const Timing& animated, const Timing& held, const char* tail) {
  std::printf("%s %s %zu %.3f %.3f %.3f %.3f %s %.3f %.3f\n", backend, scene.name.c_str(),
              scene.meshes.triangles().size(), animated.median_ms(), animated.max_ms(), animated.cpu_median_ms(),
              animated.cpu_max_ms(), tail, held.median_ms(), held.max_ms());
}

// backend "arkin": ours alone, then the reference; "osmesa": Mesa alone; "both": ours and Mesa frame by frame in
// one process, and their ratio.
int run(const std::string& backend, const std::vector<Scene>& scenes, int repeat, bool with_reference) {
  const bool with_ours = backend != "osmesa", with_mesa = backend != "arkin";
  OursBackend ours;
  MesaBackend mesa;
  if (with_mesa && !mesa.open()) return 1;
  for (const Scene& scene : scenes) {
    if (with_mesa && scene.overlays) continue;  // overlays are ours only
    const int frames = static_cast<int>(scene.T_cam_body.size());
    std::vector<DrawView> draws;
    if (with_ours) draws.emplace_back([&](int view) { return ours.draw(scene, view); });
    if (with_mesa) {
      mesa.use(scene);
      draws.emplace_back([&](int view) { return mesa.draw(scene, view); });
    }
    const std::uint64_t allocations_before = with_ours ? ours.allocations() : 0;
    std::vector<Timing> animated, held;
    if (!time_frames(frames, false, repeat, draws, animated) || !time_frames(frames, true, repeat, draws, held)) {
      return 1;
    }
    if (with_ours) {
      char tail[32];
      std::snprintf(tail, sizeof tail, "%.2f",
                    static_cast<double>(ours.allocations() - allocations_before) / (2.0 * (frames + 30) * repeat));
      print_line("arkin", scene, animated[0], held[0], tail);
      std::printf("  work_max_over_median %.2f\n", work_spread(ours, scene));
    }
    if (with_mesa) print_line("osmesa", scene, animated.back(), held.back(), "-");
    if (with_ours && with_mesa) {
      std::printf("  speedup %s %.2f held %.2f\n", scene.name.c_str(),
                  animated[1].median_ms() / animated[0].median_ms(), held[1].median_ms() / held[0].median_ms());
    }
  }
  if (with_ours && !with_mesa && with_reference)
    run_reference(static_cast<int>(scenes.front().T_cam_body.size()), repeat);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: render_bench <arkin|osmesa|both> [--frames N] [--scene NAME|all] [--repeat R]\n");
    return 2;
  }
  const std::string backend = argv[1];
  int frames = 300;
  int repeat = 1;
  std::string which = "all";
  for (int i = 2; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--frames") == 0) {
      frames = std::max(1, std::atoi(argv[i + 1]));
    } else if (std::strcmp(argv[i], "--scene") == 0) {
      which = argv[i + 1];
    } else if (std::strcmp(argv[i], "--repeat") == 0) {
      repeat = std::max(1, std::atoi(argv[i + 1]));
    }
  }
  const std::string models = std::string(ARKIN_SOURCE_DIR) + "/models/";
  std::vector<Scene> scenes;
  auto wanted = [&](const char* name) { return which == "all" || which == name; };
  const Pose3 T_cam_seed = camera_looking_at({0.55, -0.55, 0.45}, {0, 0, 0.22}, {0, 0, 1});
  const Pose3 T_cam_ur5 = camera_looking_at({1.1, -1.1, 0.8}, {0, 0, 0.35}, {0, 0, 1});
  for (const char* name : {"seed_arm", "seed_arm_overlays"}) {
    if (wanted(name)) {
      Scene s;
      s.name = name;
      s.overlays = std::strcmp(name, "seed_arm_overlays") == 0;
      if (backend == "osmesa" && s.overlays) {
        continue;  // overlays are ours only
      }
      if (!robot_scene(models + "seed_arm.toml", false, T_cam_seed, frames, s)) {
        return 1;
      }
      scenes.push_back(std::move(s));
    }
  }
  if (wanted("ur5")) {
    Scene s;
    s.name = "ur5";
    if (!robot_scene(models + "ur5.toml", true, T_cam_ur5, frames, s)) {
      return 1;
    }
    scenes.push_back(std::move(s));
  }
  if (wanted("dense")) {
    Scene s;
    s.name = "dense";
    dense_scene(frames, s);
    scenes.push_back(std::move(s));
  }
  if (backend == "arkin" || backend == "osmesa" || backend == "both") {
    return run(backend, scenes, repeat, which == "all");
  }
  std::fprintf(stderr, "unknown backend '%s'\n", backend.c_str());
  return 2;
}
