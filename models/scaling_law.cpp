#include "models/scaling_law.hpp"

#include <array>
#include <cmath>
#include <stdexcept>

namespace gi::models {

namespace {

// rho_p'/rho_p and the like.
struct Ratios {
  double diameter, projectile_density, grain_density, friction, mass;
};
Ratios ratios(const ImpactSetup& a, const ImpactSetup& b) {
  const double d = b.diameter / a.diameter, rp = b.projectile_density / a.projectile_density;
  return {d, rp, b.grain_density / a.grain_density, b.grain_friction / a.grain_friction,
          rp * d * d * d};
}

ScaleFactors katsuragi_durian(const ImpactSetup& from, const ImpactSetup& to) {
  const Ratios r = ratios(from, to);
  // h ∝ (m mu / D)(rho_g / rho_p); k ∝ (1/mu)(rho_p/rho_g)^{1/2} m g / D with k = S_F / S_L.
  const double length = r.diameter;
  const double k =
      std::sqrt(r.projectile_density / r.grain_density) * r.mass / (r.friction * r.diameter);
  return {r.mass * r.friction / r.diameter * r.grain_density / r.projectile_density, k * length,
          length};
}

ScaleFactors uehara(const ImpactSetup& from, const ImpactSetup& to) {
  const Ratios r = ratios(from, to);
  // lambda = d'/d of Uehara's law at the same drop height; h/m and f/m scale by 1/lambda.
  const double lambda = std::sqrt(r.projectile_density / r.grain_density) *
                        std::cbrt(r.diameter * r.diameter) / r.friction;
  return {r.mass / lambda, r.mass / lambda, lambda};
}

constexpr std::array<ScalingLaw, 2> laws = {
    ScalingLaw{"katsuragi-durian",
               "Katsuragi & Durian, Nature Phys. 3, 420 (2007), as cited by Tiwari et al., PRE 90, "
               "062202 (2014)",
               "h ∝ (m mu / D)(rho_g/rho_p), k ∝ (1/mu)(rho_p/rho_g)^(1/2) m g / D, lengths ∝ D",
               katsuragi_durian},
    ScalingLaw{"uehara", "Uehara et al., PRL 90, 194301 (2003)",
               "lengths ∝ lambda = (1/mu)(rho_p/rho_g)^(1/2) D^(2/3), h/m and f/m ∝ 1/lambda",
               uehara}};

// The factor of a parameter of this unit: kg/m by S_h, m by S_L, N by S_F, N/m^n by S_F/S_L^n.
double unit_factor(std::string_view unit, const ScaleFactors& s, std::string_view name) {
  if (unit == "kg/m") return s.h;
  if (unit == "m") return s.length;
  if (unit == "N") return s.force;
  if (unit == "N/m") return s.force / s.length;
  if (unit == "N/m^2") return s.force / (s.length * s.length);
  throw std::invalid_argument("parameter " + std::string(name) + " [" + std::string(unit) +
                              "]: no scaling law for this unit");
}

// The model's parameters as qualified names with their units, h's first.
struct Parameter {
  std::string name;
  std::string_view unit;
  double value;
};
std::vector<Parameter> parameters_of(const PonceletModel& m) {
  std::vector<Parameter> out;
  auto add = [&](const ParametricForm& form, const char* prefix) {
    const auto specs = form.parameter_specs();
    for (std::size_t i = 0; i < specs.size(); ++i)
      out.push_back({prefix + std::string(specs[i].name), specs[i].unit, form.parameters()[i]});
  };
  add(*m.h, "h.");
  add(*m.f, "f.");
  return out;
}

void set_parameters(PonceletModel& m, const std::vector<Parameter>& ps) {
  for (const auto& p : ps)
    m.form_of(p.name)->set_parameter(std::string_view(p.name).substr(2), p.value);
}

std::size_t index_of(const std::vector<std::string>& names, const std::string& name) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return i;
  return names.size();
}

}  // namespace

std::vector<std::string> ImpactSetup::validate() const {
  std::vector<std::string> out;
  auto positive = [&](const char* what, double x, const char* unit) {
    if (!(x > 0.0 && std::isfinite(x)))
      out.push_back(std::string(what) + " = " + std::to_string(x) + ": must be finite and > 0 (" +
                    unit + ")");
  };
  positive("diameter", diameter, "m");
  positive("projectile density", projectile_density, "kg/m^3");
  positive("grain density", grain_density, "kg/m^3");
  positive("grain friction", grain_friction, "1");
  return out;
}

std::span<const ScalingLaw> scaling_laws() {
  return laws;
}

const ScalingLaw* find_scaling_law(std::string_view name) {
  for (const auto& law : laws)
    if (law.name == name) return &law;
  return nullptr;
}

Transferred transfer(const PonceletModel& model, const ParameterCovariance* covariance,
                     const ImpactSetup& from, const ImpactSetup& to, const ScaleFactors& factors) {
  for (const auto* s : {&from, &to})
    if (const auto e = s->validate(); !e.empty()) throw std::invalid_argument(e.front());
  Transferred out{model, std::nullopt};
  out.model.mass = model.mass * ratios(from, to).mass;
  std::vector<Parameter> ps = parameters_of(model);
  std::vector<std::string> names;
  std::vector<double> scale;
  for (auto& p : ps) {
    const double c = unit_factor(p.unit, factors, p.name);
    p.value *= c;
    names.push_back(p.name), scale.push_back(c);
  }
  set_parameters(out.model, ps);
  if (covariance) {
    ParameterCovariance c = *covariance;
    const std::size_t n = c.names.size();
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j)
        c.matrix[i * n + j] *=
            scale[index_of(names, c.names[i])] * scale[index_of(names, c.names[j])];
    out.covariance = std::move(c);
  }
  return out;
}

