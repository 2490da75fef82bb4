// URDF import through urdfdom (host only: target arkin::kinematics_urdf). Start-up only.
// Revolute, continuous (limits -pi..pi), prismatic and fixed joints; the URDF root link is the world when
// it has no mass, otherwise it is a body fixed to the world. Mesh file names of visuals are kept (the first
// visual of a link) for the renderer, resolved against the URDF's folder. Links without inertia that hang
// on fixed joints (tool flanges, sensor frames) get a negligible 1e-9 kg so the model stays valid.
#pragma once

#include <string>

#include "kinematics/robot_model.hpp"

namespace arkin::kinematics {

BuiltModel import_urdf(const std::string& path, const std::string& tool_link = "");
BuiltModel import_urdf_string(const std::string& xml, const std::string& display_name, const std::string& folder,
                              const std::string& tool_link = "");

}  // namespace arkin::kinematics
