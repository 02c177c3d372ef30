#include "models/quadrature.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace gi::models {
namespace {

TEST(Quadrature, KronrodRuleIsExactForPolynomialsUpToDegree22) {
  for (int n = 0; n <= 22; ++n) {
    const auto r =
        integrate_adaptive([n](double x) { return std::pow(x, n); }, 0.0, 2.0, 1e-15, 0.0, 1);
    EXPECT_NEAR(r.value, std::pow(2.0, n + 1) / (n + 1), 1e-13 * std::pow(2.0, n + 1)) << n;
  }
}

TEST(Quadrature, SmoothAndPeakedIntegrands) {
  const auto s = integrate_adaptive([](double x) { return std::sin(x); }, 0.0, std::numbers::pi);
  EXPECT_NEAR(s.value, 2.0, 1e-13);
  // A sharp exponential boundary layer needs bisection towards x = 1.
  const double a = 1e4;
  const auto e = integrate_adaptive([a](double x) { return std::exp(-a * (1.0 - x)); }, 0.0, 1.0);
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
