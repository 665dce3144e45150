// The laboratory setting the benchmarks and the precision tests share: the Merlin MR6500 with
// an L-shaped tool offset (the paper's peg holder, {T} 0.2 m back, 0.08 m across and 0.02 m up
// from the flange, turned 0.2/-0.1/0.4 rad) carrying a 1.2 kg payload 0.08 m along the sensor's
// Z. Data, not configuration: a board reads its own from its config file.
#pragma once

#include "ntrfc/robots.hpp"
#include "ntrfc/serial_chain_kinematics.hpp"

namespace ntrfc {

template <class S>
typename SerialChainKinematics<S, 6>::Config merlin_lab_config() {
  typename SerialChainKinematics<S, 6>::Config c;
  c.chain = merlin_mr6500<S>();
  c.T_F_T = from_xyz_rpy<S>(Vec3<S>(S(-0.2), S(0.08), S(0.02)), Vec3<S>(S(0.2), S(-0.1), S(0.4)));
  c.payload_mass_kg = S(1.2);
  c.payload_com_S = Vec3<S>(S(0), S(0), S(0.08));
  return c;
}

}  // namespace ntrfc
