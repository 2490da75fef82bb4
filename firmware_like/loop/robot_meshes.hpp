// The robot's visual geometry as one MeshSet: each body's visuals (kinematics/visual_geometry.hpp: mesh
// files, boxes, cylinders, spheres, scaled and coloured) or its single VRML97/STL `visual_file`, placed in
// the body frame and tagged with the body index, so the renderer draws body b at T_cam_body[b]. A model
// with no visual geometry at all (UR5, PUMA 560, Panda as shipped) is drawn as its link proxies: the
// capsules of the interference check (kinematics/link_proxies.hpp), tessellated here. Start-up only
// (reads files, allocates).
//
// The core reads VRML97 (.wrl, .vrml) and STL itself; other formats (COLLADA .dae, Wavefront .obj) go to
// the caller's `other_formats` loader — the host program passes the assimp one (render/mesh_import.hpp).
#pragma once

#include <string>
#include <vector>

#include "kinematics/link_proxies.hpp"
#include "kinematics/robot_model.hpp"
#include "render/mesh_set.hpp"
#include "render/vrml_loader.hpp"

namespace arkin::robot_meshes {

// Loads a mesh file in its own frame, in metres as the file says (a COLLADA file's <unit>, its up axis), all on
// `body`. Errors name the file.
using MeshFileLoader = render::LoadReport (*)(const std::string& path, render::MeshSetBuilder& builder,
                                              std::uint16_t body);

struct LoadOptions {
  MeshFileLoader other_formats = nullptr;  // null: only VRML97 and STL
  double proxy_radius_m = 0.04;            // drawn radius of link proxies whose collision radius is 0 (bare segments)
};

struct LoadResult {
  bool ok = false;
  std::string error;                  // "file:line:column: problem" of the first file that failed, with the body
  std::vector<std::string> warnings;  // skipped VRML node types, per file
  bool drawn_as_proxies = false;      // the model had no visual geometry: its link capsules were drawn
  // Body-frame bounds of each body's <collision> meshes (VisualGeometry::collision_only: loaded, not drawn), else
  // of its drawn geometry (indexed by body; empty for proxies), for fitting the interference capsules of bodies
  // that give no collision radius (kinematics::LinkProxyOptions::body_bounds).
  std::vector<kinematics::BodyBounds> body_bounds;
};

// Appends every body's visual geometry to `builder`; bodies without any are skipped, unless no body has any.
LoadResult load(const kinematics::RobotModel& model, render::MeshSetBuilder& builder, const LoadOptions& options = {});

// The link proxies of `model` as capsules (a cylinder and two spheres each), each on the body in whose frame
// both its ends stay fixed. Returns false and sets `error` when the builder's capacity is exceeded.
bool add_link_proxy_meshes(const kinematics::RobotModel& model, render::MeshSetBuilder& builder,
                           double default_radius_m, std::string& error);

}  // namespace arkin::robot_meshes
