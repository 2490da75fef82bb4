#include "firmware_like/loop/robot_meshes.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/kin_data.hpp"
#include "render/primitives.hpp"
#include "render/stl_loader.hpp"

namespace arkin::robot_meshes {

namespace {

using kinematics::VisualGeometry;
using kinematics::VisualShape;

std::string lower_extension(const std::string& path) {
  const std::size_t dot = path.find_last_of('.');
  const std::size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// Copies `source`'s meshes and instances into `builder` on `body`: each vertex p goes to T (S p), each normal n
// to T.R (S^-1 n) normalised (the inverse transpose of the scale); a mirroring scale flips the winding so that
// front faces stay counter-clockwise. An instance p -> A p + a becomes T S A S^-1 T^-1 on the copied mesh.
// `color` (when given) replaces the file's colours.
bool append_transformed(const render::MeshSet& source, std::uint16_t body, const Pose3& T, const Eigen::Vector3d& S,
                        const float* color, render::MeshSetBuilder& builder, kinematics::BodyBounds& bounds) {
  std::vector<render::MeshVertex> vertices;
  std::vector<render::MeshTriangle> triangles;
  std::vector<std::uint32_t> copied(source.meshes().size(), render::MeshSetBuilder::kNotInstanceable);
  const Eigen::Matrix3d RS = T.R * S.asDiagonal();
  // LOD records first (the copies refer to them), their indices after the builder's own.
  const std::size_t lod_base = builder.lod_count();
  auto lod_of = [&](std::uint16_t lod) {
    return lod == render::kNoLod ? lod : static_cast<std::uint16_t>(lod + lod_base);
  };
  for (render::MeshLod lod : source.lods()) {
    const Eigen::Vector3d c = RS * Eigen::Vector3d(lod.center[0], lod.center[1], lod.center[2]) + T.t;
    for (int a = 0; a < 3; ++a) lod.center[a] = static_cast<float>(c[a]);
    lod.scale *= static_cast<float>(std::cbrt(std::abs(RS.determinant())));
    lod.body = body;
    lod.parent = lod_of(lod.parent);
    if (!builder.add_lod(lod)) return false;
  }
  // Appends source mesh m through p -> L p + l (normals through the inverse transpose of L).
  auto append = [&](std::size_t m, const Eigen::Matrix3d& L, const Eigen::Vector3d& l, const float* tint,
                    const render::MeshInstance& lod) {
    const render::Mesh& mesh = source.meshes()[m];
    const Eigen::Matrix3d N = L.inverse().transpose();
    vertices.assign(source.vertices().begin() + mesh.first_vertex,
                    source.vertices().begin() + mesh.first_vertex + mesh.vertex_count);
    for (render::MeshVertex& v : vertices) {
      const Eigen::Vector3d p = L * Eigen::Vector3d(v.position[0], v.position[1], v.position[2]) + l;
      Eigen::Vector3d n = N * Eigen::Vector3d(v.normal[0], v.normal[1], v.normal[2]);
      n = n.norm() > 0.0 ? n.normalized() : Eigen::Vector3d::UnitZ();
      for (int a = 0; a < 3; ++a) {
        v.position[a] = static_cast<float>(p[a]);
        v.normal[a] = static_cast<float>(n[a]);
        if (tint != nullptr) v.color[a] = tint[a];
      }
      bounds.add(p);
    }
    triangles.assign(source.triangles().begin() + mesh.first_triangle,
                     source.triangles().begin() + mesh.first_triangle + mesh.triangle_count);
    const bool flip = L.determinant() < 0.0;
    for (render::MeshTriangle& t : triangles) {
      for (std::uint32_t& i : t.v) i -= mesh.first_vertex;
      if (flip) std::swap(t.v[1], t.v[2]);
    }
    render::Mesh description = mesh;
    description.body = body;
    return builder.add_mesh(description, vertices, triangles, lod_of(lod.lod), lod.lod_level);
  };
  for (const render::MeshInstance& first : source.instances()) {  // each mesh's first instance is the identity
    if (!first.identity) continue;
    if (!append(first.mesh, RS, T.t, color, first)) return false;
    copied[first.mesh] = builder.last_mesh();
  }
  for (const render::MeshInstance& inst : source.instances()) {
    if (inst.identity) continue;  // each mesh's first instance came with its copy
    const Eigen::Matrix3d A = Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(inst.linear).cast<double>();
    const Eigen::Vector3d a(inst.translation[0], inst.translation[1], inst.translation[2]);
    const float* tint = color != nullptr ? color : (inst.override_color ? inst.color : nullptr);
    if (copied[inst.mesh] == render::MeshSetBuilder::kNotInstanceable) {
      // The copy joined another record: this instance is copied as geometry instead.
      if (!append(inst.mesh, RS * A, RS * a + T.t, tint, inst)) return false;
      continue;
    }
    render::MeshInstance out = inst;
    out.mesh = copied[inst.mesh];
    out.body = body;
    out.lod = lod_of(inst.lod);
    out.identity = false;
    const Eigen::Matrix3d L = RS * A * RS.inverse();
    const Eigen::Vector3d l = RS * a + T.t - L * T.t;
    out.rigid = (L.transpose() * L - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9;
    out.mirrored = L.determinant() < 0.0;
    out.override_color = tint != nullptr;
    for (int r = 0; r < 3; ++r) {
      if (tint != nullptr) out.color[r] = tint[r];
      out.translation[r] = static_cast<float>(l[r]);
      for (int c = 0; c < 3; ++c) out.linear[3 * r + c] = static_cast<float>(L(r, c));
    }
    const render::Mesh& mesh = source.meshes()[inst.mesh];
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d p(corner & 1 ? mesh.bounds_max[0] : mesh.bounds_min[0],
                              corner & 2 ? mesh.bounds_max[1] : mesh.bounds_min[1],
                              corner & 4 ? mesh.bounds_max[2] : mesh.bounds_min[2]);
      bounds.add(RS * (A * p + a) + T.t);
    }
    if (!builder.add_instance(out)) return false;
  }
  auto place = [&](const float* p, float* out) {
    const Eigen::Vector3d q = RS * Eigen::Vector3d(p[0], p[1], p[2]) + T.t;
    bounds.add(q);
    for (int a = 0; a < 3; ++a) out[a] = static_cast<float>(q[a]);
  };
  for (render::MeshLine line : source.lines()) {
    place(line.a, line.a);
    place(line.b, line.b);
    line.body = body;
    line.lod = lod_of(line.lod);
    if (color != nullptr) {
      std::copy(color, color + 3, line.color_a);
      std::copy(color, color + 3, line.color_b);
    }
    if (!builder.add_line(line)) return false;
  }
  for (render::MeshPoint point : source.points()) {
    place(point.p, point.p);
    point.body = body;
    point.lod = lod_of(point.lod);
    if (color != nullptr) std::copy(color, color + 3, point.color);
    if (!builder.add_point(point)) return false;
  }
  return true;
}

// Loads one file in its own frame into `out`, by extension.
render::LoadReport load_file(const std::string& path, render::MeshSetBuilder& out, const LoadOptions& options) {
  // "robot.wrl#JOINT": one joint's geometry of an OpenHRP/choreonoid VRML robot
  // (firmware_like/loop/robot_description.cpp).
  if (const std::size_t hash = path.rfind('#'); hash != std::string::npos) {
    const std::string file = path.substr(0, hash);
    const std::string file_ext = lower_extension(file);
    if (file_ext == "wrl" || file_ext == "vrml")
      return render::load_vrml_robot(file, &out, path.substr(hash + 1)).report;
  }
  const std::string ext = lower_extension(path);
  if (ext == "stl") return render::load_stl_file(path, out, render::StlOptions{});
  if (ext == "wrl" || ext == "vrml") return render::load_vrml_file(path, out, 0, Pose3::identity());
  if (options.other_formats != nullptr) return options.other_formats(path, out, 0);
  render::LoadReport r;
  r.error =
      path + ": ." + ext + " meshes are read through assimp, in the host build only (this build reads .wrl, .stl)";
  return r;
}

void tessellate_primitive(const VisualGeometry& g, render::TriangleSoup& soup) {
  switch (g.shape) {
    case VisualShape::kBox:
      render::tessellate_box(static_cast<float>(g.size.x()), static_cast<float>(g.size.y()),
                             static_cast<float>(g.size.z()), soup);
      break;
    case VisualShape::kCylinder:
      render::tessellate_cylinder(static_cast<float>(g.size.x()), static_cast<float>(g.size.y()), true, true, true, 24,
                                  soup);
      // VRML cylinders stand along y; URDF's along z: a quarter turn about x takes y to z.
      for (render::MeshVertex& v : soup.vertices) {
        const float y = v.position[1], z = v.position[2], ny = v.normal[1], nz = v.normal[2];
        v.position[1] = -z;
        v.position[2] = y;
        v.normal[1] = -nz;
        v.normal[2] = ny;
      }
      break;
    case VisualShape::kSphere: render::tessellate_sphere(static_cast<float>(g.size.x()), 24, 12, soup); break;
    case VisualShape::kMesh: break;
  }
}

render::MeshSet soup_set(const render::TriangleSoup& soup, const render::MeshCapacity& capacity, std::string& error) {
  render::MeshSetBuilder b(capacity);
  render::Mesh m;
  m.solid = true;
  if (!b.add_mesh(m, soup.vertices, soup.triangles)) error = b.error();
  return b.build();
}

// Appends one visual of `body` (a collision-only mesh to a scratch set, for its bounds); the error names the body.
bool add_visual(const VisualGeometry& g, std::uint16_t body, const std::string& body_name, const LoadOptions& options,
                render::MeshSetBuilder& drawn, LoadResult& result, kinematics::BodyBounds& collision_bounds) {
  render::MeshSetBuilder scratch(drawn.capacity());
  render::MeshSetBuilder& builder = g.collision_only ? scratch : drawn;
  kinematics::BodyBounds& bounds = g.collision_only ? collision_bounds : result.body_bounds[body];
  const std::string who = g.where.empty() ? "body \"" + body_name + "\"" : g.where;
  render::MeshSet source;
  if (g.shape == VisualShape::kMesh) {
    render::MeshSetBuilder file_builder(builder.capacity());
    const render::LoadReport report = load_file(g.file, file_builder, options);
    result.warnings.insert(result.warnings.end(), report.warnings.begin(), report.warnings.end());
    if (!report.ok) {
      result.error = who + ": visual: " + report.error;
      return false;
    }
    source = file_builder.build();
  } else {
    render::TriangleSoup soup;
    tessellate_primitive(g, soup);
    std::string error;
    source = soup_set(soup, builder.capacity(), error);
    if (!error.empty()) {
      result.error = who + ": visual: " + error;
      return false;
    }
  }
  const float* color = g.has_color ? g.color.data() : nullptr;
  if (!append_transformed(source, body, g.T_body_visual, g.scale, color, builder, bounds)) {
    result.error = who + ": " + builder.error();
    return false;
  }
  return true;
}

// Joint values inside the limits, away from zero, to tell which frame a proxy's ends are fixed in.
kinematics::JointVector probe_configuration(const kinematics::RobotModel& model, double fraction) {
  kinematics::JointVector q(model.dof);
  for (int i = 0; i < model.dof; ++i) {
    const kinematics::DofLimits& l = model.dof_limits[static_cast<std::size_t>(i)];
    q[i] = l.lower + fraction * (l.upper - l.lower) * (1.0 + 0.1 * (i % 3)) / 1.2;
  }
  return q;
}

// The capsule from a to b (body frame) as a cylinder and two end spheres.
void tessellate_capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, const float* color,
                        std::uint16_t body, render::MeshSetBuilder& builder, std::string& error) {
  const auto add = [&](render::TriangleSoup& soup, const Pose3& T) {
    for (render::MeshVertex& v : soup.vertices) {
      const Eigen::Vector3d p = T.R * Eigen::Vector3d(v.position[0], v.position[1], v.position[2]) + T.t;
      const Eigen::Vector3d n = T.R * Eigen::Vector3d(v.normal[0], v.normal[1], v.normal[2]);
      for (int k = 0; k < 3; ++k) {
        v.position[k] = static_cast<float>(p[k]);
        v.normal[k] = static_cast<float>(n[k]);
        v.color[k] = color[k];
      }
    }
    render::Mesh m;
    m.body = body;
    m.solid = true;
    if (error.empty() && !builder.add_mesh(m, soup.vertices, soup.triangles)) error = builder.error();
  };
  const auto r = static_cast<float>(radius);
  render::TriangleSoup sphere_a, sphere_b;
  render::tessellate_sphere(r, 16, 8, sphere_a);
  add(sphere_a, Pose3{Eigen::Matrix3d::Identity(), a});
  const double length = (b - a).norm();
  if (length < 1e-9) return;
  render::tessellate_sphere(r, 16, 8, sphere_b);
  add(sphere_b, Pose3{Eigen::Matrix3d::Identity(), b});
  render::TriangleSoup tube;
  render::tessellate_cylinder(r, static_cast<float>(length), false, true, false, 16, tube);
  // The tessellated cylinder stands along y, centred: turn y onto the segment's direction, centre it between a and b.
  const Eigen::Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitY(), (b - a) / length).toRotationMatrix();
  add(tube, Pose3{R, 0.5 * (a + b)});
}

}  // namespace

