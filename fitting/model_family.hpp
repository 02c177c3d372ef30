#pragma once
// One h × f combination as a family of Poncelet models indexed by a parameter vector
// θ = (h parameters..., f parameters...), with physical search bounds derived from the data.

#include <string>
#include <vector>

#include "fitting/trace.hpp"
#include "models/poncelet_model.hpp"

namespace gi::fitting {

struct FittedParameter {
  std::string name;  // "h.h1", "f.k", ...
  std::string unit;
  bool amplitude = false;           // the force is linear in it
  bool positive = false;            // strictly > 0 (a length scale such as lambda)
  double lower = 0.0, upper = 0.0;  // search bounds
};

class ModelFamily {
 public:
  // Throws std::invalid_argument for an unknown form name.
  ModelFamily(std::string h_form, std::string f_form);
  const std::string& h_form() const { return h_form_; }
  const std::string& f_form() const { return f_form_; }
  std::string label() const { return h_form_ + " + " + f_form_; }
  std::size_t size() const { return parameters_.size(); }
  const std::vector<FittedParameter>& parameters() const { return parameters_; }

  // Search bounds from the traces: with d the deepest depth, v the slowest impact speed and
  // F = m g + m v0² / (2 d) the mean resistance that stops the projectile (work-energy), an
  // amplitude of unit N·m^-n lies in [0, 50 F / d^n], h in [0, 50 F / v²], a length in
  // [d / 1000, 2 d] (z_s from 0). Wide by design: the global stage needs the whole plausible
  // range, not a guess.
  void set_bounds_from(const std::vector<Trace>& traces);
  void set_bounds(std::size_t i, double lower, double upper);

  // The model for θ (mass and gravity from the trace).
  models::PonceletModel model(const std::vector<double>& theta, double mass, double gravity) const;
  // θ ↔ unit box [0, 1]^n used by the search.
  std::vector<double> to_unit(const std::vector<double>& theta) const;
  std::vector<double> from_unit(std::span<const double> unit) const;

 private:
  std::string h_form_, f_form_;
  std::size_t h_count_ = 0;
  std::vector<FittedParameter> parameters_;
};

// The most parameters of any h × f family of the registry: a trace needs more samples than that.
std::size_t largest_family_size();

}  // namespace gi::fitting
