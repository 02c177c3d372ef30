#pragma once
// f(z) = k z^2, k >= 0 in N/m^2: the shallow-impact law of Tsimring & Volfson
// (Powders & Grains 2005), which alone gives the 1/3 scaling of depth with drop height.

#include "models/depth_resistance.hpp"

namespace gi::models {

class QuadraticResistance final : public DepthResistance {
 public:
  explicit QuadraticResistance(double k = 0.0) : DepthResistance(1) { set_parameter("k", k); }
  std::string_view form() const override { return "quadratic"; }
  std::string_view equation() const override { return "f(z) = k z^2"; }
  std::span<const ParameterSpec> parameter_specs() const override;
  double k() const { return p(0); }
  double force(double z) const override { return k() * z * z; }
  double force_slope(double z) const override { return 2.0 * k() * z; }
  double limit_force() const override;
  double decayed_integral(double a, double z0, double z1) const override;
  std::unique_ptr<DepthResistance> clone() const override {
    return std::make_unique<QuadraticResistance>(*this);
  }
};

}  // namespace gi::models
