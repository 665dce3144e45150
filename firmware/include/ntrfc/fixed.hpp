// A saturating fixed-point scalar for the firmware core: Q(31-F).F on int32, 64-bit
// intermediates, round to nearest, explicit conversions only.
//
//   Fixed<F>   value = raw / 2^F      range [-2^(31-F), 2^(31-F) - 2^-F]   resolution 2^-F
//
// Every result that does not fit saturates to the range and increments one overflow counter
// (fixed_overflows(), shared by all F, one per thread on a hosted build); division by zero
// saturates and counts too. The controller counts the saturations of each of its steps from it
// (SaturationCounter, NtrfcOutputs::saturations) and the supervisor stops the arm on one. There
// is no NaN: is_finite() is always true, and a saturation is the fault signal instead. Usable as an Eigen scalar (NumTraits below) for the fixed-size vectors
// of the core. No heap, no exceptions, constant-time operations.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "ntrfc/types.hpp"

namespace ntrfc {

/// Saturations since start (or the last reset_fixed_overflows()) over every Fixed<F>, counted per
/// thread where there are threads (the tuner runs scenarios on several at once): each thread's
/// controllers see their own. On bare metal (one thread of control) a plain counter.
inline std::uint32_t& fixed_overflows() {
#if defined(__linux__) || defined(__APPLE__)
  thread_local std::uint32_t count = 0;
#else
  static std::uint32_t count = 0;
#endif
  return count;
}
inline void reset_fixed_overflows() { fixed_overflows() = 0; }

template <int F>
class Fixed {
  static_assert(F >= 1 && F <= 30, "Fixed<F>: 1 <= F <= 30 fraction bits");

 public:
  static constexpr int kFractionBits = F;
  static constexpr std::int64_t kOne = std::int64_t{1} << F;

  constexpr Fixed() = default;
  explicit Fixed(double v) : raw_(from_wide_double(v * static_cast<double>(kOne))) {}
  /// From float in float arithmetic (no double: the M4F's FPU is single precision).
  explicit Fixed(float v) : raw_(from_wide_float(v * static_cast<float>(kOne))) {}
  explicit Fixed(int v) : raw_(saturate(static_cast<std::int64_t>(v) * kOne)) {}
  explicit Fixed(long v) : raw_(saturate(static_cast<std::int64_t>(v) * kOne)) {}

  static constexpr Fixed from_raw(std::int32_t r) {
    Fixed x;
    x.raw_ = r;
    return x;
  }
  constexpr std::int32_t raw() const { return raw_; }

  explicit constexpr operator double() const { return static_cast<double>(raw_) / static_cast<double>(kOne); }
  explicit constexpr operator float() const { return static_cast<float>(raw_) * (1.0f / static_cast<float>(kOne)); }

  static constexpr Fixed max() { return from_raw(std::numeric_limits<std::int32_t>::max()); }
  static constexpr Fixed lowest() { return from_raw(std::numeric_limits<std::int32_t>::min()); }
  static constexpr Fixed epsilon() { return from_raw(1); }

  friend Fixed operator+(Fixed a, Fixed b) { return from_raw(saturate(std::int64_t{a.raw_} + b.raw_)); }
  friend Fixed operator-(Fixed a, Fixed b) { return from_raw(saturate(std::int64_t{a.raw_} - b.raw_)); }
  friend Fixed operator-(Fixed a) { return from_raw(saturate(-std::int64_t{a.raw_})); }
  friend Fixed operator+(Fixed a) { return a; }
  friend Fixed operator*(Fixed a, Fixed b) {
    const std::int64_t p = std::int64_t{a.raw_} * b.raw_;  // fits: |p| <= 2^62
    return from_raw(saturate(round_shift(p, F)));
  }
  friend Fixed operator/(Fixed a, Fixed b) {
    if (b.raw_ == 0) {
      ++fixed_overflows();
      return a.raw_ < 0 ? lowest() : max();
    }
    // (a << F) / b, rounded to nearest; |a << F| < 2^61.
    const std::int64_t n = std::int64_t{a.raw_} * kOne;
    const std::int64_t d = b.raw_;
    std::int64_t q = n / d;
    const std::int64_t r = n % d;
    const std::int64_t ar = r < 0 ? -r : r, ad = d < 0 ? -d : d;
    if (2 * ar >= ad) q += ((n < 0) != (d < 0)) ? -1 : 1;
    return from_raw(saturate(q));
  }
  Fixed& operator+=(Fixed b) { return *this = *this + b; }
  Fixed& operator-=(Fixed b) { return *this = *this - b; }
  Fixed& operator*=(Fixed b) { return *this = *this * b; }
  Fixed& operator/=(Fixed b) { return *this = *this / b; }

