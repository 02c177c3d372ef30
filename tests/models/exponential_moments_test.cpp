#include "models/exponential_moments.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iterator>
#include <vector>

namespace gi::models {
namespace {

// References in long double (64-bit mantissa on x86-64): e^{-x}, and eps_n(x) = ∫_0^1 t^n e^{-xt}
// dt by its series below x = 2 (alternating, terms < 1, summed in long double) and by the
// closed forms above, where they do not cancel.
long double moment_reference(int n, long double x) {
  if (x < 2.0L) {
    long double sum = 0.0L, term = 1.0L;  // term = (-x)^k / k!
    for (int k = 0; k < 60; ++k) {
      sum += term / static_cast<long double>(n + k + 1);
      term *= -x / static_cast<long double>(k + 1);
    }
    return sum;
  }
  const long double e = std::exp(-x);
  const long double e0 = (1.0L - e) / x, e1 = (e0 - e) / x;
  return n == 0 ? e0 : n == 1 ? e1 : (2.0L * e1 - e) / x;
}

constexpr double xs[] = {0.0,   1e-12, 1e-6,  0.01, 0.1249, 0.125, 0.3,  0.5,  0.77,
                         0.999, 1.0,   1.001, 1.7,  3.0,    7.5,   20.0, 200.0};

// Every series range (about 0 below 0.125, about 0.3125 and 0.75 up to 1) and the recurrence
// above: the listed points, their edges, and a sweep of [0, 3] in steps of 0.01.
std::vector<double> sample_points() {
  std::vector<double> out(std::begin(xs), std::end(xs));
  for (double edge : {0.125, 0.5, 1.0}) {
    out.push_back(std::nextafter(edge, 0.0));
    out.push_back(edge);
  }
  for (int k = 0; k <= 300; ++k) out.push_back(0.01 * k);
  return out;
}

// The series below x = 1 to 2 ulp; the upward recurrence above to 10 (eps2 = (2 eps1 - e^{-x})/x
// cancels about threefold just above x = 1, on top of eps1's own rounding).
TEST(ExponentialMoments, AgreeWithLongDoubleSeriesToAFewUlp) {
  for (double x : sample_points()) {
    const auto m = exponential_moments(x);
    const double got[3] = {m.eps0, m.eps1, m.eps2};
    const double tolerance = x < 1.0 ? 4e-16 : 2e-15;
    for (int n = 0; n < 3; ++n) {
      const double ref = static_cast<double>(moment_reference(n, x));
      EXPECT_NEAR(got[n], ref, tolerance * ref) << "eps" << n << "(" << x << ")";
    }
  }
}

// decay(a, Δ) gives e^{-aΔ} and ∫_0^Δ e^{-ar} dr = Δ eps0(aΔ) together; below aΔ = 1 both come
// from the eps0 polynomial (e^{-x} = 1 - x eps0), above from exp. Both to a few ulp, at the
// switch too, and exact for a = 0. The bounds: eps0 to 2 ulp; 1 - x eps0 then errs by at most
// (1/2 + 2.5 (1 - e^{-x})) ulp(1), below 1e-15 of e^{-x} >= 1/e; Δ eps0 adds one rounding.
TEST(ExponentialMoments, DecayFactorAndLengthMatchExpAndExpm1) {
  for (double a : {0.0, 1e-3, 0.7, 63.0, 1e4}) {
    for (double x : xs) {
      const double delta = a > 0.0 ? x / a : x;
      const Decay d = decay(a, delta);
      const long double ax =
          a * delta;  // the argument as the code forms it (exp amplifies its rounding by x)
      const double factor = static_cast<double>(std::exp(-ax));
      const double length = a > 0.0 ? static_cast<double>(-std::expm1(-ax) / a) : delta;
      EXPECT_NEAR(d.factor, factor, 1e-15 * factor) << "a = " << a << ", delta = " << delta;
      EXPECT_NEAR(d.length, length, 8e-16 * length) << "a = " << a << ", delta = " << delta;
    }
  }
  const Decay zero = decay(0.0, 0.25);
  EXPECT_EQ(zero.factor, 1.0);
  EXPECT_EQ(zero.length, 0.25);
}

}  // namespace
}  // namespace gi::models
