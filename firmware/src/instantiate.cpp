// Explicit instantiations of the firmware core for the scalars it ships with. Compiling this
// file under the firmware's flags (-Wall -Wextra -Wconversion -Wshadow -Werror -fno-exceptions
// -fno-rtti) is what proves the headers are warning-free for float and double.
#include "ntrfc/controller.hpp"
#include "ntrfc/deadband.hpp"
#include "ntrfc/fixed.hpp"
#include "ntrfc/fma.hpp"
#include "ntrfc/identity_kinematics.hpp"
#include "ntrfc/joint_servo.hpp"
#include "ntrfc/ntrfc_law.hpp"

namespace ntrfc {

// The 1P device: one Cartesian axis, one prismatic joint.
template class NtrfcController<float, IdentityKinematics<float, 1>>;
template class NtrfcController<double, IdentityKinematics<double, 1>>;
template class NtrfcController<Q20, IdentityKinematics<Q20, 1>>;  // fixed point (fixed.hpp)
template class NtrfcController<Q16, IdentityKinematics<Q16, 1>>;
// Six decoupled axes: the same law and tick at full Cartesian size.
template class NtrfcController<float, IdentityKinematics<float, 6>>;
template class NtrfcController<double, IdentityKinematics<double, 6>>;

template class WrenchConditioner<float, 6>;
template class WrenchConditioner<double, 6>;
template class WrenchConditioner<Q20, 6>;
template NtrfcRates<float, 6> ntrfc_law(const NtrfcLawParams<float, 6>&, const Cartesian<float, 6>&,
                                        const Cartesian<float, 6>&);
template NtrfcRates<double, 6> ntrfc_law(const NtrfcLawParams<double, 6>&,
                                         const Cartesian<double, 6>&, const Cartesian<double, 6>&);

}  // namespace ntrfc

#include "ntrfc/resolved_rate.hpp"
#include "ntrfc/arms.hpp"
#include "ntrfc/robots.hpp"
#include "ntrfc/serial_chain.hpp"
#include "ntrfc/serial_chain_kinematics.hpp"

namespace ntrfc {

template Transform<float> forward_kinematics(const ChainModel<float, 6>&, const Joints<float, 6>&);
template Transform<double> forward_kinematics(const ChainModel<double, 6>&, const Joints<double, 6>&);
template Transform<float> forward_kinematics(const ChainModel<float, 7>&, const Joints<float, 7>&);
template Transform<double> forward_kinematics(const ChainModel<double, 7>&, const Joints<double, 7>&);
template Transform<float> jacobian_base(const ChainModel<float, 6>&, const Joints<float, 6>&,
                                        const Transform<float>&, Jacobian<float, 6>&);
template Transform<double> jacobian_base(const ChainModel<double, 6>&, const Joints<double, 6>&,
                                         const Transform<double>&, Jacobian<double, 6>&);
template Transform<float> jacobian_base(const ChainModel<float, 7>&, const Joints<float, 7>&,
                                        const Transform<float>&, Jacobian<float, 7>&);
template Transform<double> jacobian_base(const ChainModel<double, 7>&, const Joints<double, 7>&,
                                         const Transform<double>&, Jacobian<double, 7>&);
template ChainModel<float, 6> puma560<float>();
template ChainModel<double, 6> puma560<double>();
template ChainModel<float, 6> merlin_mr6500<float>();
template ChainModel<double, 6> merlin_mr6500<double>();
// The arm registry under the firmware's flags.
template ChainModel<float, 6> ArmDescription::chain_as<float, 6>() const;
template ChainModel<double, 7> ArmDescription::chain_as<double, 7>() const;
const ArmDescription* (*const kFindArm)(const char*) = &find_arm;
// The 6-dof controller: the same NtrfcController with the serial-chain kinematics policy.
template class NtrfcController<float, SerialChainKinematics<float, 6>>;
template class NtrfcController<double, SerialChainKinematics<double, 6>>;
template class NtrfcController<float, SerialChainKinematics<float, 7>>;
template class NtrfcController<double, SerialChainKinematics<double, 7>>;
template class ResolvedRate<float, 6>;
template class ResolvedRate<double, 6>;
template class ResolvedRate<float, 7>;
template class ResolvedRate<double, 7>;

}  // namespace ntrfc
