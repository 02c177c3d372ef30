#include "models/forms/exponential_resistance.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace gi::models {

namespace {
constexpr std::array<ParameterSpec, 2> specs = {
    ParameterSpec{"f_inf", "N", 0.0, std::numeric_limits<double>::infinity(), false,
                  "deep (saturated) resistance", true},
    ParameterSpec{"lambda", "m", 0.0, std::numeric_limits<double>::infinity(), true,
                  "depth over which the resistance saturates"}};

// erfcx(x) = exp(x^2) erfc(x) for x >= 0, to a few ulps: exp(x^2) is evaluated with x^2 split
// exactly into hi + lo (fma), and above x = 26, where erfc underflows, the asymptotic series
// (terms fall by 1/(2x^2) < 1e-3 each, so eight terms are below 1e-20).
double erfcx(double x) {
  if (x < 26.0) {
    const double hi = x * x;
    const double lo = std::fma(x, x, -hi);
    return std::exp(hi) * (1.0 + lo) * std::erfc(x);
  }
  const double w = 1.0 / (2.0 * x * x);
  double term = 1.0, sum = 1.0;
  for (int n = 1; n <= 8; ++n) {
    term *= -(2.0 * n - 1.0) * w;
    sum += term;
  }
  return sum / (x * std::sqrt(std::numbers::pi));
}
}  // namespace

ExponentialResistance::ExponentialResistance(double f_inf, double lambda) : DepthResistance(2) {
  set_parameter("f_inf", f_inf);
  set_parameter("lambda", lambda);
}

std::span<const ParameterSpec> ExponentialResistance::parameter_specs() const {
  return specs;
}

double ExponentialResistance::force(double z) const {
  const double x = z / lambda();
  return -f_inf() * std::expm1(-x * x);  // no cancellation at shallow depth
}

double ExponentialResistance::force_slope(double z) const {
  const double x = z / lambda();
  return 2.0 * f_inf() * x / lambda() * std::exp(-x * x);
}

// ∫ e^{-a(z1-s)} f_inf (1 - e^{-(s/λ)²}) ds = f_inf [(1 - e^{-aL})/a - J],  L = z1 - z0, and
// completing the square (c = aλ/2, x = s/λ - c) gives J = λ√π/2 e^{x1² - (z1/λ)²} [erf x1 - erf
// x0]. The erf difference is written with erfcx on the side where it would cancel, which also keeps
// every exponent <= 0:
//   x0 >= 0:      J = λ√π/2 [e^{-aL - (z0/λ)²} erfcx(x0) - e^{-(z1/λ)²} erfcx(x1)]
//   x1 <= 0:      J = λ√π/2 [e^{-(z1/λ)²} erfcx(-x1) - e^{-aL - (z0/λ)²} erfcx(-x0)]
//   x0 < 0 < x1:  J = λ√π/2 e^{x1² - (z1/λ)²} [erf x1 + erf(-x0)]
double ExponentialResistance::decayed_integral(double a, double z0, double z1) const {
  if (!(z1 > z0)) return 0.0;
  const double lam = lambda(), length = z1 - z0;
  const double c = 0.5 * a * lam;
  const double y0 = z0 / lam, y1 = z1 / lam;
  const double x0 = y0 - c, x1 = y1 - c;
  const double scale = 0.5 * lam * std::sqrt(std::numbers::pi);
  double j;
  if (x0 >= 0.0) {
    j = scale * (std::exp(-a * length - y0 * y0) * erfcx(x0) - std::exp(-y1 * y1) * erfcx(x1));
  } else if (x1 <= 0.0) {
    j = scale * (std::exp(-y1 * y1) * erfcx(-x1) - std::exp(-a * length - y0 * y0) * erfcx(-x0));
  } else {
    j = scale * std::exp((x1 - y1) * (x1 + y1)) * (std::erf(x1) + std::erf(-x0));
  }
  const double plain = a > 0.0 ? -std::expm1(-a * length) / a : length;
  return f_inf() * (plain - j);
}

}  // namespace gi::models
