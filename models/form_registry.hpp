#pragma once
// The one list of drag-law forms, by the names used in model files and on the command
// line. To add a form, add its line in form_registry.cpp; nothing else changes.

#include <memory>
#include <span>
#include <string_view>

#include "models/depth_resistance.hpp"
#include "models/velocity_drag.hpp"

namespace gi::models {

std::span<const std::string_view> depth_resistance_forms();  // f: "none", "linear", ...
std::span<const std::string_view> velocity_drag_forms();     // h: "constant", "two-regime"

// A new form with every parameter zero (lambda = 1 m); nullptr for an unknown name.
std::unique_ptr<DepthResistance> make_depth_resistance(std::string_view form);
std::unique_ptr<VelocityDrag> make_velocity_drag(std::string_view form);

// "a, b, c" for messages that list the valid names.
std::string join_names(std::span<const std::string_view> names);

}  // namespace gi::models
