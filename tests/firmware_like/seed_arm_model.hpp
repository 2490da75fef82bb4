// The shipped seed arm (models/seed_arm.toml) for the loop's dynamics tests.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "kinematics/model_toml.hpp"

namespace arkin::testing_models {

inline kinematics::RobotModel seed_arm() {
  kinematics::BuiltModel built = kinematics::load_model(std::string(ARKIN_SOURCE_DIR) + "/models/seed_arm.toml");
  EXPECT_TRUE(built.model) << built.error_text();
  return *built.model;
}

}  // namespace arkin::testing_models
