#include "models/depth_resistance.hpp"

#include <cmath>

#include "models/quadrature.hpp"

namespace gi::models {

double DepthResistance::decayed_integral(double a, double z0, double z1) const {
  return decayed_integral_by_quadrature(a, z0, z1);
}

double DepthResistance::decayed_integral_by_quadrature(double a, double z0, double z1) const {
  if (!(z1 > z0)) return 0.0;
  const auto r = integrate_adaptive([&](double s) { return std::exp(-a * (z1 - s)) * force(s); },
                                    z0, z1, 1e-14, 0.0, 128);
  return r.value;
}

}  // namespace gi::models
