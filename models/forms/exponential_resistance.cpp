#include "models/forms/exponential_resistance.hpp"

#include <array>
#include <cmath>
#include <limits>

namespace gi::models {

namespace {
constexpr std::array<ParameterSpec, 2> specs = {
    ParameterSpec{"f_inf", "N", 0.0, std::numeric_limits<double>::infinity(), false,
                  "deep (saturated) resistance"},
    ParameterSpec{"lambda", "m", 0.0, std::numeric_limits<double>::infinity(), true,
                  "depth over which the resistance saturates"}};
}

ExponentialResistance::ExponentialResistance(double f_inf, double lambda) : DepthResistance(2) {
  set_parameter("f_inf", f_inf);
  set_parameter("lambda", lambda);
}

std::span<const ParameterSpec> ExponentialResistance::parameter_specs() const { return specs; }

double ExponentialResistance::force(double z) const {
  const double x = z / lambda();
  return -f_inf() * std::expm1(-x * x);  // no cancellation at shallow depth
}

double ExponentialResistance::force_slope(double z) const {
  const double x = z / lambda();
  return 2.0 * f_inf() * x / lambda() * std::exp(-x * x);
}

}  // namespace gi::models
