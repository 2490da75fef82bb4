// OpenHRP / choreonoid VRML robots as models: core (render's VRML reader), shared by the host and firmware builds.
#include <cctype>
#include <cmath>

#include "firmware_like/loop/robot_description.hpp"
#include "render/vrml_loader.hpp"

namespace arkin::robot_description {

bool is_vrml_path(const std::string& path) {
  const std::size_t dot = path.rfind('.');
  if (dot == std::string::npos) return false;
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == "wrl" || ext == "vrml";
}

kinematics::BuiltModel load_vrml_model(const std::string& path) {
  kinematics::BuiltModel out;
  const render::VrmlRobot robot = render::load_vrml_robot(path);
  if (!robot.report.ok) {
    out.errors.push_back(robot.report.error);
    return out;
  }
  kinematics::ModelDescription d;
  d.source = path;
  const std::size_t slash = path.find_last_of('/');
  d.name = path.substr(slash == std::string::npos ? 0 : slash + 1);
  for (const render::VrmlJoint& j : robot.joints) {
    const std::string where = path + ": Joint " + j.name;
    kinematics::BodyDescription body;
    body.name = j.name + "_link";
    body.inertia.mass = j.mass;
    body.inertia.com = j.center_of_mass;
    body.inertia.inertia = j.moments_of_inertia;
    body.visual_file = path + "#" + j.name;
    body.where = where;
    kinematics::JointDescription joint;
    joint.name = j.name;
    joint.parent =
        j.parent < 0 ? std::string("world") : robot.joints[static_cast<std::size_t>(j.parent)].name + "_link";
    joint.child = body.name;
    joint.T_parent_joint = j.T_parent_joint;
    joint.axis = j.axis;
    joint.where = where;
    if (j.type == "rotate") {
      joint.type = kinematics::JointType::kRevolute;
    } else if (j.type == "slide") {
      joint.type = kinematics::JointType::kPrismatic;
    } else if (j.type == "fixed" || j.type == "free" || j.type.empty()) {
      joint.type = kinematics::JointType::kFixed;  // a free root is bolted to the world: an arm model
    } else {
      out.errors.push_back(where + ": jointType \"" + j.type + "\" (expected rotate, slide, fixed or free)");
      return out;
    }
    if (joint.type != kinematics::JointType::kFixed) {
      kinematics::DofLimits limits;
      if (!j.llimit.empty()) limits.lower = j.llimit.front();
      if (!j.ulimit.empty()) limits.upper = j.ulimit.front();
      if (!j.uvlimit.empty()) limits.velocity = std::abs(j.uvlimit.front());
      joint.limits.push_back(limits);
    }
    d.bodies.push_back(std::move(body));
    d.joints.push_back(std::move(joint));
  }
  return kinematics::build_model(d);
}

}  // namespace arkin::robot_description
