#pragma once
// Model builders shared by the model tests.

#include <memory>

#include "models/depth_resistance.hpp"
#include "models/form_registry.hpp"
#include "models/forms/constant_drag.hpp"
#include "models/forms/exponential_resistance.hpp"
#include "models/forms/linear_resistance.hpp"
#include "models/forms/no_resistance.hpp"
#include "models/forms/quadratic_resistance.hpp"
#include "models/forms/two_regime_drag.hpp"
#include "models/poncelet_model.hpp"

namespace gi::models::testing {

inline constexpr double mass = 0.0509;  // kg: the paper's D = 10 d_g glass sphere, about
inline constexpr double g = 9.81;

template <class H, class F>
PonceletModel make_model(H h, F f, double m = mass) {
  return PonceletModel(m, g, std::make_unique<H>(h), std::make_unique<F>(f));
}

// A constant resistance F0 once in contact (z > 0). Not a registered form (f(0+) != 0): it
// exists to check the constant-resistance Poncelet solution, and that a form defined outside
// models/ runs through both solvers untouched.
class ConstantResistance final : public DepthResistance {
 public:
  explicit ConstantResistance(double f0) : DepthResistance(0), f0_(f0) {}
  std::string_view form() const override { return "test-constant"; }
  std::string_view equation() const override { return "f(z) = F0 (z > 0)"; }
  std::span<const ParameterSpec> parameter_specs() const override { return {}; }
  double force(double z) const override { return z > 0.0 ? f0_ : 0.0; }
  double force_slope(double) const override { return 0.0; }
  double limit_force() const override { return f0_; }
  std::unique_ptr<DepthResistance> clone() const override {
    return std::make_unique<ConstantResistance>(*this);
  }

 private:
  double f0_;
};

}  // namespace gi::models::testing
