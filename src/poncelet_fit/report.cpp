#include "src/poncelet_fit/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "generated/version.hpp"
#include "models/cvode_integrator.hpp"
#include "src/io/atomic_file.hpp"
#include "src/model_io/model_file.hpp"
#include "src/io/svg_plot.hpp"

namespace gi::fit_tool {

namespace {
std::string with_sigma(const fitting::ParameterEstimate& p) {
  const std::string name = p.spec.name.substr(2);
  if (!p.identifiable) return fmt::format("{}={:.4g} (n.i.)", name, p.value);
  if (!std::isfinite(p.sigma) || p.sigma == 0.0) return fmt::format("{}={:.4g}", name, p.value);
  return fmt::format("{}={:.4g}±{:.2g}", name, p.value, p.sigma);
}

// A value that is not known (a σ of a parameter the data cannot pin down, the speed misfit of
// a trace without speeds) is left out of the file rather than written as null.
void put_finite(nlohmann::ordered_json& object, const char* key, double x) {
  if (std::isfinite(x)) object[key] = x;
}
}  // namespace

void print_table(std::ostream& out, const std::vector<fitting::CandidateFit>& fits,
                 const std::vector<fitting::Trace>& traces) {
  if (fits.empty()) return;
  out << fmt::format(
      "Regime comparison ({} route, {} trace{}; the candidates the data support first, each "
      "group by BIC; n.i. = not identifiable)\n",
      fitting::to_string(fits.front().route), traces.size(), traces.size() == 1 ? "" : "s");
  out << fmt::format("{:>2} {:<24} {:<60} {:>9} {:>9} {:>8} {:>11} {:>11} {:>15}\n", "#", "h + f",
                     "parameters (SI) ± 1σ", "rms z mm", "rms v m/s", "rms F N", "AIC", "BIC",
                     "depth mm fit/trace");
  int rank = 0;
  for (const auto& f : fits) {
    std::string params;
    for (const auto& p : f.parameters) params += (params.empty() ? "" : " ") + with_sigma(p);
    double rz = 0, rv = 0, rF = 0;
    for (const auto& m : f.per_trace) {
      rz += m.rms_z * m.rms_z;
      rv += m.rms_v * m.rms_v;
      rF += m.rms_F * m.rms_F;
    }
    const double k = double(std::max<std::size_t>(f.per_trace.size(), 1));
    const auto& first = f.per_trace.front();
    const std::string depth =
        first.model_stopped
            ? fmt::format("{:.2f}/{:.2f}", first.model_depth * 1e3, first.trace_depth * 1e3)
            : fmt::format("no stop/{:.2f}", first.trace_depth * 1e3);
    // A column the traces lack (no v, no F) or a misfit that is not a number shows "-".
    auto cell = [](double x, int width, int digits) {
      return std::isfinite(x) ? fmt::format("{:>{}.{}f}", x, width, digits)
                              : fmt::format("{:>{}}", "-", width);
    };
    out << fmt::format("{:>2} {:<24} {:<60} {} {} {} {} {} {:>15}\n", ++rank, f.family.label(),
                       params, cell(std::sqrt(rz / k) * 1e3, 9, 4), cell(std::sqrt(rv / k), 9, 5),
                       cell(std::sqrt(rF / k), 8, 4), cell(f.aic, 11, 1), cell(f.bic, 11, 1),
                       depth);
    const double z_s = f.value("h.z_s");
    if (std::isfinite(z_s)) {
      out << fmt::format("   {:<24} switch at z_s = {:.2f} mm", "", z_s * 1e3);
      if (first.switch_speed) out << fmt::format(", v = {:.3f} m/s", *first.switch_speed);
      const double h2 = f.value("h.h2");
      if (h2 > 0) out << fmt::format(", h1/h2 = {:.3g}", f.value("h.h1") / h2);
      out << '\n';
    }
    if (!f.unsupported.empty()) {
      std::string why;
      for (const auto& u : f.unsupported) why += (why.empty() ? "" : "; ") + u;
      out << fmt::format("   {:<24} ranked below the supported: {}\n", "", why);
    }
  }
  for (const auto& w : fits.front().warnings) out << "warning (best): " << w << '\n';
  out << "depth: the first trace's, fitted model (exact path) / trace; rms over all traces\n";
  out << fmt::format(
      "AIC, BIC: a misfit below the route's resolution (rms {:.2g}) counts as that floor\n",
      fits.front().misfit_floor);
  out.flush();
}

void print_sweep(std::ostream& out, const std::vector<fitting::CandidateFit>& per_trace,
                 const std::vector<fitting::Trace>& traces) {
  if (per_trace.empty()) return;
  out << fmt::format("Per-speed fits of {} ({} route)\n", per_trace.front().family.label(),
                     fitting::to_string(per_trace.front().route));
  out << fmt::format("{:>8}", "v0 m/s");
  for (const auto& p : per_trace.front().parameters)
    out << fmt::format(" {:>22}", p.spec.name + " " + p.spec.unit);
  out << fmt::format(" {:>10} {:>10}\n", "depth mm", "trace mm");
  for (std::size_t i = 0; i < per_trace.size(); ++i) {
    out << fmt::format("{:>8.3f}", traces[i].v0);
    for (const auto& p : per_trace[i].parameters)
      out << fmt::format(" {:>22}", std::isfinite(p.sigma) && p.identifiable
                                        ? fmt::format("{:.4g}±{:.2g}", p.value, p.sigma)
                                        : fmt::format("{:.4g} (n.i.)", p.value));
    out << fmt::format(" {:>10.2f} {:>10.2f}\n", per_trace[i].per_trace.front().model_depth * 1e3,
                       traces[i].max_depth() * 1e3);
  }
}

namespace {
nlohmann::ordered_json covariance_json(const fitting::CandidateFit& fit) {
  const std::size_t p = fit.parameters.size();
  if (fit.covariance.size() != p * p || p == 0) return nullptr;
  models::ParameterCovariance c;
  for (const auto& q : fit.parameters) c.names.push_back(q.spec.name);
  c.matrix = fit.covariance;
  return io::covariance_to_json(c);
}
}  // namespace

nlohmann::ordered_json candidate_json(const fitting::CandidateFit& fit,
                                      const std::vector<fitting::Trace>& traces) {
  nlohmann::ordered_json c;
  c["h"] = fit.family.h_form();
  c["f"] = fit.family.f_form();
  c["model"] = io::model_to_json(fit.model(traces.front()));
  nlohmann::ordered_json params = nlohmann::ordered_json::object();
  for (const auto& p : fit.parameters) {
    nlohmann::ordered_json entry = {{"value", p.value}};
    put_finite(entry, "sigma", p.sigma);
    entry["unit"] = p.spec.unit;
    entry["identifiable"] = p.identifiable;
    entry["at_bound"] = p.at_bound;
    entry["bounds"] = {p.spec.lower, p.spec.upper};
    params[p.spec.name] = std::move(entry);
  }
  c["parameters"] = params;
  if (auto cov = covariance_json(fit); !cov.is_null()) c["covariance"] = std::move(cov);
  put_finite(c, "rss", fit.rss);
  c["residuals"] = fit.residuals;
  c["misfit_floor"] = fit.misfit_floor;
  c["supported"] = fit.unsupported.empty();
  c["unsupported_because"] = fit.unsupported;
  put_finite(c, "aic", fit.aic);
  put_finite(c, "bic", fit.bic);
  c["evaluations"] = fit.evaluations;
  c["seconds"] = fit.seconds;
  c["global_status"] = fit.global_status;
  c["local_status"] = fit.local_status;
  nlohmann::ordered_json per = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < fit.per_trace.size(); ++i) {
    const auto& m = fit.per_trace[i];
    nlohmann::ordered_json entry = {{"file", traces[i].source}, {"v0", traces[i].v0}};
    put_finite(entry, "rms_z", m.rms_z);
    put_finite(entry, "rms_v", m.rms_v);
    put_finite(entry, "rms_F", m.rms_F);
    entry["trace_depth"] = m.trace_depth;
    put_finite(entry, "model_depth", m.model_depth);
    put_finite(entry, "model_time", m.model_time);
    entry["model_stopped"] = m.model_stopped;
    if (m.switch_time) put_finite(entry, "switch_time", *m.switch_time);
    if (m.switch_speed) put_finite(entry, "switch_speed", *m.switch_speed);
    per.push_back(std::move(entry));
  }
  c["per_trace"] = per;
  c["warnings"] = fit.warnings;
  return c;
}

