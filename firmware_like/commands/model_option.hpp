// `--model M` (a .toml, a URDF or an OpenHRP VRML robot) and `--package-path DIR` (repeatable) for every subcommand
// that opens a robot model: one option text, one loader (firmware_like/loop/robot_description.hpp).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "firmware_like/loop/robot_description.hpp"

namespace arkin::cli {

struct ModelOption {
  std::string path;
  std::vector<std::string> package_paths;
  [[nodiscard]] kinematics::BuiltModel load() const { return robot_description::load_model(path, package_paths); }
};

inline constexpr const char* kModelHelp = "robot model: native .toml, URDF or OpenHRP VRML .wrl (docs/KINEMATICS.md)";
inline constexpr const char* kPackagePathHelp =
    "folder searched for a URDF's package://pkg/ meshes (a folder named pkg or holding its package.xml; repeatable, "
    "before ROS_PACKAGE_PATH)";

inline void add_package_path_option(CLI::App& app, ModelOption& model) {
  // One folder per occurrence, so that positional joint values after it are not taken as folders.
  app.add_option("--package-path", model.package_paths, kPackagePathHelp)->allow_extra_args(false);
}

// `--model` (required) and `--package-path`. `check_exists`: CLI11 refuses a missing file before the command
// runs (otherwise the loader's "cannot open file" names it).
inline void add_model_options(CLI::App& app, ModelOption& model, bool check_exists = true) {
  CLI::Option* option = app.add_option("--model", model.path, kModelHelp)->required();
  if (check_exists) option->check(CLI::ExistingFile);
  add_package_path_option(app, model);
}

}  // namespace arkin::cli
