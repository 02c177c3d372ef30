#pragma once
// Shared machinery of the drag-law forms: named parameters with units and valid
// ranges, stored as one vector so that the fitter can push new values cheaply.

#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace gi::models {

// One named parameter of a form. The range is what validate() enforces and what
// the documentation states; `lower_open` makes the lower bound strict (> instead of >=).
struct ParameterSpec {
  std::string_view name;  // key in the model file, e.g. "k"
  std::string_view unit;  // SI unit, e.g. "N/m"
  double lower = 0.0;
  double upper = std::numeric_limits<double>::infinity();
  bool lower_open = false;
  std::string_view meaning;
  // The form is linear in this parameter (an amplitude such as k or h1): force or coefficient
  // scale with it. The force-law fitter solves for amplitudes exactly by least squares and
  // searches only the others (z_s, lambda).
  bool amplitude = false;
};

// "must be > 0", "must be in [0, 1]", ... for messages and docs.
std::string describe_range(const ParameterSpec& spec);
// True when value is finite and inside the spec's range.
bool in_range(const ParameterSpec& spec, double value);

class ParametricForm {
 public:
  virtual ~ParametricForm() = default;

  virtual std::string_view form() const = 0;      // registry name, e.g. "linear"
  virtual std::string_view equation() const = 0;  // human-readable law
  virtual std::span<const ParameterSpec> parameter_specs() const = 0;

  std::span<const double> parameters() const { return values_; }
  void set_parameters(std::span<const double> values);
  double parameter(std::string_view name) const;
  void set_parameter(std::string_view name, double value);

  // Every violated range, as "<prefix><name> = <value>: must be ..."; empty when valid.
  virtual std::vector<std::string> validate(std::string_view prefix = {}) const;

 protected:
  explicit ParametricForm(std::size_t count) : values_(count, 0.0) {}
  double p(std::size_t i) const { return values_[i]; }

 private:
  std::vector<double> values_;
};

}  // namespace gi::models
