// The EDS (CiA 306 electronic data sheet, INI text) of a virtual drive, generated from the object
// dictionary the drive really builds, so the file cannot disagree with what the drive answers.
// Start-up only (allocates). `arkin-arm --eds FILE` writes it; hal/virtual_arm/arkin-arm.eds is the
// default drive's, kept equal to the generated text by a test.
#pragma once

#include <string>

#include "hal/virtual_arm/arm_model.hpp"

namespace arkin::hal {

// The EDS of `drive` (with its personality) in an arm described by `arm` (identity). Node-dependent
// defaults (PDO COB-IDs, serial number) are written as $NODEID+...; `file_name` goes into [FileInfo].
std::string write_drive_eds(const DriveModel& drive, const ArmModel& arm, const std::string& file_name);

}  // namespace arkin::hal
