// predict_depth: final depth and stopping time of new impacts from a calibrated Poncelet model.

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "generated/version.hpp"
#include "models/cvode_integrator.hpp"
#include "models/depth_space_solver.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/input_error.hpp"
#include "src/model_io/model_file.hpp"
#include "src/io/tool_main.hpp"
#include "src/predict_depth/prediction.hpp"

namespace {

using gi::io::InputError;

// Speeds and heights as typed: every item one finite number in its range.
std::vector<double> parse_list(const std::string& option, const std::vector<std::string>& items) {
  std::vector<double> out;
  for (const auto& item : items) out.push_back(gi::io::parse_option_number(option, item));
  return out;
}

std::vector<double> parse_range(const std::string& text) {
  // start:stop:count, count >= 1 evenly spaced values including both ends.
  const auto first = text.find(':'), second = text.find(':', first + 1);
  if (first == std::string::npos || second == std::string::npos ||
      text.find(':', second + 1) != std::string::npos)
    throw InputError("--v0-range", "", text, "expected START:STOP:COUNT, e.g. 1:10:10");
  const double start = gi::io::parse_option_number("--v0-range START", text.substr(0, first));
  const double stop =
      gi::io::parse_option_number("--v0-range STOP", text.substr(first + 1, second - first - 1));
  const double count_value =
      gi::io::parse_option_number("--v0-range COUNT", text.substr(second + 1));
  if (!(count_value >= 1 && count_value <= 1e8 && std::floor(count_value) == count_value))
    throw InputError("--v0-range", "COUNT", text.substr(second + 1),
                     "expected a whole number in [1, 1e8]");
  const long count = static_cast<long>(count_value);
  std::vector<double> out(static_cast<std::size_t>(count));
  for (long i = 0; i < count; ++i)
    out[i] = count == 1 ? start : start + (stop - start) * static_cast<double>(i) / (count - 1);
  return out;
}

// "z_max = inf: must be ..." from a validate() as the option that set it: "--z-max = inf: ...".
std::string option_message(std::string message) {
  const auto end = message.find(' ');
  for (std::size_t i = 0; i < end && i < message.size(); ++i)
    if (message[i] == '_') message[i] = '-';
  return "--" + message;
}

struct Arguments {
  std::string model_path;
  std::vector<std::string> speeds;
  std::vector<std::string> ranges;
  std::vector<std::string> heights;
  std::string method = "exact";
  std::string cvode_method = "adams";
  double rtol = 1e-10;
  std::string format = "csv";
  std::string output;
  std::string trajectory;
  int samples = 1000;
  double z_max = 10.0, t_max = 100.0;
  std::optional<double> mu, rho_p, rho_g, diameter;
  int precision = 10;
  bool uncertainty = false;
  // Transfer to another projectile (models/scaling_law.hpp).
  std::optional<double> to_diameter, to_density, from_diameter;
  double friction_ratio = 1.0, grain_density_ratio = 1.0;
  std::string law = "katsuragi-durian";
  std::vector<std::string> law_models;
  std::string transfer_out;
};

// --to-diameter: the model file's model carried to the new projectile in place, its covariance
// with it (the form error is relative and stays); says how on stderr, writes --transfer-out.
void transfer(const Arguments& a, gi::io::ModelDocument& document) {
  gi::predict::TransferRequest request;
  request.law = a.law;
  request.from_diameter = a.from_diameter.value_or(document.diameter.value_or(0.0));
  request.to_diameter = *a.to_diameter;
  request.to_density = a.to_density.value_or(0.0);
  request.friction_ratio = a.friction_ratio;
  request.grain_density_ratio = a.grain_density_ratio;
  for (const auto& path : a.law_models) {
    auto other = gi::io::read_model_document(path);
    if (!other.diameter)
      throw InputError(path, "projectile", "",
                       "missing; the fitted law needs each model's diameter");
    request.others.push_back(
        {std::move(other.model), std::move(other.covariance), *other.diameter});
  }
  if (!a.law_models.empty() && a.law != "fitted")
    throw InputError("--law-model", "", a.law_models.front(), "only with --law fitted");
  auto t = gi::predict::transfer_model(
      document.model, document.covariance ? &*document.covariance : nullptr, request);
  std::cerr << "predict_depth: transferred by " << t.summary << '\n';
  document.model = std::move(t.model);
  document.covariance = std::move(t.covariance);
  document.diameter = request.to_diameter;
  if (!a.transfer_out.empty()) {
    gi::io::AtomicFile file(a.transfer_out);
    auto doc = gi::io::document_to_json(document);
    doc["transfer"] = t.summary;
    file.stream() << doc.dump(2) << '\n';
    file.commit();
  }
}

int run(const Arguments& a) {
  if (!a.output.empty() && a.output != "-") gi::io::check_output_file(a.output, "-o");
  if (!a.trajectory.empty()) gi::io::check_output_file(a.trajectory, "--trajectory");
  if (!a.transfer_out.empty()) {
    if (!a.to_diameter)
      throw InputError("--transfer-out", "", a.transfer_out, "needs --to-diameter");
    gi::io::check_output_file(a.transfer_out, "--transfer-out");
  }
  auto document = gi::io::read_model_document(a.model_path);
  if (a.to_diameter) transfer(a, document);
  const auto& model = document.model;
  if (a.uncertainty && !document.covariance && !document.form_error)
    throw InputError(a.model_path, "covariance", "",
                     "missing, and so is form_error; --uncertainty needs the fit's parameter "
                     "covariance (poncelet_fit writes it beside \"model\" when every parameter "
                     "is identifiable) or the form's error (written for a fit to 3 or more "
                     "traces)");

  std::vector<double> speeds = parse_list("--v0", a.speeds);
  for (double v : speeds)
    if (!gi::models::kSpeedRange.contains(v))
      throw InputError("--v0", "", fmt::format("{}", v),
                       "expected speeds " + gi::models::describe(gi::models::kSpeedRange, "m/s"));
  for (const auto& r : a.ranges)
    for (double v : parse_range(r)) {
      if (!gi::models::kSpeedRange.contains(v))
        throw InputError("--v0-range", "", r,
                         "expected speeds " + gi::models::describe(gi::models::kSpeedRange, "m/s"));
      speeds.push_back(v);
    }
  for (double h : parse_list("--drop-height", a.heights)) {
    const double v = std::sqrt(2.0 * model.gravity * h);
    if (!(h >= 0.0) || !gi::models::kSpeedRange.contains(v))
      throw InputError("--drop-height", "", fmt::format("{}", h),
                       "expected a height >= 0 (m) that gives a speed " +
                           gi::models::describe(gi::models::kSpeedRange, "m/s"));
    speeds.push_back(v);
  }
  if (speeds.empty())
    throw InputError(
        "no impact speed given; use --v0 LIST, --v0-range "
        "START:STOP:COUNT or --drop-height LIST (see --help)");

  gi::predict::PredictOptions options;
  options.method = a.method == "cvode" ? gi::predict::Method::cvode : gi::predict::Method::exact;
  options.cvode.method =
      a.cvode_method == "bdf" ? gi::models::CvodeMethod::bdf : gi::models::CvodeMethod::adams;
  options.cvode.rel_tol = a.rtol;
  options.limits = {a.z_max, a.t_max};
  for (const auto& e : options.limits.validate()) throw InputError(option_message(e));
  for (const auto& e : options.cvode.validate()) throw InputError(option_message(e));

  const int given =
      a.mu.has_value() + a.rho_p.has_value() + a.rho_g.has_value() + a.diameter.has_value();
  if (given != 0 && given != 4)
    throw InputError("Uehara's law needs all of --mu, --rho-p, --rho-g and --diameter");
  if (given == 4) {
    options.uehara = gi::models::UeharaMaterial{*a.mu, *a.rho_p, *a.rho_g, *a.diameter};
    for (const auto& e : options.uehara->validate()) throw InputError(option_message(e));
  }

  if (a.uncertainty) {
    options.covariance = std::move(document.covariance);
    options.form_error = document.form_error;
  }

  const auto rows = gi::predict::predict(model, speeds, options);

  std::size_t fallbacks = 0;
  for (const auto& r : rows)
    if (!r.note.empty() && fallbacks++ < 3)
      std::cerr << fmt::format("predict_depth: warning: v0 = {} m/s: {}\n", r.v0, r.note);
  if (fallbacks > 3)
    std::cerr << fmt::format("predict_depth: warning: ... {} rows in all from CVODE\n", fallbacks);
  std::size_t unstopped = 0;
  for (const auto& r : rows) unstopped += !r.result.stopped();
  if (unstopped)
    std::cerr << fmt::format(
        "predict_depth: warning: {} of {} impacts did not stop before z_max = {} m or "
        "t_max = {} s (column end); their depth and t_stop are where the bound was reached\n",
        unstopped, rows.size(), a.z_max, a.t_max);

  if (options.covariance) {
    std::size_t without = 0;
    for (const auto& r : rows) without += r.result.stopped() && !r.spread;
    if (without)
      std::cerr << fmt::format(
          "predict_depth: warning: {} of {} rows have no depth_sigma/t_stop_sigma: a model "
          "within 1e-3 sigma of the fitted one did not stop or could not be solved there\n",
          without, rows.size());
  }
  auto emit = [&](std::ostream& out) {
    if (a.format == "json")
      gi::predict::write_json(out, model, rows);
    else
      gi::predict::write_csv(out, model, rows, a.precision);
  };
  if (a.output.empty() || a.output == "-") {
    emit(std::cout);
  } else {
    gi::io::AtomicFile file(a.output);
    emit(file.stream());
    file.commit();
  }

  if (!a.trajectory.empty()) {
    if (speeds.size() != 1)
      throw InputError("--trajectory", "", a.trajectory,
                       fmt::format("needs exactly one speed, got {}", speeds.size()));
    const double v0 = speeds.front();
    gi::models::CvodeIntegrator cvode(options.cvode);
    const auto end = rows.front().result.time;
    std::vector<double> times(static_cast<std::size_t>(a.samples));
    for (int i = 0; i < a.samples; ++i) times[i] = end * 1.05 * i / (a.samples - 1);
    gi::models::Trajectory trajectory;
    cvode.integrate(model, v0, options.limits, times, &trajectory);
    gi::io::AtomicFile file(a.trajectory);
    gi::predict::write_trajectory_csv(file.stream(), model, v0, trajectory, a.precision);
    file.commit();
    std::cerr << fmt::format("predict_depth: trajectory ({} samples) written to {}\n",
                             trajectory.time.size(), a.trajectory);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "predict_depth: final depth and stopping time of impacts from a Poncelet model\n"
      "  m z'' = m g - f(z) - h(z) z'|z'|   (z, v positive downward, z = 0 at first contact)\n"
      "Prints CSV (or JSON) with the columns v0,depth,t_stop,end in SI units; end says\n"
      "whether the projectile stopped or reached --z-max / --t-max.",
      "predict_depth"};
  app.set_version_flag("--version", std::string(gi::version));
  Arguments a;
  app.add_option("model", a.model_path,
                 "model file (JSON, {\"model\": {...}} as written by poncelet_fit; "
                 "schema in docs/model-file.md)")
      ->required();
  app.add_option("--v0", a.speeds, "impact speeds, m/s (comma-separated list)")->delimiter(',');
  app.add_option("--v0-range", a.ranges, "START:STOP:COUNT evenly spaced speeds, m/s");
  app.add_option("--drop-height", a.heights,
                 "free-fall heights above the surface, m (v0 = sqrt(2 g H))")
      ->delimiter(',');
  app.add_option("--method", a.method, "exact (depth-space closed forms/quadrature) or cvode")
      ->check(CLI::IsMember({"exact", "cvode"}))
      ->capture_default_str();
  app.add_option("--cvode-method", a.cvode_method, "adams or bdf (with --method cvode)")
      ->check(CLI::IsMember({"adams", "bdf"}))
      ->capture_default_str();
  app.add_option("--rtol", a.rtol, "CVODE relative tolerance")->capture_default_str();
  app.add_option("--z-max", a.z_max, "depth bound for models that never stop, m")
      ->capture_default_str();
  app.add_option("--t-max", a.t_max, "time bound for models that never stop, s")
      ->capture_default_str();
  app.add_option("--format", a.format, "csv or json")
      ->check(CLI::IsMember({"csv", "json"}))
      ->capture_default_str();
  app.add_option("-o,--output", a.output, "write the table here instead of stdout");
  app.add_option("--precision", a.precision, "significant digits in CSV")
      ->check(CLI::Range(1, 17))
      ->capture_default_str();
  app.add_option("--trajectory", a.trajectory,
                 "write t,z,v,F of the (single) impact to this CSV file (CVODE dense output)");
  app.add_option("--samples", a.samples, "samples in --trajectory, up to 1.05 t_stop")
      ->check(CLI::Range(2, 10000000))
      ->capture_default_str();
  app.add_flag("--uncertainty", a.uncertainty,
               "add depth_sigma and t_stop_sigma, the fit's statistical error (its parameter "
               "covariance from the model file, propagated linearly), and depth_form_sigma and "
               "t_stop_form_sigma, the form's own error (its leave-one-out misses); each where "
               "the model file has it");
  auto* uehara = app.add_option_group("Uehara's law", "all four add the column uehara_depth");
  uehara->add_option("--mu", a.mu, "grain friction coefficient");
  uehara->add_option("--rho-p", a.rho_p, "projectile density, kg/m^3");
  uehara->add_option("--rho-g", a.rho_g, "grain density, kg/m^3");
  uehara->add_option("--diameter", a.diameter, "projectile diameter, m");
  std::vector<std::string> laws;  // the registry's, and the fitted law
  for (const auto& law : gi::models::scaling_laws()) laws.emplace_back(law.name);
  std::string law_names;
  for (const auto& l : laws) law_names += (law_names.empty() ? "" : ", ") + l;
  laws.emplace_back("fitted");
  auto* scale = app.add_option_group("Another projectile",
                                     "carry the model to another sphere by a scaling law before "
                                     "predicting (docs/poncelet-fit.md)");
  scale->add_option("--to-diameter", a.to_diameter, "the new projectile's diameter, m");
  scale->add_option("--to-density", a.to_density,
                    "its density, kg/m^3 (default: the calibrated projectile's)");
  scale
      ->add_option("--law", a.law,
                   law_names +
                       ", or fitted (per-parameter size exponents from --law-model "
                       "calibrations)")
      ->check(CLI::IsMember(laws))
      ->capture_default_str();
  scale->add_option("--law-model", a.law_models,
                    "with --law fitted: a calibration of the same family at another diameter "
                    "(repeatable)");
  scale->add_option("--from-diameter", a.from_diameter,
                    "the calibrated projectile's diameter, m (default: the model file's "
                    "\"projectile\")");
  scale
      ->add_option("--friction-ratio", a.friction_ratio,
                   "the new grains' friction over the calibrated ones'")
      ->capture_default_str();
  scale
      ->add_option("--grain-density-ratio", a.grain_density_ratio,
                   "the new grains' density over the calibrated ones'")
      ->capture_default_str();
  scale->add_option("--transfer-out", a.transfer_out, "also write the carried model file here");
  app.footer(
      "Examples:\n  predict_depth data/models/example-two-regime.json --v0-range 1:10:10\n"
      "  predict_depth fit-D10.json --to-diameter 0.02 --law uehara --v0 1,2,3\n"
      "Exit status: 0 ok, 2 bad input, 3 numerical failure.");

  if (const auto status = gi::io::parse_command_line(app, argc, argv)) return *status;
  return gi::io::run_tool("predict_depth", [&] { return run(a); });
}
