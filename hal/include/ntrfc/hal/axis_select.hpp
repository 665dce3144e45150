// One axis of a 6-axis device as a 1-axis device: a board whose controller has fewer Cartesian
// axes than its master link or F/T sensor (the paper's 1P device on a 6-axis sensor) reads the
// axis it controls. The other axes are read and dropped; the lifecycle passes through.
#pragma once

#include "ntrfc/hal/devices.hpp"

namespace ntrfc::hal {

/// The lifecycle of a wrapped device, passed through.
template <class Base, class Inner>
class PassThrough : public Base {
 public:
  explicit PassThrough(Inner& inner) : inner_(inner) {}
  Result configure() override { return inner_.configure(); }
  Result activate() override { return inner_.activate(); }
  Result deactivate() override { return inner_.deactivate(); }
  Result recover() override { return inner_.recover(); }
  void service() override { inner_.service(); }
  void shutdown() override { inner_.shutdown(); }
  void describe_error(Text& out) const override { inner_.describe_error(out); }

 protected:
  Inner& inner_;
};

template <class Scalar>
class MasterAxis final : public PassThrough<MasterDevice<Scalar, 1>, MasterDevice<Scalar, 6>> {
 public:
  MasterAxis(MasterDevice<Scalar, 6>& master, int axis)
      : PassThrough<MasterDevice<Scalar, 1>, MasterDevice<Scalar, 6>>(master), axis_(axis < 0 || axis > 5 ? 0 : axis) {}
  DeviceStatus read_rate(Cartesian<Scalar, 1>& xdot_C) override {
    const DeviceStatus s = this->inner_.read_rate(all_);
    xdot_C(0) = all_(axis_);
    return s;
  }
  /// The reflected force on the master's matching translational axis (its X for a moment axis:
  /// the station's stylus has three).
  bool write_reflection(const Cartesian<Scalar, 1>& F_M) override {
    Cartesian<Scalar, 6> F = Cartesian<Scalar, 6>::Zero();
    F(axis_ < 3 ? axis_ : 0) = F_M(0);
    return this->inner_.write_reflection(F);
  }
  bool estop() const override { return this->inner_.estop(); }
  std::uint32_t reset_requests() const override { return this->inner_.reset_requests(); }

 private:
  int axis_;
  Cartesian<Scalar, 6> all_ = Cartesian<Scalar, 6>::Zero();
};

template <class Scalar>
class ForceTorqueAxis final : public PassThrough<ForceTorqueSensor<Scalar, 1>, ForceTorqueSensor<Scalar, 6>> {
 public:
  ForceTorqueAxis(ForceTorqueSensor<Scalar, 6>& sensor, int axis)
      : PassThrough<ForceTorqueSensor<Scalar, 1>, ForceTorqueSensor<Scalar, 6>>(sensor), axis_(axis < 0 || axis > 5 ? 0 : axis) {}
  DeviceStatus read_wrench(Cartesian<Scalar, 1>& F_S) override {
    const DeviceStatus s = this->inner_.read_wrench(all_);
    F_S(0) = all_(axis_);
    return s;
  }
  void tare() override { this->inner_.tare(); }

 private:
  int axis_;
  Cartesian<Scalar, 6> all_ = Cartesian<Scalar, 6>::Zero();
};

}  // namespace ntrfc::hal