bool add_link_proxy_meshes(const kinematics::RobotModel& model, render::MeshSetBuilder& builder,
                           double default_radius_m, std::string& error) {
  const kinematics::LinkProxies proxies = kinematics::make_link_proxies(model);
  kinematics::KinData at_first, at_second;
  if (!kinematics::forward_kinematics(model, at_first, probe_configuration(model, 0.3)) ||
      !kinematics::forward_kinematics(model, at_second, probe_configuration(model, 0.7))) {
    error = model.source + ": forward kinematics failed while placing the link proxies";
    return false;
  }
  // Body whose frame holds a segment's child frame (the tool frame: the tool body).
  const auto body_of = [&](const kinematics::ProxyPoint& p) {
    return p.segment < 0 ? model.tool_body : model.segments[static_cast<std::size_t>(p.segment)].body;
  };
  const auto in_body = [&](const kinematics::KinData& data, int body, const kinematics::ProxyPoint& p) {
    const Pose3& T = data.T_world_child[static_cast<std::size_t>(model.bodies[static_cast<std::size_t>(body)].segment)];
    return Eigen::Vector3d(T.R.transpose() * (p.in_world(data) - T.t));
  };
  static constexpr float kColors[2][3] = {{0.72f, 0.74f, 0.78f}, {0.25f, 0.45f, 0.75f}};
  for (int i = 0; i < proxies.count; ++i) {
    const kinematics::LinkProxy& proxy = proxies.proxies[static_cast<std::size_t>(i)];
    const int owner = proxy.body >= 0 ? proxy.body : model.tool_body;
    // A capsule is rigid in the frame of its own body when the child's joint turns about an axis through the
    // child origin (URDF style), in the child's frame when it turns about one through the parent origin (DH).
    int frame = owner;
    for (const int candidate : {owner, body_of(proxy.b), body_of(proxy.a)}) {
      if (candidate < 0) continue;
      if ((in_body(at_first, candidate, proxy.a) - in_body(at_second, candidate, proxy.a)).norm() < 1e-9 &&
          (in_body(at_first, candidate, proxy.b) - in_body(at_second, candidate, proxy.b)).norm() < 1e-9) {
        frame = candidate;
        break;
      }
    }
    const double radius = proxy.radius > 0.0 ? proxy.radius : default_radius_m;
    tessellate_capsule(in_body(at_first, frame, proxy.a), in_body(at_first, frame, proxy.b), radius, kColors[i % 2],
                       static_cast<std::uint16_t>(frame), builder, error);
    if (!error.empty()) {
      error = model.source + ": link proxies: " + error;
      return false;
    }
  }
  return true;
}

