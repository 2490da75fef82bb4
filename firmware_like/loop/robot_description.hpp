// The program's robot loaders: one function that opens a robot model file of any format it reads, and the mesh
// loader for the formats the core does not read. Every subcommand that takes a model and the loop's start-up
// (loop::RobotLoaders) go through here. Two builds: the host's (robot_description.cpp, arkin::firmware_host: URDF
// through urdfdom, meshes through assimp) and the firmware's (robot_description_firmware.cpp, no OpenCV: TOML and
// VRML models, VRML97 and STL meshes, a clear error for the rest). Start-up only.
#pragma once

#include <string>
#include <vector>

#include "firmware_like/loop/loop_setup.hpp"
#include "firmware_like/loop/robot_meshes.hpp"
#include "kinematics/robot_model.hpp"

namespace arkin::robot_description {

// True for .wrl / .vrml (any case).
bool is_vrml_path(const std::string& path);

// A .toml or a URDF (picked by content), or an OpenHRP/choreonoid VRML robot (.wrl, .vrml: Joint/Segment
// PROTOs); `package_paths` are searched for package:// before ROS_PACKAGE_PATH.
kinematics::BuiltModel load_model(const std::string& path, const std::vector<std::string>& package_paths = {});

// An OpenHRP/choreonoid VRML robot: each Joint a joint (rotate: revolute, slide: prismatic, fixed and a free
// root: fixed) and a body "<joint>_link" with its Segments' inertia and geometry (visual "file.wrl#<joint>").
kinematics::BuiltModel load_vrml_model(const std::string& path);

// COLLADA, OBJ and the rest of assimp's formats, in the file's frame and unit.
render::LoadReport load_other_mesh(const std::string& path, render::MeshSetBuilder& builder, std::uint16_t body);

// robot_meshes options with the assimp loader.
robot_meshes::LoadOptions mesh_options();

loop::RobotLoaders host_loaders();

}  // namespace arkin::robot_description
