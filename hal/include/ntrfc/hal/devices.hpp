// Device interfaces the control tick reads and writes, in the firmware's types.
//
// Each board implements these with its drivers (CAN servo amplifiers, an F/T sensor, a master
// link); host-sim implements them with plant models. The control tick sees only these
// interfaces, so the code that runs in simulation is the code that ships.
//
// Lifecycle (as ros2_control's hardware components): configure() brings communication up with
// no motion allowed; activate() allows commands; deactivate() stops commanding. Every call is
// bounded and non-allocating; failures are return values.
#pragma once

#include <cstdint>

#include "ntrfc/types.hpp"

namespace ntrfc::hal {

enum class DeviceStatus : std::uint8_t {
  kOk = 0,
  kStale,   ///< no new data since the last read
  kFault,   ///< the device reports a fault or the link is down
};

/// Lifecycle shared by every device.
class Device {
 public:
  virtual ~Device() = default;
  virtual bool configure() { return true; }
  virtual bool activate() { return true; }
  virtual void deactivate() {}
};

/// The operator's master device: a Cartesian rate command in {M} (m/s, rad/s).
template <class Scalar, int NCart>
class MasterDevice : public Device {
 public:
  virtual DeviceStatus read_rate(Cartesian<Scalar, NCart>& xdot_C) = 0;
};

/// A force/torque sensor: the wrench the environment exerts on the arm, in the sensor frame
/// {S} (N, N m).
template <class Scalar, int NCart>
class ForceTorqueSensor : public Device {
 public:
  virtual DeviceStatus read_wrench(Cartesian<Scalar, NCart>& F_S) = 0;
};

/// The joint actuators: measured state in, command out.
template <class Scalar, int NJoint>
struct JointState {
  Joints<Scalar, NJoint> theta_A = Joints<Scalar, NJoint>::Zero();     ///< rad or m
  Joints<Scalar, NJoint> thetadot_A = Joints<Scalar, NJoint>::Zero();  ///< rad/s or m/s
};

template <class Scalar, int NJoint>
struct JointCommand {
  Joints<Scalar, NJoint> theta_C = Joints<Scalar, NJoint>::Zero();     ///< position target
  Joints<Scalar, NJoint> thetadot_C = Joints<Scalar, NJoint>::Zero();  ///< velocity feed-forward
  Joints<Scalar, NJoint> effort = Joints<Scalar, NJoint>::Zero();      ///< N or N m
};

/// How a joint actuator uses a JointCommand: position-mode amplifiers track theta_C; in effort
/// mode the firmware's PD servo closes the loop and the actuator applies the effort.
enum class JointCommandMode : std::uint8_t { kPosition = 0, kEffort };

template <class Scalar, int NJoint>
class JointActuators : public Device {
 public:
  virtual DeviceStatus read_state(JointState<Scalar, NJoint>& state) = 0;
  virtual DeviceStatus write_command(const JointCommand<Scalar, NJoint>& command) = 0;
};

}  // namespace ntrfc::hal
