#pragma once
// Moments of the exponential kernel, eps_n(x) = ∫_0^1 t^n e^{-x t} dt for n = 0, 1, 2 and
// x >= 0, evaluated without cancellation (series for small x, recurrence for large x).
// The depth-space solver builds its closed forms from them.

#include <array>
#include <cmath>

namespace gi::models {

inline std::array<double, 3> exponential_moments(double x) {
  if (x < 1.0) {
    // eps_n(x) = sum_k (-x)^k / (k! (n + k + 1)); 22 terms reach 1e-21 at x = 1.
    std::array<double, 3> eps{0.0, 0.0, 0.0};
    double term = 1.0;  // (-x)^k / k!
    for (int k = 0; k < 22; ++k) {
      for (int n = 0; n < 3; ++n) eps[n] += term / static_cast<double>(n + k + 1);
      term *= -x / static_cast<double>(k + 1);
    }
    return eps;
  }
  const double e = std::exp(-x);
  const double eps0 = -std::expm1(-x) / x;
  const double eps1 = (eps0 - e) / x;
  const double eps2 = (2.0 * eps1 - e) / x;
  return {eps0, eps1, eps2};
}

// ∫_0^Δ e^{-a r} dr = Δ eps_0(aΔ), exact also for a = 0.
inline double decayed_length(double a, double delta) {
  return delta * exponential_moments(a * delta)[0];
}

}  // namespace gi::models
