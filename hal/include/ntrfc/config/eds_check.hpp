// The board config's drives against their data sheets: each joint that names an EDS file
// (joint.eds, relative to the config's folder) has its extra SDO writes (joint.sdo_writes) checked
// against it: the object exists, is writable, and the write's size is its data type's. Host and
// Linux-board code (libinih through hal/canopen/eds.hpp).
#pragma once

#include <string>

#include "ntrfc/config/board_config.hpp"

namespace ntrfc::config {

/// "" when every named EDS loads and allows its joint's writes, else one line:
/// "CONFIG: joint[i].eds: EDS: [INDEXsubSUB]: reason".
std::string check_drive_eds(const BoardConfig& c);

/// The path of joint `j`'s EDS as the board opens it ("" when it names none).
std::string eds_path(const BoardConfig& c, int j);

}  // namespace ntrfc::config