  friend constexpr bool operator==(Fixed a, Fixed b) { return a.raw_ == b.raw_; }
  friend constexpr bool operator!=(Fixed a, Fixed b) { return a.raw_ != b.raw_; }
  friend constexpr bool operator<(Fixed a, Fixed b) { return a.raw_ < b.raw_; }
  friend constexpr bool operator>(Fixed a, Fixed b) { return a.raw_ > b.raw_; }
  friend constexpr bool operator<=(Fixed a, Fixed b) { return a.raw_ <= b.raw_; }
  friend constexpr bool operator>=(Fixed a, Fixed b) { return a.raw_ >= b.raw_; }

 private:
  static std::int32_t saturate(std::int64_t v) {
    if (v > std::numeric_limits<std::int32_t>::max()) {
      ++fixed_overflows();
      return std::numeric_limits<std::int32_t>::max();
    }
    if (v < std::numeric_limits<std::int32_t>::min()) {
      ++fixed_overflows();
      return std::numeric_limits<std::int32_t>::min();
    }
    return static_cast<std::int32_t>(v);
  }
  /// v / 2^s rounded to nearest, ties away from zero.
  static constexpr std::int64_t round_shift(std::int64_t v, int s) {
    const std::int64_t half = std::int64_t{1} << (s - 1);
    return v >= 0 ? (v + half) >> s : -((-v + half) >> s);
  }
  static std::int32_t from_wide_float(float scaled) {
    if (!(scaled == scaled)) {
      ++fixed_overflows();
      return 0;
    }
    if (scaled >= 2147483520.0f) return saturate(std::int64_t{1} << 40);  // the largest float below 2^31
    if (scaled <= -2147483648.0f) return saturate(-(std::int64_t{1} << 40));
    return static_cast<std::int32_t>(scaled < 0 ? scaled - 0.5f : scaled + 0.5f);
  }
  static std::int32_t from_wide_double(double scaled) {
    if (!(scaled == scaled)) {  // NaN: there is no fixed-point NaN; count it and read 0
      ++fixed_overflows();
      return 0;
    }
    if (scaled >= 2147483647.0) return saturate(std::int64_t{1} << 40);
    if (scaled <= -2147483648.0) return saturate(-(std::int64_t{1} << 40));
    return static_cast<std::int32_t>(scaled < 0 ? scaled - 0.5 : scaled + 0.5);
  }

