#include "models/quadrature.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <utility>

namespace gi::models {
namespace {

// The 21-point Gauss–Kronrod rule integrates polynomials up to degree 3·10 + 1 = 31 exactly,
// Patterson's 43-point extension up to 3·21 + 1 = 64, the 87-point one up to 3·43 + 1 = 130.
// Each is checked on every monomial on [0, 2] up to its degree, and on [-1, 1] with the squared
// Legendre polynomials P_n² (∫ = 2 / (2n + 1)): the one of the first even degree above the rule's
// must be missed a hundred times above that check (P_66² by 7e-10 with 87 points), or the rule
// is not the one claimed.
double rule(int points, const std::function<double(double)>& f, double a, double b) {
  if (points == 21) {
    double value = 0.0, error = 0.0;
    detail::kronrod21(f, a, b, value, error);
    return value;
  }
  const auto r = detail::progressive_rule(f, a, b, -1.0, -1.0, points);  // no early stop
  EXPECT_EQ(r.evaluations, points);
  return r.value;
}

class RuleDegree : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(RuleDegree, ExactUpToItsDegreeAndNotBeyond) {
  const auto [points, degree] = GetParam();
  for (int n = 0; n <= degree; ++n) {
    const double exact = std::pow(2.0, n + 1) / (n + 1);
    EXPECT_NEAR(rule(
                    points, [n](double x) { return std::pow(x, n); }, 0.0, 2.0),
                exact, 1e-13 * exact)
        << "x^" << n << ", " << points << " points";
  }
  for (int n = 0; 2 * n <= degree + 2; ++n) {
    const double exact = 2.0 / (2 * n + 1);
    const double value = rule(
        points, [n](double x) { return std::pow(std::legendre(unsigned(n), x), 2); }, -1.0, 1.0);
    if (2 * n <= degree)
      EXPECT_NEAR(value, exact, 1e-13) << "P_" << n << "^2, " << points << " points";
    else
      EXPECT_GT(std::abs(value - exact), 1e-11) << "P_" << n << "^2, " << points << " points";
  }
}

INSTANTIATE_TEST_SUITE_P(KronrodAndPatterson, RuleDegree,
                         ::testing::Values(std::pair{21, 31}, std::pair{43, 64},
                                           std::pair{87, 130}));

// A smooth integrand the 21-point rule resolves but cannot vouch for: the extensions finish it
// on the one interval, cheaper than a bisection (21 + 42 evaluations).
TEST(Quadrature, SmoothIntegrandEndsInTheExtensionsWithoutBisection) {
  const auto r = integrate_adaptive([](double x) { return std::exp(x) * std::cos(12.0 * x); }, -1.0,
                                    1.0, 1e-12, 0.0, 64);
  // ∫ e^x cos(kx) = e^x (cos kx + k sin kx) / (1 + k²)
  auto antiderivative = [](double x) {
    return std::exp(x) * (std::cos(12.0 * x) + 12.0 * std::sin(12.0 * x)) / 145.0;
  };
  EXPECT_NEAR(r.value, antiderivative(1.0) - antiderivative(-1.0), 1e-14);
  EXPECT_TRUE(r.evaluations == 43 || r.evaluations == 87) << r.evaluations;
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
