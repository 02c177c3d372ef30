#include "models/depth_resistance.hpp"

#include <cmath>

#include "models/quadrature.hpp"

namespace gi::models {

double DepthResistance::integrate_decayed(double a, double z0, double z1, Decay, FixedEnd) const {
  return decayed_integral_by_quadrature(a, z0, z1);
}

void DepthResistance::integrate_decayed_many(double a, std::span<const double> z0,
                                             std::span<const double> z1, std::span<const Decay> k,
                                             FixedEnd fixed, std::span<double> out) const {
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = integrate_decayed(a, z0[i], z1[i], k[i], fixed);
}

double DepthResistance::decayed_integral_by_quadrature(double a, double z0, double z1) const {
  if (!(z1 > z0)) return 0.0;
  const auto r = integrate_adaptive([&](double s) { return std::exp(-a * (z1 - s)) * force(s); },
                                    z0, z1, 1e-14, 0.0, 128);
  return r.value;
}

}  // namespace gi::models
