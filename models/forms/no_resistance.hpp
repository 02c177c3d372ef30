#pragma once
// f(z) = 0: no depth-dependent resistance. With constant h the projectile approaches the
// terminal speed sqrt(m g / h) and never stops; solvers end it at the user's z_max or t_max.

#include "models/depth_resistance.hpp"

namespace gi::models {

class NoResistance final : public DepthResistance {
 public:
  NoResistance() : DepthResistance(0) {}
  std::string_view form() const override { return "none"; }
  std::string_view equation() const override { return "f(z) = 0"; }
  std::span<const ParameterSpec> parameter_specs() const override { return {}; }
  double force(double) const override { return 0.0; }
  double force_slope(double) const override { return 0.0; }
  double limit_force() const override { return 0.0; }
  double decayed_integral(double, double, double) const override { return 0.0; }
  std::unique_ptr<DepthResistance> clone() const override {
    return std::make_unique<NoResistance>(*this);
  }
};

}  // namespace gi::models
