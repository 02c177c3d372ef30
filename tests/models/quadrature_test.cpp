#include "models/quadrature.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace gi::models {
namespace {

// The 21-point Gauss–Kronrod rule integrates polynomials up to degree 3·10 + 1 = 31 exactly;
// degree 32 is the first it misses.
TEST(Quadrature, KronrodRuleIsExactForPolynomialsUpToDegree31) {
  for (int n = 0; n <= 31; ++n) {
    const auto r =
        integrate_adaptive([n](double x) { return std::pow(x, n); }, 0.0, 2.0, 1e-15, 0.0, 1);
    EXPECT_NEAR(r.value, std::pow(2.0, n + 1) / (n + 1), 1e-13 * std::pow(2.0, n + 1)) << n;
  }
  // x^32 on [-1, 1]: the rule's error is of order 1e-10 of the integral, far above rounding.
  const auto r =
      integrate_adaptive([](double x) { return std::pow(x, 32); }, -1.0, 1.0, 1e-15, 0.0, 1);
  EXPECT_GT(std::abs(r.value - 2.0 / 33.0), 1e-14);
}

TEST(Quadrature, SmoothAndPeakedIntegrands) {
  const auto s = integrate_adaptive([](double x) { return std::sin(x); }, 0.0, std::numbers::pi);
  EXPECT_NEAR(s.value, 2.0, 1e-13);
  // A sharp exponential boundary layer needs bisection towards x = 1.
  const double a = 1e4;
  // Asked for 1e-14: the error estimate is QUADPACK's heuristic, not a bound (at the default
  // 1e-13 the 21-point rule stopped at 1.5e-13), so the 1e-13 check asks for a margin.
  const auto e = integrate_adaptive([a](double x) { return std::exp(-a * (1.0 - x)); }, 0.0, 1.0,
                                    1e-14, 0.0, 256);
  EXPECT_TRUE(e.converged);
  EXPECT_NEAR(e.value, -std::expm1(-a) / a, 1e-13 / a);
}

TEST(Quadrature, InverseSquareRootSingularityAfterSubstitution) {
  // ∫_0^1 dz / sqrt(1 - z) = 2 with z = s^2 (3 - 2 s).
  auto integrand = [](double s) {
    const double z = s * s * (3.0 - 2.0 * s);
    return 6.0 * s * (1.0 - s) / std::sqrt(1.0 - z);
  };
  EXPECT_NEAR(integrate_adaptive(integrand, 0.0, 1.0).value, 2.0, 1e-12);
}

}  // namespace
}  // namespace gi::models
