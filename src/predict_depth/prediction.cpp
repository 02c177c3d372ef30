#include "src/predict_depth/prediction.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "models/depth_space_solver.hpp"

namespace gi::predict {

std::optional<Spread> propagate(const models::PonceletModel& model,
                                const models::ParameterCovariance& covariance, double v0,
                                const models::ImpactResult& base, const Solve& solve) {
  if (!base.stopped()) return std::nullopt;
  const std::size_t p = covariance.names.size();
  std::vector<double> g_depth(p, 0.0), g_time(p, 0.0);
  for (std::size_t i = 0; i < p; ++i) {
    const double sigma = std::sqrt(covariance.at(i, i));
    if (!(sigma > 0.0)) continue;  // exact: no contribution
    const std::string& name = covariance.names[i];
    const models::ParametricForm* form = model.form_of(name);
    if (!form)
      throw std::invalid_argument("covariance: " + name + " is not a parameter of the model");
    const std::string key = name.substr(2);
    const double value = form->parameter(key);
    const double step = 1e-3 * sigma;
    auto shifted = [&](double by) -> std::optional<models::ImpactResult> {
      models::PonceletModel m = model;
      m.form_of(name)->set_parameter(key, value + by);
      if (!m.validate().empty()) return std::nullopt;  // outside the parameter's range
      try {
        auto r = solve(m, v0);
        if (r.stopped()) return r;
      } catch (const std::runtime_error&) {  // a neighbour the solvers cannot answer: no σ
      }
      return std::nullopt;
    };
    auto up = shifted(step), down = shifted(-step);
    double width = 2.0 * step;
    if (!up && !down) return std::nullopt;
    if (!up || !down) {  // one-sided at the range's limit
      (up ? down : up) = base;
      width = step;
    }
    g_depth[i] = (up->depth - down->depth) / width;
    g_time[i] = (up->time - down->time) / width;
  }
  double var_depth = 0.0, var_time = 0.0;
  for (std::size_t i = 0; i < p; ++i)
    for (std::size_t j = 0; j < p; ++j) {
      var_depth += g_depth[i] * covariance.at(i, j) * g_depth[j];
      var_time += g_time[i] * covariance.at(i, j) * g_time[j];
    }
  // A covariance is positive semi-definite; rounding may leave a tiny negative sum.
  return Spread{std::sqrt(std::max(0.0, var_depth)), std::sqrt(std::max(0.0, var_time))};
}

std::vector<Prediction> predict(const models::PonceletModel& model, std::span<const double> speeds,
                                const PredictOptions& options) {
  std::vector<Prediction> rows;
  rows.reserve(speeds.size());
  const models::DepthSpaceSolver exact;
  std::optional<models::CvodeIntegrator> cvode;
  if (options.method == Method::cvode) cvode.emplace(options.cvode);
  std::string note;
  // One impact: the exact path, or CVODE where it gives up (and always with --method cvode).
  auto solve = [&](const models::PonceletModel& m, double v0) {
    if (options.method == Method::exact) {
      try {
        return exact.solve(m, v0, options.limits);
      } catch (const std::runtime_error& e) {  // the exact path gave up: integrate in time
        if (!cvode) cvode.emplace(options.cvode);
        note = std::string(e.what()) + "; this row from CVODE";
      }
    }
    return cvode->integrate(m, v0, options.limits);
  };
  for (double v0 : speeds) {
    Prediction row;
    row.v0 = v0;
    note.clear();
    row.result = solve(model, v0);
    row.note = note;
    if (options.uehara) row.uehara_depth = models::uehara_depth(*options.uehara, v0, model.gravity);
    if (options.covariance)
      row.spread = propagate(model, *options.covariance, v0, row.result, solve);
    if (options.form_error && row.result.stopped())
      row.form_spread = Spread{options.form_error->depth * row.result.depth,
                               options.form_error->t_stop * row.result.time};
    rows.push_back(std::move(row));
  }
  return rows;
}

namespace {
bool has_switch(const models::PonceletModel& model) {
  return model.h->region_count() > 1;
}

void append_number(std::string& line, double x, int precision) {
  fmt::format_to(std::back_inserter(line), "{:.{}g}", x, precision);
}
}  // namespace

void write_csv(std::ostream& out, const models::PonceletModel& model,
               std::span<const Prediction> rows, int precision) {
  const bool switches = has_switch(model);
  const bool uehara = !rows.empty() && rows.front().uehara_depth.has_value();
  bool spread = false, form = false;
  for (const auto& row : rows) {
    spread = spread || row.spread.has_value();
    form = form || row.form_spread.has_value();
  }
  std::string buffer = "v0,depth,t_stop,end";
  if (switches) buffer += ",t_switch,v_switch";
  if (uehara) buffer += ",uehara_depth";
  if (spread) buffer += ",depth_sigma,t_stop_sigma";
  if (form) buffer += ",depth_form_sigma,t_stop_form_sigma";
  buffer += '\n';
  for (const auto& row : rows) {
    append_number(buffer, row.v0, precision);
    buffer += ',';
    append_number(buffer, row.result.depth, precision);
    buffer += ',';
    append_number(buffer, row.result.time, precision);
    buffer += ',';
    buffer += models::to_string(row.result.end);
    if (switches) {
      buffer += ',';
      if (!row.result.switch_times.empty())
        append_number(buffer, row.result.switch_times[0], precision);
      buffer += ',';
      if (!row.result.switch_speeds.empty())
        append_number(buffer, row.result.switch_speeds[0], precision);
    }
    if (uehara) {
      buffer += ',';
      append_number(buffer, *row.uehara_depth, precision);
    }
    if (spread) {  // empty where the impact did not stop
      buffer += ',';
      if (row.spread) append_number(buffer, row.spread->depth, precision);
      buffer += ',';
      if (row.spread) append_number(buffer, row.spread->time, precision);
    }
    if (form) {
      buffer += ',';
      if (row.form_spread) append_number(buffer, row.form_spread->depth, precision);
      buffer += ',';
      if (row.form_spread) append_number(buffer, row.form_spread->time, precision);
    }
    buffer += '\n';
    if (buffer.size() > (1 << 16)) {
      out << buffer;
      buffer.clear();
    }
  }
  out << buffer;
}

void write_json(std::ostream& out, const models::PonceletModel& model,
                std::span<const Prediction> rows) {
  using json = nlohmann::ordered_json;
  const bool switches = has_switch(model);
  json doc;
  doc["model"] = model.describe();
  doc["units"] = {{"v0", "m/s"},
                  {"depth", "m"},
                  {"t_stop", "s"},
                  {"t_switch", "s"},
                  {"v_switch", "m/s"},
                  {"uehara_depth", "m"},
                  {"depth_sigma", "m"},
                  {"t_stop_sigma", "s"},
                  {"depth_form_sigma", "m"},
                  {"t_stop_form_sigma", "s"}};
  json list = json::array();
  for (const auto& row : rows) {
    json r = {{"v0", row.v0},
              {"depth", row.result.depth},
              {"t_stop", row.result.time},
              {"end", models::to_string(row.result.end)}};
    if (switches && !row.result.switch_times.empty()) r["t_switch"] = row.result.switch_times[0];
    if (switches && !row.result.switch_speeds.empty()) r["v_switch"] = row.result.switch_speeds[0];
    if (row.uehara_depth) r["uehara_depth"] = *row.uehara_depth;
    if (row.spread) {
      r["depth_sigma"] = row.spread->depth;
      r["t_stop_sigma"] = row.spread->time;
    }
    if (row.form_spread) {
      r["depth_form_sigma"] = row.form_spread->depth;
      r["t_stop_form_sigma"] = row.form_spread->time;
    }
    list.push_back(std::move(r));
  }
  doc["rows"] = std::move(list);
  out << doc.dump(1) << '\n';
}

void write_trajectory_csv(std::ostream& out, const models::PonceletModel& model, double v0,
                          const models::Trajectory& trajectory, int precision) {
  std::string buffer = fmt::format(
      "# trajectory of the Poncelet model {}\n# mass={:.17g}\n# v0={:.17g}\n# g={:.17g}\nt,z,v,F\n",
      model.describe(), model.mass, v0, model.gravity);
  for (std::size_t i = 0; i < trajectory.time.size(); ++i) {
    fmt::format_to(std::back_inserter(buffer), "{:.{}g},{:.{}g},{:.{}g},{:.{}g}\n",
                   trajectory.time[i], precision, trajectory.depth[i], precision,
                   trajectory.speed[i], precision, trajectory.force[i], precision);
  }
  out << buffer;
}

TransferResult transfer_model(const models::PonceletModel& model,
                              const models::ParameterCovariance* covariance,
                              const TransferRequest& request) {
  const double d0 = request.from_diameter, d1 = request.to_diameter;
  if (!(d0 > 0.0 && d0 <= 1e3))
    throw std::invalid_argument(
        "the calibrated projectile's diameter is not known: the model file has no "
        "\"projectile\" (give --from-diameter)");
  if (!(d1 > 0.0 && d1 <= 1e3))
    throw std::invalid_argument(fmt::format("--to-diameter = {}: expected (0, 1e3] m", d1));
  const double rho = model.mass / models::sphere_volume(d0);
  const double rho1 = request.to_density > 0.0 ? request.to_density : rho;
  if (!(rho1 > 0.0 && rho1 <= 1e6))
    throw std::invalid_argument(fmt::format("--to-density = {}: expected (0, 1e6] kg/m^3", rho1));
  for (double r : {request.friction_ratio, request.grain_density_ratio})
    if (!(r > 0.0 && r <= 1e3))
      throw std::invalid_argument(fmt::format("a ratio of {}: expected (0, 1e3]", r));
  const models::ImpactSetup from{d0, rho, 1.0, 1.0};
  const models::ImpactSetup to{d1, rho1, request.grain_density_ratio, request.friction_ratio};
  TransferResult out;
  if (request.law == "fitted") {
    if (request.others.empty())
      throw std::invalid_argument(
          "the fitted law needs calibrations at other diameters (--law-model FILE ...)");
    if (rho1 != rho || request.friction_ratio != 1.0 || request.grain_density_ratio != 1.0)
      throw std::invalid_argument(
          "the fitted law has size exponents only: keep the density and the grains, or use "
          "--law katsuragi-durian or uehara");
    std::vector<models::PonceletModel> models{model};
    std::vector<const models::ParameterCovariance*> covariances{covariance};
    std::vector<double> diameters{d0};
    for (const auto& c : request.others) {
      models.push_back(c.model);
      covariances.push_back(c.covariance ? &*c.covariance : nullptr);
      diameters.push_back(c.diameter);
    }
    const auto fit = models::fit_size_law(models, covariances, diameters, d1);
    out.model = fit.result.model;
    out.covariance = fit.result.covariance;
    std::string exps;
    for (std::size_t i = 0; i < fit.names.size(); ++i)
      exps += fmt::format("{}{} ∝ D^{:.3f}", i ? ", " : "", fit.names[i], fit.exponents[i]);
    out.summary = fmt::format("fitted law over {} diameters: {}", diameters.size(), exps);
  } else {
    const models::ScalingLaw* law = models::find_scaling_law(request.law);
    if (!law) {
      std::string names;
      for (const auto& l : models::scaling_laws()) names += std::string(l.name) + ", ";
      throw std::invalid_argument("--law = " + request.law + ": expected " + names + "or fitted");
    }
    const models::ScaleFactors s = law->factors(from, to);
    auto t = models::transfer(model, covariance, from, to, s);
    out.model = std::move(t.model);
    out.covariance = std::move(t.covariance);
    out.summary = fmt::format("{} ({}; {}): h x {:.4g}, force x {:.4g}, lengths x {:.4g}",
                              law->name, law->formula, law->reference, s.h, s.force, s.length);
  }
  out.summary += fmt::format(
      "; D {:g} -> {:g} m, rho_p {:.5g} -> {:.5g} kg/m^3, mass {:.5g} -> "
      "{:.5g} kg",
      d0, d1, rho, rho1, model.mass, out.model.mass);
  return out;
}

}  // namespace gi::predict
