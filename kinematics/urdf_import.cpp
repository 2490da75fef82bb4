#include "kinematics/urdf_import.hpp"

#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace arkin::kinematics {

namespace {

Pose3 pose_of(const urdf::Pose& p) {
  const Eigen::Quaterniond r(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  return Pose3::from_quaternion(Eigen::Vector3d(p.position.x, p.position.y, p.position.z), r);
}

}  // namespace

BuiltModel import_urdf_string(const std::string& xml, const std::string& display_name, const std::string& folder,
                              const std::string& tool_link) {
  BuiltModel out;
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(xml);
  if (!urdf) {
    out.errors.push_back(display_name + ": not a valid URDF (urdfdom could not parse it)");
    return out;
  }
  ModelDescription d;
  d.name = urdf->getName();
  d.source = display_name;
  const urdf::LinkConstSharedPtr root = urdf->getRoot();
  const bool root_is_world = !root->inertial || root->inertial->mass <= 0.0;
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
    if (link->visual && link->visual->geometry && link->visual->geometry->type == urdf::Geometry::MESH) {
      const auto* mesh = static_cast<const urdf::Mesh*>(link->visual->geometry.get());
      std::string file = mesh->filename;
      if (file.rfind("file://", 0) == 0) file = file.substr(7);
      b.visual_file = folder.empty() || std::filesystem::path(file).is_absolute() || file.rfind("package://", 0) == 0
                          ? file
                          : (std::filesystem::path(folder) / file).string();
      b.T_body_visual = pose_of(link->visual->origin);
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
      default: out.errors.push_back(j.where + ": type: floating and planar joints are not supported"); continue;
    }
    if (joint->dynamics) j.damping = joint->dynamics->damping;
    d.joints.push_back(j);
  }
  d.tool_body = tool_link;
  if (!out.errors.empty()) return out;
  return build_model(d);
}

BuiltModel import_urdf(const std::string& path, const std::string& tool_link) {
  std::ifstream in(path);
  if (!in) {
    BuiltModel out;
    out.errors.push_back(path + ": cannot open file");
    return out;
  }
  std::ostringstream text;
  text << in.rdbuf();
  return import_urdf_string(text.str(), path, std::filesystem::path(path).parent_path().string(), tool_link);
}

}  // namespace arkin::kinematics
