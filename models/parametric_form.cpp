#include "models/parametric_form.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace gi::models {

namespace {
std::string format_number(double x) {
  std::ostringstream out;
  out.precision(10);
  out << x;
  return out.str();
}
}  // namespace

std::string describe_range(const ParameterSpec& spec) {
  const bool unbounded = std::isinf(spec.upper);
  const std::string lower_op = spec.lower_open ? "> " : ">= ";
  if (unbounded) return "must be " + lower_op + format_number(spec.lower);
  return "must be in " + std::string(spec.lower_open ? "(" : "[") + format_number(spec.lower) +
         ", " + format_number(spec.upper) + "]";
}

bool in_range(const ParameterSpec& spec, double value) {
  if (!std::isfinite(value)) return false;
  if (spec.lower_open ? !(value > spec.lower) : !(value >= spec.lower)) return false;
  return value <= spec.upper;
}

void ParametricForm::set_parameters(std::span<const double> values) {
  if (values.size() != values_.size())
    throw std::invalid_argument("form '" + std::string(form()) + "' takes " +
                                std::to_string(values_.size()) + " parameters, got " +
                                std::to_string(values.size()));
  values_.assign(values.begin(), values.end());
}

double ParametricForm::parameter(std::string_view name) const {
  const auto specs = parameter_specs();
  for (std::size_t i = 0; i < specs.size(); ++i)
    if (specs[i].name == name) return values_[i];
  throw std::invalid_argument("form '" + std::string(form()) + "' has no parameter '" +
                              std::string(name) + "'");
}

void ParametricForm::set_parameter(std::string_view name, double value) {
  const auto specs = parameter_specs();
  for (std::size_t i = 0; i < specs.size(); ++i)
    if (specs[i].name == name) {
      values_[i] = value;
      return;
    }
  throw std::invalid_argument("form '" + std::string(form()) + "' has no parameter '" +
                              std::string(name) + "'");
}

std::vector<std::string> ParametricForm::validate(std::string_view prefix) const {
  std::vector<std::string> errors;
  const auto specs = parameter_specs();
  for (std::size_t i = 0; i < specs.size(); ++i)
    if (!in_range(specs[i], values_[i]))
      errors.push_back(std::string(prefix) + std::string(specs[i].name) + " = " +
                       format_number(values_[i]) + ": " + describe_range(specs[i]) + " (" +
                       std::string(specs[i].unit) + ")");
  return errors;
}

}  // namespace gi::models