LoadResult load(const kinematics::RobotModel& model, render::MeshSetBuilder& builder, const LoadOptions& options) {
  LoadResult result;
  result.body_bounds.resize(model.bodies.size());
  for (std::size_t b = 0; b < model.bodies.size(); ++b) {
    const kinematics::Body& body = model.bodies[b];
    const auto index = static_cast<std::uint16_t>(b);
    kinematics::BodyBounds collision_bounds;
    if (!body.visuals.empty()) {
      for (const VisualGeometry& g : body.visuals) {
        if (!add_visual(g, index, body.name, options, builder, result, collision_bounds)) return result;
      }
    } else if (!body.visual_file.empty()) {
      VisualGeometry g;
      g.file = body.visual_file;
      g.T_body_visual = body.T_body_visual;
      if (!add_visual(g, index, body.name, options, builder, result, collision_bounds)) return result;
    }
    if (!collision_bounds.empty) result.body_bounds[b] = collision_bounds;  // <collision> meshes before visuals
  }
  if (builder.mesh_count() == 0) {
    std::string error;
    if (!add_link_proxy_meshes(model, builder, options.proxy_radius_m, error)) {
      result.error = error;
      return result;
    }
    result.drawn_as_proxies = true;
  }
  result.ok = true;
  return result;
}

}  // namespace arkin::robot_meshes
