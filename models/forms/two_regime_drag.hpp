#pragma once
// h(z) = h1 for z < z_s, h2 for z >= z_s (kg/m; z_s >= 0 in m): the two inertial-drag
// strengths Tiwari et al. (PRE 90, 062202 (2014)) find before and after the bed under the
// projectile fluidises (their ≈ 9.1 and ≈ 3.3 coefficients). z_s = 0 means h2 throughout.

#include "models/velocity_drag.hpp"

namespace gi::models {

class TwoRegimeDrag final : public VelocityDrag {
 public:
  TwoRegimeDrag(double h1 = 0.0, double h2 = 0.0, double switch_depth = 0.0);
  std::string_view form() const override { return "two-regime"; }
  std::string_view equation() const override { return "h(z) = h1 (z < z_s), h2 (z >= z_s)"; }
  std::span<const ParameterSpec> parameter_specs() const override;
  double h1() const { return p(0); }
  double h2() const { return p(1); }
  double switch_depth() const { return p(2); }
  int region_count() const override { return 2; }
  double region_start(int region) const override { return region == 0 ? 0.0 : switch_depth(); }
  double coefficient(int region) const override { return region == 0 ? h1() : h2(); }
  std::unique_ptr<VelocityDrag> clone() const override {
    return std::make_unique<TwoRegimeDrag>(*this);
  }
};

}  // namespace gi::models
