#pragma once
// f(z) = k z, k >= 0 in N/m: the frictional, hydrostatic-like resistance seen in
// experiments (Katsuragi & Durian, Nat. Phys. 3, 420 (2007)) and used by Tiwari et al.
// (PRE 90, 062202 (2014)) for their third regime.

#include "models/depth_resistance.hpp"

namespace gi::models {

class LinearResistance final : public DepthResistance {
 public:
  explicit LinearResistance(double k = 0.0) : DepthResistance(1) { set_parameter("k", k); }
  std::string_view form() const override { return "linear"; }
  std::string_view equation() const override { return "f(z) = k z"; }
  std::span<const ParameterSpec> parameter_specs() const override;
  double k() const { return p(0); }
  double force(double z) const override { return k() * z; }
  double force_slope(double) const override { return k(); }
  double limit_force() const override;
  double decayed_integral(double a, double z0, double z1) const override;
  std::unique_ptr<DepthResistance> clone() const override {
    return std::make_unique<LinearResistance>(*this);
  }
};

}  // namespace gi::models
