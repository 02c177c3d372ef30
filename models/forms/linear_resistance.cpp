#include "models/forms/linear_resistance.hpp"

#include <array>
#include <limits>

#include "models/exponential_moments.hpp"

namespace gi::models {

namespace {
constexpr std::array<ParameterSpec, 1> specs = {
    ParameterSpec{"k", "N/m", 0.0, 1e12, false, "depth stiffness of the resistance", true}};
}

std::span<const ParameterSpec> LinearResistance::parameter_specs() const {
  return specs;
}

double LinearResistance::limit_force() const {
  return k() > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
}

// With r = z1 - s: k ∫_0^Δ e^{-a r} (z0 + Δ - r) dr = k Δ [z0 eps0 + Δ (eps0 - eps1)].
double LinearResistance::decayed_integral(double a, double z0, double z1) const {
  const double delta = z1 - z0;
  if (!(delta > 0.0)) return 0.0;
  const auto eps = exponential_moments(a * delta);
  return k() * delta * (z0 * eps.eps0 + delta * (eps.eps0 - eps.eps1));
}

}  // namespace gi::models
