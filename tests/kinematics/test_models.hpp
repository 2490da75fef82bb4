// Shared by the kinematics tests: loading the shipped models and deterministic random configurations.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "kinematics/model_toml.hpp"
#include "tests/kinematics/random_configurations.hpp"

namespace arkin::kinematics::testing {

inline RobotModel shipped(const std::string& name) {
  BuiltModel built = load_model("models/" + name + ".toml");
  if (!built.model) {
    ADD_FAILURE() << built.error_text();
    return {};
  }
  return *built.model;
}

}  // namespace arkin::kinematics::testing
