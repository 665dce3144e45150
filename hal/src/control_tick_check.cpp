// Instantiates the control tick for the 1P controller under the firmware's flags, so that a
// warning or an exception/RTTI dependency in the tick fails the build here and not on a board.
#include "ntrfc/hal/ati/ati_calibration_reader.hpp"
#include "ntrfc/hal/ati/ati_ft_sensor.hpp"
#include "ntrfc/hal/axis_select.hpp"
#include "ntrfc/hal/ati/netcan_oem.hpp"
#include "ntrfc/hal/can/virtual_bus.hpp"
#include "ntrfc/hal/canopen/cia301.hpp"
#include "ntrfc/hal/canopen/cia402.hpp"
#include "ntrfc/hal/canopen/cia402_master.hpp"
#include "ntrfc/hal/canopen/cia402_servo_amps.hpp"
#include "ntrfc/hal/control_tick.hpp"
#include "ntrfc/hal/master_link.hpp"
#include "ntrfc/identity_kinematics.hpp"

namespace ntrfc::hal {
template class ControlTick<NtrfcController<float, IdentityKinematics<float, 1>>, float>;
template class ControlTick<NtrfcController<double, IdentityKinematics<double, 1>>, double>;
template class VirtualCanBus<64, 8, 8>;
template class Cia402Master<6>;
template class Cia402ServoAmps<float, 6>;
template class Cia402ServoAmps<double, 1>;
template class AtiForceTorqueSensor<float>;
template class AtiForceTorqueSensor<double>;
template class MasterAxis<float>;
template class ForceTorqueAxis<float>;
template class master_link::MasterLinkDevice<float>;
template class master_link::MasterLinkDevice<double>;
}  // namespace ntrfc::hal
