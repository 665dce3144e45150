// Continuous ("shrinking") wrench deadband.
//
//   out = 0                    for |w| <= d
//   out = w - sign(w) * d      for |w| >  d
//
// The output is continuous in w (no jump of size d at the threshold, unlike a hard
// deadband that passes w unchanged once |w| > d), and its slope is 1 outside the band.
#pragma once

#include "ntrfc/types.hpp"

namespace ntrfc {

/// Shrinking deadband of one component; `width` >= 0 is the half-width of the band.
template <class Scalar>
Scalar shrink_deadband(Scalar w, Scalar width) {
  if (w > width) return w - width;
  if (w < -width) return w + width;
  return Scalar(0);
}

/// Shrinking deadband applied per component, each with its own half-width.
template <class Scalar, int N>
Vec<Scalar, N> shrink_deadband(const Vec<Scalar, N>& w, const Vec<Scalar, N>& width) {
  Vec<Scalar, N> out;
  for (int i = 0; i < N; ++i) out(i) = shrink_deadband(w(i), width(i));
  return out;
}

}  // namespace ntrfc
