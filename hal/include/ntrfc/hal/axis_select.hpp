// One axis of a 6-axis device as a 1-axis device: a board whose controller has fewer Cartesian
// axes than its master link or F/T sensor (the paper's 1P device on a 6-axis sensor) reads the
// axis it controls. The other axes are read and dropped.
#pragma once

#include "ntrfc/hal/devices.hpp"

namespace ntrfc::hal {

template <class Scalar>
class MasterAxis final : public MasterDevice<Scalar, 1> {
 public:
  MasterAxis(MasterDevice<Scalar, 6>& master, int axis) : master_(master), axis_(axis < 0 || axis > 5 ? 0 : axis) {}
  bool configure() override { return master_.configure(); }
  bool activate() override { return master_.activate(); }
  void deactivate() override { master_.deactivate(); }
  DeviceStatus read_rate(Cartesian<Scalar, 1>& xdot_C) override {
    const DeviceStatus s = master_.read_rate(all_);
    xdot_C(0) = all_(axis_);
    return s;
  }

 private:
  MasterDevice<Scalar, 6>& master_;
  int axis_;
  Cartesian<Scalar, 6> all_ = Cartesian<Scalar, 6>::Zero();
};

template <class Scalar>
class ForceTorqueAxis final : public ForceTorqueSensor<Scalar, 1> {
 public:
  ForceTorqueAxis(ForceTorqueSensor<Scalar, 6>& sensor, int axis) : sensor_(sensor), axis_(axis < 0 || axis > 5 ? 0 : axis) {}
  bool configure() override { return sensor_.configure(); }
  bool activate() override { return sensor_.activate(); }
  void deactivate() override { sensor_.deactivate(); }
  DeviceStatus read_wrench(Cartesian<Scalar, 1>& F_S) override {
    const DeviceStatus s = sensor_.read_wrench(all_);
    F_S(0) = all_(axis_);
    return s;
  }

 private:
  ForceTorqueSensor<Scalar, 6>& sensor_;
  int axis_;
  Cartesian<Scalar, 6> all_ = Cartesian<Scalar, 6>::Zero();
};

}  // namespace ntrfc::hal