SizeLawFit fit_size_law(std::span<const PonceletModel> models,
                        std::span<const ParameterCovariance* const> covariances,
                        std::span<const double> diameters, double diameter) {
  const std::size_t k = models.size();
  if (k < 2 || diameters.size() != k || covariances.size() != k)
    throw std::invalid_argument("the fitted law needs models at two or more diameters");
  for (std::size_t i = 0; i < k; ++i) {
    if (!(diameters[i] > 0.0 && std::isfinite(diameters[i])))
      throw std::invalid_argument("the fitted law: a diameter must be finite and > 0 (m)");
    if (models[i].h->form() != models[0].h->form() || models[i].f->form() != models[0].f->form())
      throw std::invalid_argument(
          "the fitted law needs models of one family; got " + std::string(models[0].h->form()) +
          " + " + std::string(models[0].f->form()) + " and " + std::string(models[i].h->form()) +
          " + " + std::string(models[i].f->form()));
    // The same density: the masses go as D^3 (to 1 %).
    const double r = diameters[i] / diameters[0];
    if (std::abs(models[i].mass / (models[0].mass * r * r * r) - 1.0) > 1e-2)
      throw std::invalid_argument(
          "the fitted law has size exponents only: the models' masses do not go as D^3 (another "
          "projectile density); use katsuragi-durian or uehara for a density change");
  }
  if (!(diameter > 0.0 && std::isfinite(diameter)))
    throw std::invalid_argument("the fitted law: the target diameter must be finite and > 0 (m)");
  // Least squares of log p on log D: weights w_i = (x_i - mean) / Sxx give the slope, and the
  // value at x* is Σ c_i y_i with c_i = 1/k + (x* - mean) w_i.
  std::vector<double> x(k);
  double mean = 0.0;
  for (std::size_t i = 0; i < k; ++i) mean += (x[i] = std::log(diameters[i])) / double(k);
  double sxx = 0.0;
  for (double xi : x) sxx += (xi - mean) * (xi - mean);
  if (!(sxx > 0.0))
    throw std::invalid_argument("the fitted law needs models at two or more distinct diameters");
  const double target = std::log(diameter);
  std::vector<double> c(k);
  for (std::size_t i = 0; i < k; ++i)
    c[i] = 1.0 / double(k) + (target - mean) * (x[i] - mean) / sxx;

  SizeLawFit out{{models[0], std::nullopt}, {}, {}};
  const double r = diameter / diameters[0];
  out.result.model.mass = models[0].mass * r * r * r;
  std::vector<std::vector<Parameter>> ps;
  for (const auto& m : models) ps.push_back(parameters_of(m));
  std::vector<Parameter> fitted = ps[0];
  for (std::size_t p = 0; p < fitted.size(); ++p) {
    double log_value = 0.0, slope = 0.0;
    for (std::size_t i = 0; i < k; ++i) {
      if (!(ps[i][p].value > 0.0))
        throw std::invalid_argument("the fitted law: " + fitted[p].name + " = " +
                                    std::to_string(ps[i][p].value) +
                                    " in a model; a power law needs it > 0");
      const double y = std::log(ps[i][p].value);
      log_value += c[i] * y;
      slope += (x[i] - mean) / sxx * y;
    }
    fitted[p].value = std::exp(log_value);
    out.names.push_back(fitted[p].name);
    out.exponents.push_back(slope);
  }
  set_parameters(out.result.model, fitted);
  // δ log p* = Σ c_i δ log p_i, the calibrations independent: Cov*_pq = p*_p p*_q Σ c_i² C_i,pq
  // / (p_i,p p_i,q), over the parameters every covariance lists.
  bool all = true;
  for (const auto* cov : covariances) all = all && cov;
  if (all) {
    ParameterCovariance cov{covariances[0]->names, {}};
    const std::size_t n = cov.names.size();
    cov.matrix.assign(n * n, 0.0);
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b) {
        const std::size_t pa = index_of(out.names, cov.names[a]),
                          pb = index_of(out.names, cov.names[b]);
        if (pa == out.names.size() || pb == out.names.size()) continue;
        double sum = 0.0;
        for (std::size_t i = 0; i < k; ++i) {
          const auto& ci = *covariances[i];
          const std::size_t ia = index_of(ci.names, cov.names[a]),
                            ib = index_of(ci.names, cov.names[b]);
          if (ia == ci.names.size() || ib == ci.names.size()) continue;
          sum += c[i] * c[i] * ci.at(ia, ib) / (ps[i][pa].value * ps[i][pb].value);
        }
        cov.matrix[a * n + b] = fitted[pa].value * fitted[pb].value * sum;
      }
    out.result.covariance = std::move(cov);
  }
  return out;
}

}  // namespace gi::models