nlohmann::ordered_json fit_document(const std::vector<fitting::CandidateFit>& fits,
                                    const std::vector<fitting::Trace>& traces, const RunInfo& run) {
  nlohmann::ordered_json doc;
  const auto& best = fits.front();
  doc["note"] =
      "Calibrated by poncelet_fit: 'model' is the first-ranked candidate (the candidates the data "
      "support first, each group by BIC; fitting/model_selection.hpp); the others are under "
      "'candidates'.";
  doc["model"] = io::model_to_json(best.model(traces.front()));
  if (auto cov = covariance_json(best); !cov.is_null()) doc["covariance"] = std::move(cov);
  if (run.form_error) doc["form_error"] = io::form_error_to_json(*run.form_error);
  // The projectile, when every trace names the same diameter (a scaling law starts from it).
  const double d = traces.front().diameter;
  bool one_diameter = d > 0.0;
  for (const auto& t : traces) one_diameter = one_diameter && t.diameter == d;
  if (one_diameter) doc["projectile"] = io::projectile_to_json(d, best.model(traces.front()).mass);
  nlohmann::ordered_json inputs = nlohmann::ordered_json::array();
  for (const auto& t : traces)
    inputs.push_back({{"file", t.source},
                      {"mass", t.mass},
                      {"v0", t.v0},
                      {"g", t.gravity},
                      {"rows", t.size()},
                      {"has_v", t.has_speed()},
                      {"has_F", t.has_force()}});
  const auto& o = run.options;
  doc["fit"] = {
      {"tool", "poncelet_fit " + std::string(gi::version)},
      {"command", run.command},
      {"inputs", inputs},
      {"route", fitting::to_string(o.route)},
      {"objective", o.route == fitting::Route::trajectory
                        ? "sum of squared residuals of z(t)/z_scale and v(t)/v_scale (CVODE)"
                        : "sum of squared residuals of the time-averaged force F(z, v)"},
      {"global",
       {{"algorithm", o.global.algorithm},
        {"max_evaluations", o.global.max_evaluations},
        {"seed", o.global.seed}}},
      {"local", {{"algorithm", o.local.algorithm}, {"max_evaluations", o.local.max_evaluations}}},
      {"rtol", o.rtol},
      {"best", best.family.label()},
      {"evaluations", best.evaluations},
      {"seconds", run.seconds}};
  nlohmann::ordered_json candidates = nlohmann::ordered_json::array();
  for (const auto& f : fits) candidates.push_back(candidate_json(f, traces));
  doc["candidates"] = candidates;
  return doc;
}

