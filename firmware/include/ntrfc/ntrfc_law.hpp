// The NTRFC law: force/moment accommodation (FMA) summed with the operator's rate command.
//
//   xdot_F = K_F F_M                   FMA rate, K_F diagonal (m/(N s), rad/(N m s))
//   xdot_M = s xdot_C - xdot_F         summing junction (paper Fig. 2); s the operator-rate
//                                      scaling, per axis (default 1)
//
// One mode and one gain set: nothing here knows whether the arm is in contact. In free motion
// F_M is zero (or masked by the deadband upstream, see fma.hpp) and xdot_M = s xdot_C; in
// contact the loop settles where s xdot_C = K_F F_M, i.e. F_Mss = s xdot_C / K_F (paper Eq. 7-8)
// whatever the environment. The paper recommends setting the force amplification with s and
// the transient with K_F. K_F is negative for stability (paper Eq. 9); a zero entry turns FMA
// off on that axis.
#pragma once

#include "ntrfc/types.hpp"

namespace ntrfc {

template <class Scalar, int NCart>
struct NtrfcLawParams {
  Cartesian<Scalar, NCart> K_F = Cartesian<Scalar, NCart>::Zero();         ///< diagonal of K_F
  Cartesian<Scalar, NCart> rate_scale = Cartesian<Scalar, NCart>::Ones();  ///< operator-rate scaling

  /// K_F <= 0 and rate_scale >= 0 on every axis, all finite.
  bool valid() const {
    if (!all_finite(K_F) || !all_finite(rate_scale)) return false;
    for (int i = 0; i < NCart; ++i) {
      if (K_F(i) > Scalar(0) || rate_scale(i) < Scalar(0)) return false;
    }
    return true;
  }
};

/// The rates the law produces in one step, all twists in {M} at the origin of {M}.
template <class Scalar, int NCart>
struct NtrfcRates {
  Cartesian<Scalar, NCart> xdot_F;  ///< FMA rate K_F F_M
  Cartesian<Scalar, NCart> xdot_M;  ///< resolved-rate input s xdot_C - xdot_F
};

template <class Scalar, int NCart>
NtrfcRates<Scalar, NCart> ntrfc_law(const NtrfcLawParams<Scalar, NCart>& p,
                                    const Cartesian<Scalar, NCart>& xdot_C,
                                    const Cartesian<Scalar, NCart>& F_M) {
  NtrfcRates<Scalar, NCart> r;
  r.xdot_F = p.K_F.cwiseProduct(F_M);
  r.xdot_M = p.rate_scale.cwiseProduct(xdot_C) - r.xdot_F;
  return r;
}

}  // namespace ntrfc
