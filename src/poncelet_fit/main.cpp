// poncelet_fit: calibrates the Poncelet drag-law family to impact traces (DEM or measured) and
// compares the regimes.

#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "fitting/calibration.hpp"
#include "fitting/form_error.hpp"
#include "generated/version.hpp"
#include "models/form_registry.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/input_error.hpp"
#include "src/io/tool_main.hpp"
#include "src/model_io/trace_file.hpp"
#include "src/poncelet_fit/report.hpp"

namespace {

using gi::io::InputError;

struct Arguments {
  std::vector<std::string> traces;
  std::optional<double> mass;
  std::string route = "trajectory";
  std::vector<std::string> h_forms, f_forms;
  bool each = false;
  std::string output;
  std::string plot_dir;
  bool no_form_error = false;
  bool quiet = false;
  bool list_forms = false;
  gi::fitting::FitOptions options;
};

// "k [N/m], lambda [m]" for --list-forms; "-" for a form without parameters.
std::string parameter_list(const gi::models::ParametricForm& form) {
  std::string out;
  for (const auto& spec : form.parameter_specs())
    out += fmt::format("{}{} [{}]", out.empty() ? "" : ", ", spec.name, spec.unit);
  return out.empty() ? "-" : out;
}

// One tab-separated row per registered form: kind (h or f), name, whether the form can bring
// the projectile to rest (an f that is not identically zero; h alone never can: it only
// limits the speed), parameters and the law. Scripts read the names from here instead of
// keeping their own list.
void list_forms() {
  std::cout << "kind\tform\tstops\tparameters\tequation\n";
  for (auto name : gi::models::velocity_drag_forms()) {
    const auto h = gi::models::make_velocity_drag(name);
    std::cout << fmt::format("h\t{}\t-\t{}\t{}\n", name, parameter_list(*h), h->equation());
  }
  for (auto name : gi::models::depth_resistance_forms()) {
    const auto f = gi::models::make_depth_resistance(name);
    const bool stops = !f->parameter_specs().empty();
    std::cout << fmt::format("f\t{}\t{}\t{}\t{}\n", name, stops ? "yes" : "no", parameter_list(*f),
                             f->equation());
  }
}

int run(const Arguments& a, const std::vector<std::string>& command) {
  const auto start = std::chrono::steady_clock::now();
  gi::fitting::FitOptions options = a.options;
  options.route = a.route == "force" ? gi::fitting::Route::force : gi::fitting::Route::trajectory;
  for (const auto& e : options.validate()) throw InputError("--" + e);
  gi::io::check_names(a.h_forms, gi::models::velocity_drag_forms(), "--h", "form");
  gi::io::check_names(a.f_forms, gi::models::depth_resistance_forms(), "--f", "form");
  const auto& h_forms = a.h_forms;
  const auto& f_forms = a.f_forms;
  if (a.traces.empty()) throw InputError("no trace given; pass one or more files (see --help)");
  if (!a.output.empty()) gi::io::check_output_file(a.output, "-o");
  if (!a.plot_dir.empty()) gi::io::make_output_directory(a.plot_dir, "--plot");

  const std::size_t most = gi::fitting::largest_family_size();
  std::vector<gi::fitting::Trace> traces;
  for (const auto& path : a.traces)
    traces.push_back(
        gi::io::read_trace(path, {.mass = a.mass, .v0 = std::nullopt, .min_rows = most + 1}));
  if (options.route == gi::fitting::Route::force)
    for (const auto& t : traces)
      if (!t.has_force())
        throw InputError(t.source, "column F", "",
                         "missing; the force route needs F (or use --route trajectory)");

  const bool show_progress = !a.quiet && isatty(STDERR_FILENO);
  auto fit_set = [&](const std::vector<gi::fitting::Trace>& set, const std::string& what) {
    gi::fitting::FitProgress progress;
    if (show_progress)
      progress = [&](std::size_t k, std::size_t total, const std::string& label) {
        std::cerr << fmt::format("\rponcelet_fit: {} {}/{}: {:<28}", what, k, total, label)
                  << std::flush;
      };
    auto fits = gi::fitting::fit_all(set, options, h_forms, f_forms, progress);
    if (show_progress) std::cerr << "\r" << std::string(72, ' ') << "\r" << std::flush;
    return fits;
  };

  const auto fits = fit_set(traces, traces.size() > 1 ? "joint fit" : "fit");
  gi::fit_tool::print_table(std::cout, fits, traces);

  nlohmann::ordered_json per_trace = nlohmann::ordered_json::array();
  if (a.each && traces.size() > 1) {
    // Per-speed fits of the jointly best family, and each trace's own best.
    std::vector<gi::fitting::CandidateFit> sweep;
    for (std::size_t i = 0; i < traces.size(); ++i) {
      const std::vector<gi::fitting::Trace> one{traces[i]};
      const auto own = fit_set(one, fmt::format("trace {}/{}", i + 1, traces.size()));
      for (const auto& c : own)
        if (c.family.label() == fits.front().family.label()) sweep.push_back(c);
      nlohmann::ordered_json entry;
      entry["file"] = traces[i].source;
      entry["v0"] = traces[i].v0;
      entry["best"] = own.front().family.label();
      entry["candidates"] = nlohmann::ordered_json::array();
      for (const auto& c : own) entry["candidates"].push_back(gi::fit_tool::candidate_json(c, one));
      per_trace.push_back(entry);
    }
    std::cout << '\n';
    gi::fit_tool::print_sweep(std::cout, sweep, traces);
    std::cout.flush();
  }

  // The first-ranked form's out-of-sample error, each trace left out in turn (3 or more).
  std::optional<gi::models::FormError> form_error;
  if (traces.size() >= 3 && !a.no_form_error) {
    if (show_progress) std::cerr << "\rponcelet_fit: leave-one-out of the first form" << std::flush;
    form_error = gi::fitting::leave_one_out(traces, fits.front().family, options);
    if (show_progress) std::cerr << "\r" << std::string(72, ' ') << "\r" << std::flush;
    if (form_error)
      std::cout << fmt::format(
          "form error of {} (each of the {} traces left out of the fit and predicted): depth "
          "{:.2f} %, t_stop {:.2f} % (rms); the honest error bar of a prediction, beside the "
          "fit's sigma\n",
          fits.front().family.label(), form_error->traces, 100.0 * form_error->depth,
          100.0 * form_error->t_stop);
    else
      std::cout << fmt::format("form error of {}: not known (a left-out prediction did not stop)\n",
                               fits.front().family.label());
  }

  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!a.output.empty()) {
    auto doc = gi::fit_tool::fit_document(fits, traces, {command, options, seconds, form_error});
    if (!per_trace.empty()) doc["per_trace"] = per_trace;
    gi::io::AtomicFile file(a.output);
    file.stream() << doc.dump(2) << '\n';
    file.commit();
    if (!a.quiet)
      std::cerr << "poncelet_fit: model (" << fits.front().family.label() << ") written to "
                << a.output << '\n';
  }
  if (!a.plot_dir.empty()) {
    const auto files = gi::fit_tool::write_plots(a.plot_dir, fits, traces);
    if (!a.quiet)
      std::cerr << fmt::format("poncelet_fit: {} figures written to {}/\n", files.size(),
                               a.plot_dir);
  }
  if (!a.quiet) std::cerr << fmt::format("poncelet_fit: {:.2f} s\n", seconds);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "poncelet_fit: calibrate m z'' = m g - f(z) - h(z) z'|z'| to impact traces and compare\n"
      "the regimes. By default every h form (constant, two-regime) is combined with every f\n"
      "form (none, linear, quadratic, exponential), fitted jointly to all traces, and ranked by\n"
      "BIC; the best becomes the output file's \"model\" (readable by predict_depth).",
      "poncelet_fit"};
  app.set_version_flag("--version", std::string(gi::version));
  Arguments a;
  app.add_option("traces", a.traces,
                 "trace files: HDF5 from dem_run (/trace/t,z,v,F; attributes mass, v0) or CSV "
                 "(header t,z[,v][,F]; '# mass=...' lines)");
  app.add_option("--trace", a.traces, "a trace file (repeatable; same as a positional)");
  app.add_option("--mass", a.mass, "projectile mass, kg (overrides the files')")
      ->check(CLI::PositiveNumber);
  app.add_option("--route", a.route,
                 "trajectory (CVODE, fit z(t), v(t)) or force (regress F on f(z) + h(z) v^2)")
      ->check(CLI::IsMember({"trajectory", "force"}))
      ->capture_default_str();
  app.add_option("--h", a.h_forms, "h forms to try (comma-separated; default all)")->delimiter(',');
  app.add_option("--f", a.f_forms, "f forms to try (comma-separated; default all)")->delimiter(',');
  app.add_flag("--each", a.each, "also fit each trace on its own (per-speed sweep table)");
  app.add_option("-o,--output", a.output,
                 "write the model file (JSON) with the fit metadata and candidates");
  app.add_option("--plot", a.plot_dir, "write SVG figures of the fit to this directory");
  auto& o = a.options;
  app.add_option("--global", o.global.algorithm,
                 "global stage: none or an NLopt GN_ algorithm (GN_CRS2_LM, GN_DIRECT_L, GN_ISRES, "
                 "GN_ESCH, ...)")
      ->capture_default_str();
  app.add_option("--local", o.local.algorithm,
                 "local polish: LM (Levenberg-Marquardt) or an NLopt LN_ algorithm (LN_BOBYQA, "
                 "LN_NELDERMEAD, LN_SBPLX, ...)")
      ->capture_default_str();
  app.add_option("--global-evals", o.global.max_evaluations,
                 "evaluation budget of the global stage")
      ->capture_default_str();
  app.add_option("--local-evals", o.local.max_evaluations, "evaluation budget of the local polish")
      ->capture_default_str();
  app.add_option("--seed", o.global.seed, "seed of the stochastic global algorithms")
      ->capture_default_str();
  app.add_option("--rtol", o.rtol,
                 "CVODE relative tolerance of the polish and the reported misfits")
      ->capture_default_str();
  app.add_option("--search-samples", o.search_samples, "samples per trace in the global stage")
      ->capture_default_str();
  app.add_option("--weight-z", o.weight_z,
                 "scale of the z residuals, m (default: the trace's depth)");
  app.add_option("--weight-v", o.weight_v, "scale of the v residuals, m/s (default: v0)");
  app.add_option("--force-points", o.force_points, "force route: time-averaged points per trace")
      ->capture_default_str();
  app.add_flag("--no-form-error", a.no_form_error,
               "skip the leave-one-out form error (done by default for 3 or more traces: the "
               "first-ranked form refitted without each trace)");
  app.add_flag("-q,--quiet", a.quiet, "no progress or summary on stderr");
  app.add_flag("--list-forms", a.list_forms,
               "print the h and f forms (tab-separated: kind, form, stops, parameters, "
               "equation) and exit");
  app.footer(
      "Examples:\n"
      "  poncelet_fit traces/v3.h5 -o model.json --plot figures\n"
      "  poncelet_fit a.csv b.csv --each --h two-regime --f linear\n"
      "  poncelet_fit trace.csv --route force\n"
      "  poncelet_fit --list-forms\n"
      "Exit status: 0 ok, 2 bad input, 3 numerical failure.");
  if (const auto status = gi::io::parse_command_line(app, argc, argv)) return *status;
  if (a.list_forms) {
    list_forms();
    return 0;
  }
  std::vector<std::string> command(argv, argv + argc);
  return gi::io::run_tool("poncelet_fit", [&] { return run(a, command); });
}
