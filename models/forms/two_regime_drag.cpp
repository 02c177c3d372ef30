#include "models/forms/two_regime_drag.hpp"

#include <array>
#include <limits>

namespace gi::models {

namespace {
constexpr std::array<ParameterSpec, 3> specs = {
    ParameterSpec{"h1", "kg/m", 0.0, 1e6, false, "drag coefficient above the switch depth", true},
    ParameterSpec{"h2", "kg/m", 0.0, 1e6, false, "drag coefficient below the switch depth", true},
    ParameterSpec{"z_s", "m", 0.0, 1e3, false, "switch depth between the two regimes"}};
}  // namespace

TwoRegimeDrag::TwoRegimeDrag(double h1, double h2, double switch_depth) : VelocityDrag(3) {
  set_parameters(std::array{h1, h2, switch_depth});
}

std::span<const ParameterSpec> TwoRegimeDrag::parameter_specs() const {
  return specs;
}

}  // namespace gi::models
