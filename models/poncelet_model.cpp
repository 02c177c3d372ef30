#include "models/poncelet_model.hpp"

#include <cmath>
#include <sstream>

namespace gi::models {

PonceletModel::PonceletModel(double mass_, double gravity_, std::unique_ptr<VelocityDrag> h_,
                             std::unique_ptr<DepthResistance> f_)
    : mass(mass_), gravity(gravity_), h(std::move(h_)), f(std::move(f_)) {}

PonceletModel::PonceletModel(const PonceletModel& o)
    : mass(o.mass),
      gravity(o.gravity),
      h(o.h ? o.h->clone() : nullptr),
      f(o.f ? o.f->clone() : nullptr) {}

PonceletModel& PonceletModel::operator=(const PonceletModel& o) {
  if (this != &o) *this = PonceletModel(o);
  return *this;
}

namespace {
std::string number(double x) {
  std::ostringstream s;
  s.precision(10);
  s << x;
  return s.str();
}

void describe_form(std::ostringstream& out, const ParametricForm& form) {
  out << form.form();
  const auto specs = form.parameter_specs();
  if (specs.empty()) return;
  out << " (";
  for (std::size_t i = 0; i < specs.size(); ++i)
    out << (i ? ", " : "") << specs[i].name << " = " << number(form.parameters()[i]) << " "
        << specs[i].unit;
  out << ")";
}
}  // namespace

std::string describe(PhysicalRange range, std::string_view unit) {
  return "in [" + number(range.lower) + ", " + number(range.upper) + "] " + std::string(unit);
}

std::vector<std::string> PonceletModel::validate() const {
  std::vector<std::string> errors;
  if (!kMassRange.contains(mass))
    errors.push_back("mass = " + number(mass) + ": must be " + models::describe(kMassRange, "kg"));
  if (!kGravityRange.contains(gravity))
    errors.push_back("g = " + number(gravity) + ": must be " +
                     models::describe(kGravityRange, "m/s^2"));
  if (!h) errors.push_back("h: missing");
  if (!f) errors.push_back("f: missing");
  if (h)
    for (auto& e : h->validate("h.")) errors.push_back(std::move(e));
  if (f)
    for (auto& e : f->validate("f.")) errors.push_back(std::move(e));
  return errors;
}

const ParametricForm* PonceletModel::form_of(std::string_view name) const {
  const ParametricForm* form = name.starts_with("h.") ? static_cast<const ParametricForm*>(h.get())
                               : name.starts_with("f.") ? f.get()
                                                        : nullptr;
  if (!form) return nullptr;
  for (const auto& spec : form->parameter_specs())
    if (spec.name == name.substr(2)) return form;
  return nullptr;
}

std::string PonceletModel::describe() const {
  std::ostringstream out;
  out << "m = " << number(mass) << " kg, g = " << number(gravity) << " m/s^2; h: ";
  if (h) describe_form(out, *h);
  out << "; f: ";
  if (f) describe_form(out, *f);
  return out.str();
}

const char* to_string(ImpactEnd end) {
  switch (end) {
    case ImpactEnd::stopped:
      return "stopped";
    case ImpactEnd::depth_limit:
      return "z_max";
    case ImpactEnd::time_limit:
      return "t_max";
  }
  return "?";
}

std::vector<std::string> SolveLimits::validate() const {
  std::vector<std::string> errors;
  if (!(std::isfinite(max_depth) && max_depth > 0.0))
    errors.push_back("z_max = " + number(max_depth) + ": must be a finite depth > 0 (m)");
  if (!(std::isfinite(max_time) && max_time > 0.0))
    errors.push_back("t_max = " + number(max_time) + ": must be a finite time > 0 (s)");
  return errors;
}

}  // namespace gi::models
