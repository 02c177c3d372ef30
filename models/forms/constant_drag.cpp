#include "models/forms/constant_drag.hpp"

#include <array>
#include <limits>

namespace gi::models {

namespace {
constexpr std::array<ParameterSpec, 1> specs = {
    ParameterSpec{"h", "kg/m", 0.0, 1e6, false, "inertial drag coefficient", true}};
}

std::span<const ParameterSpec> ConstantDrag::parameter_specs() const {
  return specs;
}

}  // namespace gi::models
