#include "kinematics/model_toml_writer.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

namespace arkin::kinematics {

namespace {

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  // TOML floats need a '.' or an exponent ("1" would read as an integer, which loaders accept, but keep types).
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string vec(const Eigen::Vector3d& v) {
  return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]";
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string origin(const Pose3& T) {
  return "xyz = " + vec(T.t) + ", rpy = " + vec(rpy_of(T.R));
}

std::string relative_file(const std::string& file, const std::string& out_folder) {
  if (file.empty() || out_folder.empty()) return file;
  std::error_code ec;
  const std::filesystem::path rel =
      std::filesystem::relative(std::filesystem::absolute(file, ec), std::filesystem::absolute(out_folder, ec), ec);
  return ec || rel.empty() ? file : rel.string();
}

std::string visual_entry(const VisualGeometry& g, const std::string& out_folder) {
  std::string s = "{ ";
  switch (g.shape) {
    case VisualShape::kMesh: s += "file = " + quoted(relative_file(g.file, out_folder)); break;
    case VisualShape::kBox: s += "box = " + vec(g.size); break;
    case VisualShape::kCylinder: s += "cylinder = [" + num(g.size.x()) + ", " + num(g.size.y()) + "]"; break;
    case VisualShape::kSphere: s += "sphere = " + num(g.size.x()); break;
  }
  s += ", " + origin(g.T_body_visual);
  if (g.scale != Eigen::Vector3d::Ones()) s += ", scale = " + vec(g.scale);
  if (g.collision_only) s += ", collision = true";
  if (g.has_color) {
    s += ", color = " + vec(Eigen::Vector3d(g.color[0], g.color[1], g.color[2]));
  }
  return s + " }";
}

std::string limits_entry(const DofLimits& l) {
  std::string s = "{ lower = " + num(l.lower) + ", upper = " + num(l.upper);
  const DofLimits none;  // 1e9: "not given" in every loader
  if (l.velocity != none.velocity) s += ", velocity = " + num(l.velocity);
  if (l.acceleration != none.acceleration) s += ", acceleration = " + num(l.acceleration);
  if (l.effort != none.effort) s += ", effort = " + num(l.effort);
  return s + " }";
}

const char* type_word(JointType t) {
  switch (t) {
    case JointType::kRevolute: return "revolute";
    case JointType::kPrismatic: return "prismatic";
    case JointType::kSpherical: return "spherical";
    case JointType::kFixed: return "fixed";
  }
  return "fixed";
}

}  // namespace

Eigen::Vector3d rpy_of(const Eigen::Matrix3d& R) {
  // R = Rz(y) Ry(p) Rx(r): R(2,0) = -sin p, R(2,1) = cos p sin r, R(2,2) = cos p cos r, R(1,0) = sin y cos p.
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  if (std::hypot(R(0, 0), R(1, 0)) < 1e-12) {  // gimbal lock: only roll -+ yaw is defined; put it in roll
    const double roll = std::atan2(pitch > 0 ? R(0, 1) : -R(0, 1), R(1, 1));
    return {roll, pitch, 0.0};
  }
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

std::string model_toml_text(const ModelDescription& d, const std::string& out_folder) {
  std::ostringstream out;
  out << "# Robot model (docs/KINEMATICS.md), written from " << d.source << " by `arkin model convert`.\n\n";
  out << "[robot]\n";
  out << "name = " << quoted(d.name) << "\n";
  out << "gravity = " << vec(d.gravity) << "\n";
  for (const BodyDescription& b : d.bodies) {
    out << "\n[[body]]\n";
    out << "name = " << quoted(b.name) << "\n";
    out << "mass = " << num(b.inertia.mass) << "\n";
    out << "com = " << vec(b.inertia.com) << "\n";
    const Eigen::Matrix3d& I = b.inertia.inertia;
    out << "inertia = [" << num(I(0, 0)) << ", " << num(I(1, 1)) << ", " << num(I(2, 2)) << ", " << num(I(0, 1)) << ", "
        << num(I(0, 2)) << ", " << num(I(1, 2)) << "]\n";
    if (b.collision_radius >= 0.0) out << "collision_radius = " << num(b.collision_radius) << "\n";
    if (!b.visuals.empty()) {
      out << "visuals = [\n";
      for (const VisualGeometry& g : b.visuals) out << "  " << visual_entry(g, out_folder) << ",\n";
      out << "]\n";
    } else if (!b.visual_file.empty()) {
      out << "visual = { file = " << quoted(relative_file(b.visual_file, out_folder)) << ", " << origin(b.T_body_visual)
          << " }\n";
    }
  }
  for (const JointDescription& j : d.joints) {
    out << "\n[[joint]]\n";
    out << "name = " << quoted(j.name) << "\n";
    out << "type = \"" << type_word(j.type) << "\"\n";
    out << "parent = " << quoted(j.parent) << "\n";
    out << "child = " << quoted(j.child) << "\n";
    // A DH joint's tip frame has no place in xyz/rpy/axis; the loaders that produce descriptions here (URDF)
    // never make one, and a TOML model with dh keys needs no conversion.
    out << "xyz = " << vec(j.T_parent_joint.t) << "\n";
    out << "rpy = " << vec(rpy_of(j.T_parent_joint.R)) << "\n";
    if (j.type == JointType::kRevolute || j.type == JointType::kPrismatic) out << "axis = " << vec(j.axis) << "\n";
    if (j.type == JointType::kSpherical) out << "euler = " << quoted(j.euler_sequence) << "\n";
    if (j.limits.size() == 1) out << "limits = " << limits_entry(j.limits[0]) << "\n";
    if (dof_count(j.type) > 0 && j.damping > 0.0) out << "damping = " << num(j.damping) << "\n";
    if (dof_count(j.type) > 0 && j.armature > 0.0) out << "armature = " << num(j.armature) << "\n";
  }
  if (!d.tool_body.empty()) {  // without one the loader takes the deepest body, as the source did
    out << "\n[tool]\n";
    out << "body = " << quoted(d.tool_body) << "\n";
    out << "xyz = " << vec(d.T_body_tool.t) << "\n";
    out << "rpy = " << vec(rpy_of(d.T_body_tool.R)) << "\n";
    if (d.tool_collision_radius >= 0.0) out << "collision_radius = " << num(d.tool_collision_radius) << "\n";
  }
  return out.str();
}

}  // namespace arkin::kinematics
