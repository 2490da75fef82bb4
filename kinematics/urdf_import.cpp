#include "kinematics/urdf_import.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "kinematics/link_proxies.hpp"

namespace arkin::kinematics {

namespace {

namespace fs = std::filesystem;

Pose3 pose_of(const urdf::Pose& p) {
  const Eigen::Quaterniond r(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  return Pose3::from_quaternion(Eigen::Vector3d(p.position.x, p.position.y, p.position.z), r.normalized());
}

// urdfdom reports why a file does not parse only through console_bridge; this keeps the first error and
// warning lines so the message can name them instead of printing to the terminal.
class CapturedLog : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN && lines.size() < 4) lines.push_back(text);
  }
  std::vector<std::string> lines;
};

urdf::ModelInterfaceSharedPtr parse_quietly(const std::string& xml, std::string& why) {
  CapturedLog log;
  console_bridge::useOutputHandler(&log);
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  console_bridge::restorePreviousOutputHandler();
  for (const std::string& line : log.lines) why += (why.empty() ? "" : "; ") + line;
  return model;
}

// The <name> of a package.xml, empty when it has none.
std::string package_xml_name(const fs::path& package_xml) {
  std::ifstream in(package_xml);
  std::ostringstream text;
  text << in.rdbuf();
  // The first <name>...</name>, blanks around it dropped; a name with blanks inside is no package name.
  const std::string s = text.str();
  const std::size_t open = s.find("<name>");
  const std::size_t close = open == std::string::npos ? open : s.find("</name>", open);
  if (close == std::string::npos) return {};
  const std::string inner = s.substr(open + 6, close - open - 6);
  const std::size_t first = inner.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return {};
  const std::string name = inner.substr(first, inner.find_last_not_of(" \t\r\n") - first + 1);
  return name.find_first_of(" \t\r\n<") == std::string::npos ? name : std::string();
}

std::vector<std::string> search_folders(const UrdfOptions& options) {
  std::vector<std::string> folders = options.package_paths;
  if (options.use_ros_package_path) {
    if (const char* env = std::getenv("ROS_PACKAGE_PATH")) {
      std::stringstream list(env);
      for (std::string entry; std::getline(list, entry, ':');) {
        if (!entry.empty()) folders.push_back(entry);
      }
    }
  }
  return folders;
}

bool is_package(const fs::path& folder, const std::string& package) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return false;
  const fs::path xml = folder / "package.xml";
  if (fs::exists(xml, ec)) return package_xml_name(xml) == package;
  return folder.filename() == package;
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
  return out.empty() ? "none given" : out;
}

struct MeshPath {
  std::string path;
  std::string error;
};

MeshPath resolve_mesh(std::string file, const std::string& folder, const UrdfOptions& options) {
  if (file.rfind("file://", 0) == 0) file = file.substr(7);
  if (file.rfind("package://", 0) == 0) {
    const std::string rest = file.substr(10);
    const std::size_t slash = rest.find('/');
    const std::string package = rest.substr(0, slash);
    const std::string inside = slash == std::string::npos ? "" : rest.substr(slash + 1);
    std::string root = find_ros_package(package, options);
    // Then the URDF's own package, or one beside it (a workspace's src/): what a user who points at the file
    // in a checkout expects without setting a package path. Bounded: eight folders up.
    std::error_code ec;
    fs::path up = folder.empty() ? fs::current_path(ec) : fs::absolute(folder, ec);
    for (int depth = 0; root.empty() && depth < 8 && !up.empty(); ++depth, up = up.parent_path()) {
      if (is_package(up, package))
        root = up.string();
      else if (is_package(up / package, package))
        root = (up / package).string();
      if (up == up.parent_path()) break;
    }
    if (root.empty()) {
      return {"", file + ": package \"" + package + "\" not found (searched --package-path and ROS_PACKAGE_PATH: " +
                      join(search_folders(options)) + "; and the URDF's own folder and those above it)"};
    }
    return {(fs::path(root) / inside).string(), ""};
  }
  if (folder.empty() || fs::path(file).is_absolute()) return {file, ""};
  return {(fs::path(folder) / file).string(), ""};
}

