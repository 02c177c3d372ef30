#include "models/forms/quadratic_resistance.hpp"

#include <array>
#include <limits>

#include "models/exponential_moments.hpp"

namespace gi::models {

namespace {
constexpr std::array<ParameterSpec, 1> specs = {
    ParameterSpec{"k", "N/m^2", 0.0, 1e15, false, "curvature of the resistance", true}};
}

std::span<const ParameterSpec> QuadraticResistance::parameter_specs() const {
  return specs;
}

double QuadraticResistance::limit_force() const {
  return k() > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
}

// With r = z1 - s and w = s - z0 = Δ - r ∈ [0, Δ], f(s) = k (z0^2 + 2 z0 w + w^2), and
// ∫_0^Δ e^{-a r} w^n dr = Δ^{n+1} ∫_0^1 (1 - t)^n e^{-aΔ t} dt expands into eps_0..eps_2.
double QuadraticResistance::decayed_integral(double a, double z0, double z1) const {
  const double delta = z1 - z0;
  if (!(delta > 0.0)) return 0.0;
  const auto eps = exponential_moments(a * delta);
  const double m0 = eps.eps0;                              // ∫ e^{-ar} dr / Δ
  const double m1 = eps.eps0 - eps.eps1;                   // ∫ e^{-ar} w dr / Δ^2
  const double m2 = eps.eps0 - 2.0 * eps.eps1 + eps.eps2;  // ∫ e^{-ar} w^2 dr / Δ^3
  return k() * delta * (z0 * z0 * m0 + 2.0 * z0 * delta * m1 + delta * delta * m2);
}

}  // namespace gi::models
