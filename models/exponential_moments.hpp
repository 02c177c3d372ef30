#pragma once
// Moments of the exponential kernel, eps_n(x) = ∫_0^1 t^n e^{-x t} dt for n = 0, 1, 2 and
// x >= 0, evaluated without cancellation: a Taylor polynomial (Horner, precomputed
// coefficients) below x = 1, the upward recurrence above, where it is stable. They are the
// building blocks of the depth-space solver's closed forms, so they must be cheap.

#include <array>
#include <cmath>

namespace gi::models {

namespace detail {
// c[n][k] = (-1)^k / (k! (n + k + 1)): eps_n(x) = sum_k c[n][k] x^k. 20 terms reach 1e-20
// at x = 1.
consteval std::array<std::array<double, 20>, 3> moment_series() {
  std::array<std::array<double, 20>, 3> c{};
  for (int n = 0; n < 3; ++n) {
    double factorial = 1.0;
    for (int k = 0; k < 20; ++k) {
      if (k > 0) factorial *= k;
      c[n][k] = ((k % 2) ? -1.0 : 1.0) / (factorial * (n + k + 1));
    }
  }
  return c;
}
inline constexpr auto moment_coefficients = moment_series();

template <int Terms>
inline double horner(const std::array<double, 20>& c, double x) {
  double s = c[Terms - 1];
  for (int k = Terms - 2; k >= 0; --k) s = s * x + c[k];
  return s;
}
}  // namespace detail

struct ExponentialMoments {
  double eps0, eps1, eps2;
};

inline ExponentialMoments exponential_moments(double x) {
  using detail::horner;
  using detail::moment_coefficients;
  if (x < 0.125) {  // 11 terms: 0.125^11 / 11! < 1e-18
    return {horner<11>(moment_coefficients[0], x), horner<11>(moment_coefficients[1], x),
            horner<11>(moment_coefficients[2], x)};
  }
  if (x < 1.0) {
    return {horner<20>(moment_coefficients[0], x), horner<20>(moment_coefficients[1], x),
            horner<20>(moment_coefficients[2], x)};
  }
  const double e = std::exp(-x);
  const double eps0 = (1.0 - e) / x;  // no cancellation: e <= 1/e here
  const double eps1 = (eps0 - e) / x;
  const double eps2 = (2.0 * eps1 - e) / x;
  return {eps0, eps1, eps2};
}

// e^{-aΔ} and ∫_0^Δ e^{-a r} dr = Δ eps_0(aΔ) together, a >= 0, Δ >= 0. Below aΔ = 1 both come
// from one polynomial, eps_0 (e^{-x} = 1 - x eps_0(x) loses nothing there, e^{-x} >= 1/e),
// instead of an exp and an expm1: the depth-space solver needs the pair at every u(z).
struct Decay {
  double factor;  // e^{-aΔ}
  double length;  // ∫_0^Δ e^{-a r} dr, m
};
inline Decay decay(double a, double delta) {
  using detail::horner;
  using detail::moment_coefficients;
  const double x = a * delta;
  if (x < 1.0) {
    const double eps0 =
        x < 0.125 ? horner<11>(moment_coefficients[0], x) : horner<20>(moment_coefficients[0], x);
    return {1.0 - x * eps0, delta * eps0};
  }
  const double e = std::exp(-x);
  return {e, (1.0 - e) / a};  // no cancellation: e <= 1/e here
}

}  // namespace gi::models
