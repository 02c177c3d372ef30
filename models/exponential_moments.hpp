#pragma once
// Moments of the exponential kernel, eps_n(x) = ∫_0^1 t^n e^{-x t} dt for n = 0, 1, 2 and
// x >= 0, evaluated without cancellation: Taylor polynomials (Horner, coefficients computed at
// compile time, about 0 below x = 0.125 and about 0.3125 and 0.75 up to x = 1), the upward
// recurrence above, where it is stable. They are the building blocks of the depth-space
// solver's closed forms, so they must be cheap.

#include <array>
#include <cmath>

namespace gi::models {

namespace detail {
// c[n][k] = (-1)^k / (k! (n + k + 1)): eps_n(x) = sum_k c[n][k] x^k. 11 terms reach 1e-18
// below x = 0.125.
consteval std::array<std::array<double, 11>, 3> moment_series() {
  std::array<std::array<double, 11>, 3> c{};
  for (int n = 0; n < 3; ++n) {
    double factorial = 1.0;
    for (int k = 0; k < 11; ++k) {
      if (k > 0) factorial *= k;
      c[n][k] = ((k % 2) ? -1.0 : 1.0) / (factorial * (n + k + 1));
    }
  }
  return c;
}
inline constexpr auto moment_coefficients = moment_series();

// eps_m(x) by its alternating series, for the coefficients below (x < 1: every term < 1).
consteval double moment_by_series(int m, double x) {
  double sum = 0.0, term = 1.0;  // (-x)^j / j!
  for (int j = 0; j < 40; ++j) {
    sum += term / (m + j + 1);
    term *= -x / (j + 1);
  }
  return sum;
}

// The Taylor series about a centre x0: eps_n(x0 + y) = sum_k (-y)^k / k! eps_{n+k}(x0), so that
// on [0.125, 1) a dozen terms do what the series about 0 needs 20 for.
template <int Terms>
struct ShiftedSeries {
  double centre;
  std::array<std::array<double, Terms>, 3> c;
};
template <int Terms>
consteval ShiftedSeries<Terms> shifted_series(double centre) {
  ShiftedSeries<Terms> s{centre, {}};
  for (int n = 0; n < 3; ++n) {
    double factorial = 1.0;
    for (int k = 0; k < Terms; ++k) {
      if (k > 0) factorial *= k;
      s.c[n][k] = ((k % 2) ? -1.0 : 1.0) / factorial * moment_by_series(n + k, centre);
    }
  }
  return s;
}
// [0.125, 0.5) about 0.3125: |y| <= 0.1875, 0.1875^12 / 12! < 1e-17. [0.5, 1) about 0.75:
// |y| <= 0.25, 0.25^13 / 13! < 1e-17.
inline constexpr auto moments_low = shifted_series<12>(0.3125);
inline constexpr auto moments_high = shifted_series<13>(0.75);

template <std::size_t Terms>
inline double horner(const std::array<double, Terms>& c, double x) {
  double s = c[Terms - 1];
  for (int k = static_cast<int>(Terms) - 2; k >= 0; --k) s = s * x + c[k];
  return s;
}

// eps_n(x) for x < 1 by the series that serves x.
inline double small_moment(int n, double x) {
  if (x < 0.125) return horner(moment_coefficients[n], x);
  if (x < 0.5) return horner(moments_low.c[n], x - moments_low.centre);
  return horner(moments_high.c[n], x - moments_high.centre);
}
}  // namespace detail

struct ExponentialMoments {
  double eps0, eps1, eps2;
};

inline ExponentialMoments exponential_moments(double x) {
  if (x < 1.0) {
    using detail::small_moment;
    return {small_moment(0, x), small_moment(1, x), small_moment(2, x)};
  }
  const double e = std::exp(-x);
  const double eps0 = (1.0 - e) / x;  // no cancellation: e <= 1/e here
  const double eps1 = (eps0 - e) / x;
  const double eps2 = (2.0 * eps1 - e) / x;
  return {eps0, eps1, eps2};
}

// e^{-aΔ} and ∫_0^Δ e^{-a r} dr = Δ eps_0(aΔ) together, a >= 0, Δ >= 0. Below aΔ = 1 both come
// from one polynomial, eps_0 (e^{-x} = 1 - x eps_0(x) loses nothing there, e^{-x} >= 1/e),
// instead of an exp and an expm1: the depth-space solver needs the pair at every u(z), and the
// exponential form's closed form needs it over its interval.
struct Decay {
  double factor;  // e^{-aΔ}
  double length;  // ∫_0^Δ e^{-a r} dr, m
};
inline Decay decay(double a, double delta) {
  const double x = a * delta;
  if (x < 1.0) {
    const double eps0 = detail::small_moment(0, x);
    return {1.0 - x * eps0, delta * eps0};
  }
  const double e = std::exp(-x);
  return {e, (1.0 - e) / a};  // no cancellation: e <= 1/e here
}

}  // namespace gi::models
