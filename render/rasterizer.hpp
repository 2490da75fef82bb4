// The triangle rasterizer: draws a MeshSet posed in the camera frame straight into an RGB frame, in place.
//
// Per frame, per mesh: bounding-box rejection against the clip window; vertices transformed to the camera
// frame (metres), lit (Lambert: one directional light + ambient) and projected with distortion; back
// faces culled in the camera frame when the mesh is `solid`; triangles crossing the near plane or the
// guard band clipped in the camera frame (homogeneous clipping: z is w); then edge functions in fixed
// point with 8 sub-pixel bits and the top-left fill rule (watertight: every pixel centre of a closed
// tessellation is filled exactly once), a 1/z depth buffer, flat or Gouraud colour, and alpha blending.
//
// Line segments and points (VRML IndexedLineSet, PointSet) follow the opaque triangles: 1 px, unlit, depth-tested.
// Translucent meshes (Material.transparency, DrawOptions::alpha, BodyStyle::alpha) are drawn after the
// opaque ones, in the order DrawOptions::translucent chooses (TranslucentOrder below).
// No heap, no exceptions; work is bounded by the triangle count and the frame size.
#pragma once

#include <cstdint>
#include <span>

#include "base/image_view.hpp"
#include "base/pose.hpp"
#include "base/status.hpp"
#include "render/mesh_set.hpp"
#include "render/raster_target.hpp"
#include "render/render_camera.hpp"

namespace arkin::render {

enum class Shading : std::uint8_t { kFlat, kGouraud };

struct DirectionalLight {
  // Unit vector from the surface towards the light, camera frame (default: above-left, behind the camera).
  Eigen::Vector3f towards_light_cam = Eigen::Vector3f(-0.3f, -0.6f, -0.74f).normalized();
  float diffuse = 0.75f;
  float ambient = 0.3f;
};

// Per-body appearance override (index = Mesh::body).
struct BodyStyle {
  bool override_color = false;
  Rgb8 color{200, 200, 200};
  float alpha = 1.0f;  // multiplies the opacity
  bool visible = true;
};

// How translucent meshes blend where they overlap.
enum class TranslucentOrder : std::uint8_t {
  kFrontmostOnly,  // a depth pre-pass, then each pixel blends once, with the nearest surface: exact, two passes
  kNearestFirst,   // one pass, meshes nearest first, each blend writes depth: the same picture as kFrontmostOnly
                   // for culled convex meshes that do not interpenetrate (a robot's links), at half the work
  kEveryLayer,     // one pass, every surface in front of the opaque scene blends
};

struct DrawOptions {
  Shading shading = Shading::kGouraud;
  DirectionalLight light;
  float alpha = 1.0f;  // multiplies every mesh's opacity: < 1 draws a translucent "ghost"
  TranslucentOrder translucent = TranslucentOrder::kFrontmostOnly;
  bool cull_back_faces = true;  // only for meshes marked solid
  bool wireframe = false;       // edges only (anti-aliased lines), no fill
  Rgb8 wireframe_color{40, 255, 40};
  std::span<const BodyStyle> body_styles;  // empty: materials as loaded
};

struct RenderStats {
  std::uint32_t meshes_rejected = 0;    // whole mesh outside the clip window
  std::uint32_t triangles_in = 0;       // triangles of the meshes not rejected
  std::uint32_t triangles_culled = 0;   // back faces
  std::uint32_t triangles_clipped = 0;  // crossing the near plane or the guard band
  std::uint32_t triangles_drawn = 0;    // reached the rasterizer (after clipping, per piece)
  std::uint64_t pixels_written = 0;     // colour writes (blends count once each)
  std::uint32_t lines_drawn = 0;        // line segments (IndexedLineSet) reaching the frame
  std::uint32_t points_drawn = 0;       // points (PointSet) written
};

// Draws every instance of `meshes` with pose T_cam_body[instance.body], then its line segments and points
// (1 px, unlit, depth-tested against the triangles drawn so far, not written to the depth buffer; a line's
// pixels are at most the frame's width + height + 1). The caller starts the frame with
// target.begin_frame(frame.width(), frame.height(), camera.far_m) and may draw several mesh sets into it.
// Errors: kInvalidArgument (frame size differs from the camera or the target's frame, too few poses),
// kCapacityExceeded (more vertices than the target holds). `stats` may be null.
Status draw_meshes(const MeshSet& meshes, std::span<const Pose3> T_cam_body, const RenderCamera& camera,
                   const DrawOptions& options, RasterTarget& target, ImageView<Rgb8> frame,
                   RenderStats* stats = nullptr) noexcept;

// One screen-space triangle (pixel coordinates, 1/z, colour 0..255), for tests of the fill rule.
struct RasterVertex {
  float px = 0, py = 0;
  float inv_z = 1;
  float color[3] = {255, 255, 255};
};
enum class RasterMode : std::uint8_t {
  kOpaque,      // depth test, depth write, colour write
  kDepthOnly,   // depth test, depth write
  kBlendEqual,  // blend where depth equals the stored value (after kDepthOnly)
  kBlendTest,   // depth test without write, blend
  kBlendWrite,  // depth test, depth write, blend
};
// Rasterizes one triangle of either winding; returns the number of pixels whose colour was written.
std::uint64_t rasterize_triangle(const RasterVertex& a, const RasterVertex& b, const RasterVertex& c, RasterMode mode,
                                 float opacity, RasterTarget& target, ImageView<Rgb8> frame) noexcept;

}  // namespace arkin::render
