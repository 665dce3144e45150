// Comparing the firmware's transforms with Orocos KDL's frames (the KDL cross-checks).
#pragma once

#include <algorithm>
#include <cmath>

#include <kdl/frames.hpp>

#include "ntrfc/rigid.hpp"

namespace ntrfc::test {

/// The largest difference of any rotation element or position coordinate.
inline double frame_error(const KDL::Frame& a, const Transform<double>& b) {
  double e = 0;
  for (int r = 0; r < 3; ++r) {
    e = std::max(e, std::fabs(a.p(r) - b.p(r)));
    for (int c = 0; c < 3; ++c) e = std::max(e, std::fabs(a.M(r, c) - b.R(r, c)));
  }
  return e;
}

}  // namespace ntrfc::test
