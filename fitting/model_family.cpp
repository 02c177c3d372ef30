#include "fitting/model_family.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "models/form_registry.hpp"

namespace gi::fitting {

ModelFamily::ModelFamily(std::string h_form, std::string f_form)
    : h_form_(std::move(h_form)), f_form_(std::move(f_form)) {
  auto h = models::make_velocity_drag(h_form_);
  if (!h)
    throw std::invalid_argument("unknown h form '" + h_form_ + "'; expected one of: " +
                                models::join_names(models::velocity_drag_forms()));
  auto f = models::make_depth_resistance(f_form_);
  if (!f)
    throw std::invalid_argument("unknown f form '" + f_form_ + "'; expected one of: " +
                                models::join_names(models::depth_resistance_forms()));
  for (const auto& s : h->parameter_specs())
    parameters_.push_back(
        {"h." + std::string(s.name), std::string(s.unit), s.amplitude, s.lower_open, 0, 1});
  h_count_ = parameters_.size();
  for (const auto& s : f->parameter_specs())
    parameters_.push_back(
        {"f." + std::string(s.name), std::string(s.unit), s.amplitude, s.lower_open, 0, 1});
}

void ModelFamily::set_bounds_from(const std::vector<Trace>& traces) {
  double depth = 0.0, slowest = std::numeric_limits<double>::infinity(), force = 0.0;
  for (const auto& t : traces) {
    const double d = std::max(t.max_depth(), 1e-9);
    depth = std::max(depth, d);
    slowest = std::min(slowest, t.v0);
    force = std::max(force, t.mass * t.gravity + t.mass * t.v0 * t.v0 / (2.0 * d));
  }
  for (auto& p : parameters_) {
    if (p.unit == "kg/m") {
      p.lower = 0.0;
      p.upper = 50.0 * force / (slowest * slowest);
    } else if (p.unit == "N") {
      p.lower = 0.0;
      p.upper = 50.0 * force;
    } else if (p.unit == "N/m") {
      p.lower = 0.0;
      p.upper = 50.0 * force / depth;
    } else if (p.unit == "N/m^2") {
      p.lower = 0.0;
      p.upper = 50.0 * force / (depth * depth);
    } else if (p.unit == "m") {
      p.lower = p.positive ? 1e-3 * depth : 0.0;
      p.upper = 2.0 * depth;
    } else {
      throw std::logic_error("no search-bound rule for the unit '" + p.unit + "' of " + p.name +
                             " (add one in fitting/model_family.cpp)");
    }
  }
}

void ModelFamily::set_bounds(std::size_t i, double lower, double upper) {
  parameters_.at(i).lower = lower;
  parameters_.at(i).upper = upper;
}

models::PonceletModel ModelFamily::model(const std::vector<double>& theta, double mass,
                                         double gravity) const {
  auto h = models::make_velocity_drag(h_form_);
  auto f = models::make_depth_resistance(f_form_);
  h->set_parameters(std::span<const double>(theta.data(), h_count_));
  f->set_parameters(std::span<const double>(theta.data() + h_count_, theta.size() - h_count_));
  return models::PonceletModel(mass, gravity, std::move(h), std::move(f));
}

std::vector<double> ModelFamily::to_unit(const std::vector<double>& theta) const {
  std::vector<double> u(theta.size());
  for (std::size_t i = 0; i < theta.size(); ++i) {
    const auto& p = parameters_[i];
    u[i] = std::clamp((theta[i] - p.lower) / (p.upper - p.lower), 0.0, 1.0);
  }
  return u;
}

std::vector<double> ModelFamily::from_unit(std::span<const double> unit) const {
  std::vector<double> theta(unit.size());
  for (std::size_t i = 0; i < unit.size(); ++i) {
    const auto& p = parameters_[i];
    theta[i] = p.lower + std::clamp(unit[i], 0.0, 1.0) * (p.upper - p.lower);
  }
  return theta;
}

std::size_t largest_family_size() {
  std::size_t most = 0;
  for (auto h : models::velocity_drag_forms())
    for (auto f : models::depth_resistance_forms())
      most = std::max(most, ModelFamily(std::string(h), std::string(f)).size());
  return most;
}

}  // namespace gi::fitting
