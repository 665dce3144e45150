// sin and cos of one angle together, without libm: Cody-Waite reduction by pi/2 and the fdlibm
// minimax kernels on [-pi/4, pi/4]. Fixed work (no loops), the same code on every target.
//   double: |error| <= 4e-16 for |x| <= 100 rad (tested against libm)
//   float:  |error| <= 2e-7  for |x| <= 100 rad
// Joint angles of an arm are a few radians; the reduction loses accuracy only for |x| >~ 1e5.
#pragma once

namespace ntrfc {

namespace detail {
template <class Scalar>
int round_to_int(Scalar x) {
  return static_cast<int>(x < Scalar(0) ? x - Scalar(0.5) : x + Scalar(0.5));
}
// Returns (sin r, cos r) of the quadrant-reduced r rotated back by n quarter turns.
template <class Scalar>
void quadrant(int n, Scalar s, Scalar c, Scalar& sin_out, Scalar& cos_out) {
  switch (n & 3) {
    case 0: sin_out = s; cos_out = c; break;
    case 1: sin_out = c; cos_out = -s; break;
    case 2: sin_out = -s; cos_out = -c; break;
    default: sin_out = -c; cos_out = s; break;
  }
}
}  // namespace detail

inline void sincos(double x, double& s, double& c) {
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kPio2Hi = 1.57079632673412561417e+00;  // first 33 bits of pi/2
  constexpr double kPio2Lo = 6.07710050650619224932e-11;  // pi/2 - kPio2Hi
  const int n = detail::round_to_int(x * kTwoOverPi);
  const double r = (x - n * kPio2Hi) - n * kPio2Lo;
  const double z = r * r;
  const double sr = r + r * z *
                            (-1.66666666666666324348e-01 +
                             z * (8.33333333332248946124e-03 +
                                  z * (-1.98412698298579493134e-04 +
                                       z * (2.75573137070700676789e-06 +
                                            z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)))));
  const double cr = 1.0 - 0.5 * z +
                    z * z *
                        (4.16666666666666019037e-02 +
                         z * (-1.38888888888741095749e-03 +
                              z * (2.48015872894767294178e-05 +
                                   z * (-2.75573143513906633035e-07 +
                                        z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
  detail::quadrant(n, sr, cr, s, c);
}

inline void sincos(float x, float& s, float& c) {
  constexpr float kTwoOverPi = 0.636619772f;
  constexpr float kPio2Hi = 1.5703125f;               // exact in 8 bits
  constexpr float kPio2Lo = 4.83826794897e-4f;        // pi/2 - kPio2Hi
  const int n = detail::round_to_int(x * kTwoOverPi);
  const float nf = static_cast<float>(n);
  const float r = (x - nf * kPio2Hi) - nf * kPio2Lo;
  const float z = r * r;
  const float sr = r + r * z * (-1.66666666e-01f + z * (8.33333310e-03f + z * (-1.98412701e-04f + z * 2.75573142e-06f)));
  const float cr = 1.0f - 0.5f * z + z * z * (4.16666642e-02f + z * (-1.38888881e-03f + z * 2.48015868e-05f));
  detail::quadrant(n, sr, cr, s, c);
}

}  // namespace ntrfc