std::array<float, 3> rgb_of(const urdf::Color& c) {
  return {c.r, c.g, c.b};
}

// The body-frame bounding box of a link's <collision> primitives; meshes count by the sphere about their origin
// only when nothing else is known, so they are left to the renderer's bounds (docs/KINEMATICS.md).
BodyBounds collision_bounds(const urdf::Link& link) {
  BodyBounds bounds;
  auto add_box = [&](const Pose3& T, const Eigen::Vector3d& half) {
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d local((corner & 1 ? 1 : -1) * half.x(), (corner & 2 ? 1 : -1) * half.y(),
                                  (corner & 4 ? 1 : -1) * half.z());
      const Eigen::Vector3d p = T.R * local + T.t;
      bounds.add(p);
    }
  };
  for (const urdf::CollisionSharedPtr& c : link.collision_array) {
    if (!c || !c->geometry) continue;
    const Pose3 T = pose_of(c->origin);
    switch (c->geometry->type) {
      case urdf::Geometry::BOX: {
        const auto* box = static_cast<const urdf::Box*>(c->geometry.get());
        add_box(T, 0.5 * Eigen::Vector3d(box->dim.x, box->dim.y, box->dim.z));
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto* cyl = static_cast<const urdf::Cylinder*>(c->geometry.get());
        add_box(T, Eigen::Vector3d(cyl->radius, cyl->radius, 0.5 * cyl->length));
        break;
      }
      case urdf::Geometry::SPHERE: {
        const double r = static_cast<const urdf::Sphere*>(c->geometry.get())->radius;
        add_box(Pose3{Eigen::Matrix3d::Identity(), T.t}, Eigen::Vector3d::Constant(r));
        break;
      }
      default: break;  // meshes: loaded by the renderer, which fits the capsule to them (below)
    }
  }
  return bounds;
}

}  // namespace

std::string find_ros_package(const std::string& package, const UrdfOptions& options) {
  std::error_code ec;
  for (const std::string& entry : search_folders(options)) {
    const fs::path folder(entry);
    if (is_package(folder, package)) return folder.string();
    if (is_package(folder / package, package)) return (folder / package).string();
    if (!fs::is_directory(folder, ec)) continue;
    // A package whose folder is named otherwise (a checkout "ur_description-main"), one level down.
    for (const fs::directory_entry& child : fs::directory_iterator(folder, ec)) {
      if (child.is_directory(ec) && fs::exists(child.path() / "package.xml", ec) &&
          package_xml_name(child.path() / "package.xml") == package) {
        return child.path().string();
      }
    }
  }
  return "";
}

