#include "kinematics/model_toml.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <optional>

#include "base/config/reader.hpp"

namespace arkin::kinematics {

namespace {

Eigen::Vector3d vec3_or(const config::Reader& r, std::string_view key, const Eigen::Vector3d& fallback) {
  if (!r.has(key)) return fallback;
  const std::vector<double> v = r.numbers(key, 3);
  if (v.size() != 3) return fallback;
  return {v[0], v[1], v[2]};
}

// URDF convention: roll about x, pitch about y, yaw about z, fixed axes: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rpy_matrix(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Pose3 origin_of(const config::Reader& r) {
  return {rpy_matrix(vec3_or(r, "rpy", Eigen::Vector3d::Zero())), vec3_or(r, "xyz", Eigen::Vector3d::Zero())};
}

DofLimits read_limits(const config::Reader& t, int index, bool revolute) {
  DofLimits l;
  auto get = [&](std::string_view key, double fallback) {
    if (!t.has(key)) return fallback;
    if (index < 0) return t.number(key);
    const std::vector<double> v = t.numbers(key, 3);
    return v.size() == 3 ? v[static_cast<std::size_t>(index)] : fallback;
  };
  const double big = 1e9;
  const double default_span = revolute ? 3.141592653589793 : 1.0;
  l.lower = get("lower", -default_span);
  l.upper = get("upper", default_span);
  l.velocity = get("velocity", big);
  l.acceleration = get("acceleration", big);
  l.effort = get("effort", big);
  return l;
}

// What a model gives every visual that does not say otherwise: [robot] scale and color.
struct VisualDefaults {
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  std::optional<std::array<float, 3>> color;
};

// `scale`: three positive numbers, per axis (file units to metres: [0.001, 0.001, 0.001] for millimetres), as
// URDF's <mesh scale>.
Eigen::Vector3d scale_or(const config::Reader& r, const Eigen::Vector3d& fallback) {
  if (!r.has("scale")) return fallback;
  const std::vector<double> v = r.numbers("scale", 3);
  if (v.size() != 3) return fallback;  // numbers() reported it
  if (v[0] > 0.0 && v[1] > 0.0 && v[2] > 0.0) return {v[0], v[1], v[2]};
  r.error("scale", "expected three positive numbers, e.g. [0.001, 0.001, 0.001] for a file in millimetres");
  return fallback;
}

std::optional<std::array<float, 3>> color_or(const config::Reader& r, std::optional<std::array<float, 3>> fallback) {
  if (!r.has("color")) return fallback;
  const std::vector<double> v = r.numbers("color", 0);
  if ((v.size() == 3 || v.size() == 4) && std::all_of(v.begin(), v.end(), [](double c) { return c >= 0 && c <= 1; })) {
    return std::array<float, 3>{static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
  }
  r.error("color", "expected [r, g, b] (or [r, g, b, a]) in 0..1");
  return fallback;
}

std::string resolve(const std::string& folder, const std::string& file) {
  return file.empty() || folder.empty() || std::filesystem::path(file).is_absolute()
             ? file
             : (std::filesystem::path(folder) / file).string();
}

// One entry of a body's `visuals` array: a mesh file or a primitive (docs/KINEMATICS.md).
VisualGeometry read_visual(const config::Reader& v, const std::string& folder, const VisualDefaults& defaults,
                           const std::string& where) {
  v.reject_unknown_keys({"file", "box", "cylinder", "sphere", "xyz", "rpy", "scale", "color", "collision"});
  VisualGeometry g;
  g.where = where;
  g.T_body_visual = origin_of(v);
  const int kinds = int(v.has("file")) + int(v.has("box")) + int(v.has("cylinder")) + int(v.has("sphere"));
  if (kinds != 1)
    v.error("file", "a visual is exactly one of file, box = [x, y, z], cylinder = [radius, length], sphere = radius");
  if (v.has("file")) {
    g.shape = VisualShape::kMesh;
    g.file = resolve(folder, v.string("file"));
  } else if (v.has("box")) {
    g.shape = VisualShape::kBox;
    g.size = vec3_or(v, "box", Eigen::Vector3d::Zero());
  } else if (v.has("cylinder")) {
    g.shape = VisualShape::kCylinder;
    const std::vector<double> c = v.numbers("cylinder", 2);
    if (c.size() == 2) g.size = {c[0], c[1], 0.0};
  } else if (v.has("sphere")) {
    g.shape = VisualShape::kSphere;
    g.size = {v.positive_number("sphere"), 0.0, 0.0};
  }
  g.scale = scale_or(v, defaults.scale);
  g.collision_only = v.boolean_or("collision", false);
  if (const auto color = color_or(v, defaults.color)) {
    g.color = *color;
    g.has_color = true;
  }
  return g;
}

ModelDescription read_description(const config::Reader& root, const std::string& folder) {
  ModelDescription d;
  d.source = root.file();
  root.reject_unknown_keys({"robot", "body", "joint", "tool"});
  VisualDefaults defaults;
  if (auto robot = root.optional_table("robot")) {
    robot->reject_unknown_keys({"name", "gravity", "description", "scale", "color"});
    d.name = robot->string_or("name", "");
    d.gravity = vec3_or(*robot, "gravity", d.gravity);
    defaults.scale = scale_or(*robot, defaults.scale);
    defaults.color = color_or(*robot, defaults.color);
  }
  for (const config::Reader& b : root.tables("body")) {
    b.reject_unknown_keys({"name", "mass", "com", "inertia", "visual", "visuals", "collision_radius"});
    BodyDescription body;
    body.where = b.location_of("name") + ": " + b.path_of("").substr(0, b.path_of("").size() - 1);
    body.name = b.string("name");
    body.inertia.mass = b.positive_number("mass");
    body.inertia.com = vec3_or(b, "com", Eigen::Vector3d::Zero());
    const std::vector<double> I = b.numbers("inertia", 6);  // ixx iyy izz ixy ixz iyz about the com
    if (I.size() == 6) {
      body.inertia.inertia << I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2];
    }
    if (auto visual = b.optional_table("visual")) {
      visual->reject_unknown_keys({"file", "xyz", "rpy", "scale", "color"});
      const std::string file = visual->string("file");
      body.visual_file = resolve(folder, file);
      body.T_body_visual = origin_of(*visual);
      // A scaled or coloured visual goes to the renderer as a VisualGeometry (visual_file stays for display).
      // The renderer draws `visuals` when there are any, so the single visual joins them when the body has
      // more, or when it is scaled or coloured; visual_file stays for display.
      if (b.has("visuals") || visual->has("scale") || visual->has("color") || defaults.color ||
          defaults.scale != Eigen::Vector3d::Ones()) {
        body.visuals.push_back(read_visual(*visual, folder, defaults, body.where));
      }
    }
    for (const config::Reader& v : b.tables("visuals")) {
      body.visuals.push_back(read_visual(v, folder, defaults, body.where));
      if (body.visual_file.empty() && body.visuals.back().shape == VisualShape::kMesh &&
          !body.visuals.back().collision_only) {
        body.visual_file = body.visuals.back().file;
        body.T_body_visual = body.visuals.back().T_body_visual;
      }
    }
    body.collision_radius = b.number_in_or("collision_radius", 0.0, 10.0, -1.0);
    d.bodies.push_back(body);
  }
  for (const config::Reader& j : root.tables("joint")) {
    j.reject_unknown_keys(
        {"name", "type", "parent", "child", "xyz", "rpy", "dh", "axis", "euler", "limits", "damping", "armature"});
    JointDescription joint;
    joint.where = j.location_of("name") + ": " + j.path_of("").substr(0, j.path_of("").size() - 1);
    joint.name = j.string("name");
    const std::string type = j.one_of("type", {"revolute", "prismatic", "spherical", "fixed"});
    joint.type = type == "prismatic"   ? JointType::kPrismatic
                 : type == "spherical" ? JointType::kSpherical
                 : type == "fixed"     ? JointType::kFixed
                                       : JointType::kRevolute;
    joint.parent = j.string("parent");
    joint.child = j.string("child");
    joint.T_parent_joint = origin_of(j);
    if (auto dh = j.optional_table("dh")) {
      dh->reject_unknown_keys({"a", "alpha", "d", "theta"});
      if (j.has("xyz") || j.has("rpy") || j.has("axis")) {
        j.error("dh", "a DH joint takes no xyz, rpy or axis (its axis is z, its frame the DH frame)");
      }
      if (joint.type != JointType::kRevolute && joint.type != JointType::kPrismatic) {
        j.error("dh", "DH form is for revolute and prismatic joints");
      }
      const double a = dh->number("a"), alpha = dh->number("alpha"), dd = dh->number("d");
      const double theta = dh->number_or("theta", 0.0);
      // KDL Frame::DH(a, alpha, d, theta) = Rz(theta) Tz(d) Tx(a) Rx(alpha).
      Pose3 T;
      T.R = (Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()))
                .toRotationMatrix();
      T.t << a * std::cos(theta), a * std::sin(theta), dd;
      joint.T_joint_child = T;
      joint.axis = Eigen::Vector3d::UnitZ();
    } else if (joint.type == JointType::kRevolute || joint.type == JointType::kPrismatic) {
      const std::vector<double> axis = j.numbers("axis", 3);
      if (axis.size() == 3) joint.axis = {axis[0], axis[1], axis[2]};
      if (axis.size() == 3 && std::abs(joint.axis.norm() - 1.0) > 1e-6) {
        j.error("axis", "expected a unit vector, got norm " + std::to_string(joint.axis.norm()));
      }
    }
    if (joint.type == JointType::kSpherical) joint.euler_sequence = j.string("euler");
    const int n = dof_count(joint.type);
    if (n > 0) {
      const config::Reader limits = j.table("limits");
      limits.reject_unknown_keys({"lower", "upper", "velocity", "acceleration", "effort"});
      for (int i = 0; i < n; ++i) {
        joint.limits.push_back(read_limits(limits, n == 1 ? -1 : i, joint.type != JointType::kPrismatic));
      }
    } else if (j.has("limits")) {
      j.error("limits", "a fixed joint has no limits");
    }
    joint.damping = n > 0 && j.has("damping") ? j.non_negative_number("damping") : 0.0;
    joint.armature = n > 0 && j.has("armature") ? j.non_negative_number("armature") : 0.0;
    d.joints.push_back(joint);
  }
  if (auto tool = root.optional_table("tool")) {
    tool->reject_unknown_keys({"body", "xyz", "rpy", "collision_radius"});
    d.tool_body = tool->string("body");
    d.T_body_tool = origin_of(*tool);
    d.tool_collision_radius = tool->number_in_or("collision_radius", 0.0, 10.0, -1.0);
  }
  return d;
}

}  // namespace

BuiltModel load_model_string(std::string_view text, const std::string& display_name, const std::string& folder) {
  BuiltModel out;
  config::Loaded loaded = config::load_string(text, display_name);
  if (!loaded.reader) {
    out.errors.push_back(loaded.error);
    return out;
  }
  const ModelDescription d = read_description(*loaded.reader, folder);
  if (!loaded.reader->ok()) {
    out.errors = loaded.reader->errors().messages();
    return out;
  }
  return build_model(d);
}

BuiltModel load_model(const std::string& path) {
  config::Loaded loaded = config::load_file(path);
  BuiltModel out;
  if (!loaded.reader) {
    out.errors.push_back(loaded.error);
    return out;
  }
  const std::string folder = std::filesystem::path(path).parent_path().string();
  const ModelDescription d = read_description(*loaded.reader, folder);
  if (!loaded.reader->ok()) {
    out.errors = loaded.reader->errors().messages();
    return out;
  }
  return build_model(d);
}

}  // namespace arkin::kinematics
