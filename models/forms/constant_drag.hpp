#pragma once
// h(z) = h, h >= 0 in kg/m: the classical Poncelet inertial drag. In the model file it may
// also be given as the Katsuragi–Durian length d1 = m / h (metres).

#include "models/velocity_drag.hpp"

namespace gi::models {

class ConstantDrag final : public VelocityDrag {
 public:
  explicit ConstantDrag(double h = 0.0) : VelocityDrag(1) { set_parameter("h", h); }
  std::string_view form() const override { return "constant"; }
  std::string_view equation() const override { return "h(z) = h"; }
  std::span<const ParameterSpec> parameter_specs() const override;
  int region_count() const override { return 1; }
  double region_start(int) const override { return 0.0; }
  double coefficient(int) const override { return p(0); }
  std::unique_ptr<VelocityDrag> clone() const override {
    return std::make_unique<ConstantDrag>(*this);
  }
};

}  // namespace gi::models