UrdfDescription describe_urdf_string(const std::string& xml, const std::string& display_name, const std::string& folder,
                                     const UrdfOptions& options) {
  UrdfDescription out;
  std::string why;
  const urdf::ModelInterfaceSharedPtr urdf = parse_quietly(xml, why);
  if (!urdf) {
    out.errors.push_back(display_name + ": not a valid URDF" + (why.empty() ? "" : ": " + why));
    return out;
  }
  ModelDescription& d = out.description;
  d.name = urdf->getName();
  d.source = display_name;
  const urdf::LinkConstSharedPtr root = urdf->getRoot();
  const bool root_is_world = !root->inertial || root->inertial->mass <= 0.0;

  // Closed chains: urdfdom keeps the last of two parent joints of a link without a word.
  std::map<std::string, std::string> parent_joint_of;
  for (const auto& [name, joint] : urdf->joints_) {
    const auto [it, inserted] = parent_joint_of.emplace(joint->child_link_name, name);
    if (!inserted) {
      out.errors.push_back(display_name + ": joint \"" + name + "\": link \"" + joint->child_link_name +
                           "\" is already the child of joint \"" + it->second +
                           "\": closed kinematic chains are not supported");
    }
  }

  for (const auto& [name, link] : urdf->links_) {
    if (root_is_world && link == root) continue;
    BodyDescription b;
    b.name = name;
    b.where = display_name + ": link \"" + name + "\"";
    if (link->inertial) {
      const urdf::Inertial& in = *link->inertial;
      const Pose3 T = pose_of(in.origin);
      Eigen::Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      b.inertia.mass = in.mass;
      b.inertia.com = T.t;
      b.inertia.inertia = T.R * I * T.R.transpose();
    } else {
      const urdf::JointConstSharedPtr parent = link->parent_joint;
      b.inertia.mass = parent && parent->type == urdf::Joint::FIXED ? 1e-9 : 0.0;  // 0: build_model reports it
    }
    for (const urdf::VisualSharedPtr& v : link->visual_array) {
      if (!v || !v->geometry) continue;
      VisualGeometry g;
      g.where = b.where;
      g.T_body_visual = pose_of(v->origin);
      switch (v->geometry->type) {
        case urdf::Geometry::MESH: {
          const auto* mesh = static_cast<const urdf::Mesh*>(v->geometry.get());
          const MeshPath path = resolve_mesh(mesh->filename, folder, options);
          if (!path.error.empty()) {
            out.errors.push_back(b.where + ": visual mesh " + path.error);
            continue;
          }
          g.shape = VisualShape::kMesh;
          g.file = path.path;
          g.scale = Eigen::Vector3d(mesh->scale.x, mesh->scale.y, mesh->scale.z);
          break;
        }
        case urdf::Geometry::BOX: {
          const auto* box = static_cast<const urdf::Box*>(v->geometry.get());
          g.shape = VisualShape::kBox;
          g.size = Eigen::Vector3d(box->dim.x, box->dim.y, box->dim.z);
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto* cyl = static_cast<const urdf::Cylinder*>(v->geometry.get());
          g.shape = VisualShape::kCylinder;
          g.size = Eigen::Vector3d(cyl->radius, cyl->length, 0.0);
          break;
        }
        case urdf::Geometry::SPHERE:
          g.shape = VisualShape::kSphere;
          g.size = Eigen::Vector3d(static_cast<const urdf::Sphere*>(v->geometry.get())->radius, 0.0, 0.0);
          break;
      }
      // The visual's own <material><color>, else the robot's top-level material of that name.
      urdf::MaterialSharedPtr material = v->material;
      if (!v->material_name.empty()) {
        if (urdf::MaterialSharedPtr named = urdf->getMaterial(v->material_name)) {
          if (!material || (material->color.r == 0 && material->color.g == 0 && material->color.b == 0 &&
                            material->color.a == 1.0f && material->texture_filename.empty())) {
            material = named;
          }
        }
      }
      if (material) {
        g.color = rgb_of(material->color);
        g.has_color = true;
      }
      if (b.visual_file.empty() && g.shape == VisualShape::kMesh) {  // shown by `arkin model info`
        b.visual_file = g.file;
        b.T_body_visual = g.T_body_visual;
      }
      b.visuals.push_back(g);
    }
    // <collision> primitives fix the capsule's radius about the segment to the child link.
    const BodyBounds bounds = collision_bounds(*link);
    if (!bounds.empty) {
      Eigen::Vector3d end = Eigen::Vector3d::Zero();
      double farthest = -1.0;
      for (const urdf::JointSharedPtr& child : link->child_joints) {
        const Eigen::Vector3d p = pose_of(child->parent_to_joint_origin_transform).t;
        if (p.norm() > farthest) {
          farthest = p.norm();
          end = p;
        }
      }
      b.collision_radius = capsule_radius_covering(Eigen::Vector3d::Zero(), end, bounds);
    } else {
      // Only meshes: the renderer loads them (not drawn) and the capsule is fitted to their bounds.
      for (const urdf::CollisionSharedPtr& c : link->collision_array) {
        if (!c || !c->geometry || c->geometry->type != urdf::Geometry::MESH) continue;
        const auto* mesh = static_cast<const urdf::Mesh*>(c->geometry.get());
        const MeshPath path = resolve_mesh(mesh->filename, folder, options);
        if (!path.error.empty()) {
          out.errors.push_back(b.where + ": collision mesh " + path.error);
          continue;
        }
        VisualGeometry g;
        g.where = b.where;
        g.file = path.path;
        g.scale = Eigen::Vector3d(mesh->scale.x, mesh->scale.y, mesh->scale.z);
        g.T_body_visual = pose_of(c->origin);
        g.collision_only = true;
        b.visuals.push_back(g);
      }
    }
    d.bodies.push_back(b);
  }
  if (!root_is_world) {
    JointDescription mount;
    mount.name = "world_to_" + root->name;
    mount.type = JointType::kFixed;
    mount.parent = "world";
    mount.child = root->name;
    mount.where = display_name + ": root link";
    d.joints.push_back(mount);
  }
  for (const auto& [name, joint] : urdf->joints_) {
    JointDescription j;
    j.name = name;
    j.where = display_name + ": joint \"" + name + "\"";
    j.parent = root_is_world && joint->parent_link_name == root->name ? "world" : joint->parent_link_name;
    j.child = joint->child_link_name;
    j.T_parent_joint = pose_of(joint->parent_to_joint_origin_transform);
    j.axis = Eigen::Vector3d(joint->axis.x, joint->axis.y, joint->axis.z);
    if (j.axis.norm() > 0.0 && std::abs(j.axis.norm() - 1.0) < 1e-3) j.axis.normalize();  // URDF rounds axes
    if (joint->mimic) {
      out.errors.push_back(j.where + ": mimic: joints that follow another (mimic of \"" + joint->mimic->joint_name +
                           "\") are not supported; make it fixed or give it its own DOF");
      continue;
    }
    DofLimits l;
    switch (joint->type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::PRISMATIC:
        j.type = joint->type == urdf::Joint::REVOLUTE ? JointType::kRevolute : JointType::kPrismatic;
        if (joint->limits) {
          l.lower = joint->limits->lower;
          l.upper = joint->limits->upper;
          if (joint->limits->velocity > 0) l.velocity = joint->limits->velocity;
          if (joint->limits->effort > 0) l.effort = joint->limits->effort;
        }
        j.limits.push_back(l);
        break;
      case urdf::Joint::CONTINUOUS:
        j.type = JointType::kRevolute;
        if (joint->limits && joint->limits->velocity > 0) l.velocity = joint->limits->velocity;
        if (joint->limits && joint->limits->effort > 0) l.effort = joint->limits->effort;
        j.limits.push_back(l);
        break;
      case urdf::Joint::FIXED: j.type = JointType::kFixed; break;
      case urdf::Joint::FLOATING:
      case urdf::Joint::PLANAR:
        out.errors.push_back(j.where + ": type: " + (joint->type == urdf::Joint::FLOATING ? "floating" : "planar") +
                             " joints are not supported (revolute, continuous, prismatic, fixed)");
        continue;
      default: out.errors.push_back(j.where + ": type: unknown joint type"); continue;
    }
    if (joint->dynamics) j.damping = joint->dynamics->damping;
    d.joints.push_back(j);
  }
  d.tool_body = options.tool_link;
  return out;
}

UrdfDescription describe_urdf(const std::string& path, const UrdfOptions& options) {
  std::ifstream in(path);
  if (!in) {
    UrdfDescription out;
    out.errors.push_back(path + ": cannot open file");
    return out;
  }
  std::ostringstream text;
  text << in.rdbuf();
  return describe_urdf_string(text.str(), path, fs::path(path).parent_path().string(), options);
}

namespace {
BuiltModel build_described(const UrdfDescription& described) {
  if (!described.errors.empty()) {
    BuiltModel out;
    out.errors = described.errors;
    return out;
  }
  return build_model(described.description);
}
}  // namespace

BuiltModel import_urdf_string(const std::string& xml, const std::string& display_name, const std::string& folder,
                              const UrdfOptions& options) {
  return build_described(describe_urdf_string(xml, display_name, folder, options));
}

BuiltModel import_urdf(const std::string& path, const UrdfOptions& options) {
  return build_described(describe_urdf(path, options));
}

BuiltModel import_urdf_string(const std::string& xml, const std::string& display_name, const std::string& folder,
                              const std::string& tool_link) {
  UrdfOptions options;
  options.tool_link = tool_link;
  return import_urdf_string(xml, display_name, folder, options);
}

}  // namespace arkin::kinematics