  std::int32_t raw_ = 0;
};

template <int F>
inline bool is_finite(Fixed<F>) { return true; }
template <int F>
inline Fixed<F> abs(Fixed<F> x) { return x < Fixed<F>() ? -x : x; }

/// Square root by integer Newton iteration on the 64-bit value (bounded: at most 64 steps);
/// negative arguments count as an overflow and give 0.
template <int F>
inline Fixed<F> sqrt(Fixed<F> x) {
  if (x.raw() <= 0) {
    if (x.raw() < 0) ++fixed_overflows();
    return Fixed<F>();
  }
  const std::uint64_t n = static_cast<std::uint64_t>(x.raw()) << F;  // sqrt(raw * 2^F) = raw of the result
  std::uint64_t r = n, prev = 0;
  for (int i = 0; i < 64 && r != prev; ++i) {
    prev = r;
    r = (r + n / r) / 2;
  }
  while (r * r > n) --r;
  return Fixed<F>::from_raw(static_cast<std::int32_t>(r));
}

/// sin and cos together: reduction by pi/2 in the fixed format, then the float minimax kernels
/// of sincos.hpp on [-pi/4, pi/4]. Error about 2 resolution steps (2e-6 in Q11.20).
template <int F>
inline void sincos(Fixed<F> x, Fixed<F>& s_out, Fixed<F>& c_out) {
  using Q = Fixed<F>;
  const Q q = x * Q(0.63661977236758134);                                      // x 2/pi
  const std::int32_t n = (q.raw() + (std::int32_t{1} << (F - 1))) >> F;          // nearest quadrant
  const Q r = x - Q(static_cast<int>(n)) * Q(1.5707963267948966);
  const Q z = r * r;
  const Q sr = r + r * z * (Q(-1.66666666e-01) + z * (Q(8.33333310e-03) + z * (Q(-1.98412701e-04) + z * Q(2.75573142e-06))));
  const Q cr = Q(1) - Q(0.5) * z + z * z * (Q(4.16666642e-02) + z * (Q(-1.38888881e-03) + z * Q(2.48015868e-05)));
  switch (n & 3) {
    case 0: s_out = sr; c_out = cr; break;
    case 1: s_out = cr; c_out = -sr; break;
    case 2: s_out = -sr; c_out = -cr; break;
    default: s_out = -cr; c_out = sr; break;
  }
}

/// theta + rate dt with the product's low bits carried in `remainder` (units 2^-2F): over many
/// ticks the integral is exact to one resolution step, where rounding each product would lose
/// every rate below 2^-F / dt (a dead zone of 0.95 mm/s in Q11.20 at 1 kHz).
template <int F, int N>
Vec<Fixed<F>, N> integrate_rate(const Vec<Fixed<F>, N>& theta, const Vec<Fixed<F>, N>& rate, Fixed<F> dt,
                                std::array<std::int64_t, static_cast<std::size_t>(N)>& remainder) {
  Vec<Fixed<F>, N> out;
  for (int i = 0; i < N; ++i) {
    std::int64_t& rem = remainder[static_cast<std::size_t>(i)];
    const std::int64_t total = std::int64_t{rate(i).raw()} * dt.raw() + rem;  // Q(2F); |.| < 2^62
    const std::int64_t step = total >> F;  // floor
    rem = total - step * Fixed<F>::kOne;
    out(i) = theta(i) + Fixed<F>::from_raw(step > 2147483647 ? 2147483647 : step < -2147483647 ? -2147483647
                                                                                                 : static_cast<std::int32_t>(step));
  }
  return out;
}

/// The formats the core runs on: Q11.20 (range +-2048, resolution 9.5e-7) for the 1P loop,
/// the FMA path and the joint servo; Q15.16 for comparison.
using Q20 = Fixed<20>;
using Q16 = Fixed<16>;

template <int F>
struct SaturationCounter<Fixed<F>> {
  static constexpr bool kCounts = true;
  static std::uint32_t read() { return fixed_overflows(); }
};

}  // namespace ntrfc

namespace std {
template <int F>
class numeric_limits<ntrfc::Fixed<F>> {
 public:
  static constexpr bool is_specialized = true;
  static constexpr bool is_signed = true;
  static constexpr bool is_integer = false;
  static constexpr bool is_exact = true;
  static constexpr bool has_infinity = false;
  static constexpr bool has_quiet_NaN = false;
  static constexpr int digits = 31;
  static constexpr int digits10 = 9;
  static constexpr ntrfc::Fixed<F> max() { return ntrfc::Fixed<F>::max(); }
  static constexpr ntrfc::Fixed<F> min() { return ntrfc::Fixed<F>::epsilon(); }
  static constexpr ntrfc::Fixed<F> lowest() { return ntrfc::Fixed<F>::lowest(); }
  static constexpr ntrfc::Fixed<F> epsilon() { return ntrfc::Fixed<F>::epsilon(); }
};
}  // namespace std

namespace Eigen {
template <int F>
struct NumTraits<ntrfc::Fixed<F>> : GenericNumTraits<ntrfc::Fixed<F>> {
  using Real = ntrfc::Fixed<F>;
  using NonInteger = ntrfc::Fixed<F>;
  using Literal = ntrfc::Fixed<F>;
  using Nested = ntrfc::Fixed<F>;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 0, ReadCost = 1, AddCost = 1, MulCost = 3 };
  static inline Real epsilon() { return Real::epsilon(); }
  static inline Real dummy_precision() { return Real::from_raw(16); }
  static inline Real highest() { return Real::max(); }
  static inline Real lowest() { return Real::lowest(); }
  static inline int digits10() { return 9; }
};
}  // namespace Eigen