std::vector<std::string> write_plots(const std::string& directory,
                                     const std::vector<fitting::CandidateFit>& fits,
                                     const std::vector<fitting::Trace>& traces,
                                     std::size_t max_candidates) {
  io::make_output_directory(directory, "--plot");
  std::vector<std::string> written;
  for (std::size_t k = 0; k < traces.size(); ++k) {
    const auto& t = traces[k];
    io::Plot zt{fmt::format("depth z(t), v0 = {:.3g} m/s", t.v0), "t (s)", "z (m)", {}};
    io::Plot vt{fmt::format("speed v(t), v0 = {:.3g} m/s", t.v0), "t (s)", "v (m/s)", {}};
    io::Plot vz{fmt::format("speed against depth, v0 = {:.3g} m/s", t.v0), "z (m)", "v (m/s)", {}};
    io::Plot fv{fmt::format("resisting force against speed, v0 = {:.3g} m/s", t.v0),
                "v (m/s)",
                "F (N)",
                {}};
    zt.series.push_back({"trace", t.t, t.z, true});
    if (t.has_speed()) {
      vt.series.push_back({"trace", t.t, t.v, true});
      vz.series.push_back({"trace", t.z, t.v, true});
      if (t.has_force()) fv.series.push_back({"trace", t.v, t.F, true});
    }
    models::CvodeIntegrator cvode(models::CvodeOptions{.rel_tol = 1e-9});
    for (std::size_t c = 0; c < std::min(max_candidates, fits.size()); ++c) {
      models::Trajectory s;
      try {
        cvode.integrate(fits[c].model(t), t.v0, {.max_depth = 1e3, .max_time = t.t.back()}, t.t,
                        &s);
      } catch (const std::exception&) {
        continue;
      }
      const std::string label = (c == 0 ? "best: " : "") + fits[c].family.label();
      zt.series.push_back({label, s.time, s.depth, false});
      vt.series.push_back({label, s.time, s.speed, false});
      vz.series.push_back({label, s.depth, s.speed, false});
      // F against v while moving (at rest the bed only carries the weight).
      io::PlotSeries moving{label, {}, {}, false};
      for (std::size_t i = 0; i < s.time.size(); ++i)
        if (s.speed[i] > 0.0) {
          moving.x.push_back(s.speed[i]);
          moving.y.push_back(s.force[i]);
        }
      fv.series.push_back(moving);
    }
    // Named by speed (fit-v2p5-z-t.svg; "p" for the point), and by the trace's place as well
    // when two traces share a speed.
    std::string speed = fmt::format("{:g}", t.v0);
    std::replace(speed.begin(), speed.end(), '.', 'p');
    std::size_t same = 0;
    for (const auto& other : traces) same += other.v0 == t.v0;
    const std::string stem =
        "fit-v" + speed + (same > 1 ? fmt::format("-{}", k + 1) : std::string());
    for (auto [plot, name] : {std::pair{&zt, "z-t"}, std::pair{&vt, "v-t"}, std::pair{&vz, "v-z"},
                              std::pair{&fv, "F-v"}}) {
      const std::string path =
          (std::filesystem::path(directory) / (stem + "-" + name + ".svg")).string();
      io::write_svg(path, *plot);
      written.push_back(path);
    }
  }
  return written;
}

}  // namespace gi::fit_tool
