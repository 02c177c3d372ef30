#pragma once
// f(z) = f_inf (1 - exp(-(z/lambda)^2)): quadratic at shallow depth (f ≈ f_inf z²/λ²) and
// constant deep, the form fitted by Katsuragi & Durian (Nat. Phys. 3, 420 (2007)) as
// described in Tiwari et al. (PRE 90, 062202 (2014)), ref. [2].
// f_inf >= 0 in N, lambda > 0 in m. The projectile stops only if f_inf > m g.

#include "models/depth_resistance.hpp"

namespace gi::models {

class ExponentialResistance final : public DepthResistance {
 public:
  ExponentialResistance(double f_inf = 0.0, double lambda = 1.0);
  std::string_view form() const override { return "exponential"; }
  std::string_view equation() const override { return "f(z) = f_inf (1 - exp(-(z/lambda)^2))"; }
  std::span<const ParameterSpec> parameter_specs() const override;
  double f_inf() const { return p(0); }
  double lambda() const { return p(1); }
  double force(double z) const override;
  double force_slope(double z) const override;
  double limit_force() const override { return f_inf(); }
  // Closed form through two exps and an erf or erfc pair (erfcx far from the centre of the
  // completed square); no quadrature.
  double decayed_integral(double a, double z0, double z1) const override;
  std::unique_ptr<DepthResistance> clone() const override {
    return std::make_unique<ExponentialResistance>(*this);
  }
};

}  // namespace gi::models
