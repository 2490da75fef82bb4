// Start-up of the loop: from a validated scene (firmware_like/scene/scene.hpp) to a frozen PipelineModel — the
// camera model, one detector per marker family, the marker roles and communication frames, the robot model
// and its meshes, the replay trajectory, the budgets. Everything that allocates happens here; the frame
// loop only reads the result. Errors name the scene file and key (or the file that failed).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "firmware_like/loop/frame_pipeline.hpp"
#include "firmware_like/loop/robot_meshes.hpp"
#include "firmware_like/scene/scene.hpp"
#include "hal/master/bus_config.hpp"
#include "vision/pattern.hpp"

namespace arkin::loop {

// What the PipelineModel points into; owned for the loop's lifetime (never moved: held by unique_ptr).
struct LoopResources {
  kinematics::RobotModel robot;
  render::MeshSet meshes;
  ReplayTrajectory trajectory;
  std::optional<kinematics::InterferenceModel> interference;
  PipelineModel model;
  double reach_m = 0.5;                               // max tool distance from the base over the limits
  const vision::MarkerFamily* base_family = nullptr;  // for the synthetic camera
  const vision::MarkerFamily* sensor_family = nullptr;
  std::unique_ptr<vision::PatternSet> patterns;  // the scene's pattern markers' pictures (family "pattern")
  std::vector<hal::JointLimits> joint_limits;    // for the CAN gate, model DOF order
};

struct SetupResult {
  std::unique_ptr<LoopResources> resources;
  std::string error;  // non-empty when resources is null
  std::vector<std::string> warnings;
};

// The camera intrinsics of a scene: its calibration file, or a pinhole from width/height/field of view.
bool camera_from_scene(const scene::Scene& scene, CameraIntrinsics& camera, std::string& error);

// How start-up opens the robot. The core reads TOML models and VRML97/STL meshes; the host program passes the
// URDF-capable model loader and the assimp mesh loader (firmware_like/loop/robot_description.hpp).
struct RobotLoaders {
  // Null: TOML models only.
  kinematics::BuiltModel (*model)(const std::string& path, const std::vector<std::string>& package_paths) = nullptr;
  robot_meshes::MeshFileLoader other_mesh_formats = nullptr;  // null: VRML97 and STL only
};

SetupResult build_pipeline(const scene::Scene& scene, const RobotLoaders& loaders = {});

// With the arm on CAN: the IK solves inside what the gate lets through (the model's limits within the
// drives' envelope), so a solution is never clamped into a different pose on its way to the arm.
void restrict_to_bus_limits(LoopResources& resources, const hal::CanBusConfig& bus);

}  // namespace arkin::loop
