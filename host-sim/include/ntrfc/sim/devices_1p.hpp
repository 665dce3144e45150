// The 1P host-sim board's drivers: the HAL's mock hardware for the 1P device
// (hal/mock/plant_1p_devices.hpp) on host-sim's plant. The controller reaches the plant only
// through these, exactly as a real board reaches its amplifiers and sensor.
#pragma once

#include "ntrfc/hal/mock/plant_1p_devices.hpp"
#include "ntrfc/sim/plant_1p.hpp"

namespace ntrfc::sim {

using hal::mock::rate_profile;
using hal::mock::RateProfile;

template <class Scalar>
using ScriptedMaster1P = hal::mock::ScriptedMaster1P<Scalar>;
template <class Scalar>
using PlantForceSensor1P = hal::mock::PlantForceSensor1P<Scalar, Plant1P>;
template <class Scalar>
using PlantEffortAmps1P = hal::mock::PlantEffortAmps1P<Scalar, Plant1P>;

}  // namespace ntrfc::sim
