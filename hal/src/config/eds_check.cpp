#include "ntrfc/config/eds_check.hpp"

#include <array>

#include "ntrfc/hal/canopen/eds.hpp"

namespace ntrfc::config {

std::string eds_path(const BoardConfig& c, int j) {
  return relative_to(c.source, c.joints.at(static_cast<std::size_t>(j)).eds);
}

std::string check_drive_eds(const BoardConfig& c) {
  for (int j = 0; j < static_cast<int>(c.joints.size()); ++j) {
    const JointConfig& jc = c.joints[static_cast<std::size_t>(j)];
    if (jc.eds.empty()) continue;
    const std::string where = c.source + ": joint[" + std::to_string(j) + "].eds: ";
    hal::canopen::Eds eds;
    const std::string err = eds.load(eds_path(c, j));
    if (!err.empty()) return where + err;
    for (int w = 0; w < jc.sdo_write_count(); ++w) {
      const double* v = &jc.sdo_writes[static_cast<std::size_t>(4 * w)];
      const hal::canopen::SdoWrite write{static_cast<std::uint16_t>(v[0]), static_cast<std::uint8_t>(v[1]),
                                         static_cast<std::uint32_t>(v[3]), static_cast<std::uint8_t>(v[2])};
      const std::string why = eds.check_write(write);
      if (!why.empty()) return where + why;
    }
  }
  return "";
}

}  // namespace ntrfc::config
