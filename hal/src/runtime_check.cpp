// Instantiates the one board runtime, the device drivers, the fault decorators and the mock
// hardware under the firmware's flags, so that a warning or an exception/RTTI dependency fails
// the build here and not on a board.
#include "ntrfc/hal/ati/ati_calibration_reader.hpp"
#include "ntrfc/hal/ati/ati_ft_sensor.hpp"
#include "ntrfc/hal/ati/netcan_oem.hpp"
#include "ntrfc/hal/axis_select.hpp"
#include "ntrfc/hal/board_runtime.hpp"
#include "ntrfc/hal/can/bus_monitor.hpp"
#include "ntrfc/hal/can/virtual_bus.hpp"
#include "ntrfc/hal/can/zynqmp_can.hpp"
#include "ntrfc/hal/canopen/cia301.hpp"
#include "ntrfc/hal/canopen/cia402.hpp"
#include "ntrfc/hal/canopen/cia402_master.hpp"
#include "ntrfc/hal/canopen/cia402_servo_amps.hpp"
#include "ntrfc/hal/fault_devices.hpp"
#include "ntrfc/hal/master_link.hpp"
#include "ntrfc/hal/mock/plant_1p_devices.hpp"
#include "ntrfc/identity_kinematics.hpp"
#include "ntrfc/serial_chain_kinematics.hpp"

namespace ntrfc::hal {
namespace {
struct PointPlant {
  double L_A() const { return 0.0; }
  double Ldot_A() const { return 0.0; }
  double contact_force() const { return 0.0; }
};
}  // namespace

template class BoardRuntime<NtrfcController<float, IdentityKinematics<float, 1>>>;
template class BoardRuntime<NtrfcController<double, IdentityKinematics<double, 1>>>;
template class BoardRuntime<NtrfcController<float, SerialChainKinematics<float, 6>>>;
template class VirtualCanBus<64, 8, 8>;
template class CanBusMonitor<4>;
template class Cia402Master<6>;
template class Cia402ServoAmps<float, 6>;
template class Cia402ServoAmps<double, 1>;
template class AtiForceTorqueSensor<float>;
template class AtiForceTorqueSensor<double>;
template class MasterAxis<float>;
template class ForceTorqueAxis<float>;
template class master_link::MasterLinkDevice<float>;
template class master_link::MasterLinkDevice<double>;
template class FaultyMaster<float, 6>;
template class FaultyForceTorque<float, 6>;
template class FaultyServoAmps<float, 6>;
template class mock::ScriptedMaster1P<float>;
template class mock::PlantForceSensor1P<float, PointPlant>;
template class mock::PlantEffortAmps1P<float, PointPlant>;
}  // namespace ntrfc::hal
