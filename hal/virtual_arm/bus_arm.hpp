// The in-process virtual arm a bus configuration expects: one drive per node, its software position limits
// (0x607D) the gate's joint limits in counts, its motor fast enough for the gate's velocity and acceleration
// limits. For `--can loopback` with an arm's own drives file, whose scaling the default model's ±300000
// counts would not fit.
#pragma once

#include "hal/master/bus_config.hpp"
#include "hal/virtual_arm/arm_model.hpp"

namespace arkin::hal {

ArmModel arm_model_for(const CanBusConfig& bus);

}  // namespace arkin::hal
