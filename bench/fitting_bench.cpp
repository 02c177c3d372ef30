// Calibration cost against parameter error: each route and algorithm pair on a 5000-sample
// trace of the two-regime h with linear f (h1 = 1.6, h2 = 0.55 kg/m, z_s = 12 mm, k = 60 N/m,
// m = 0.0509 kg, v0 = 3 m/s), clean and with noise (20 µm in z, 2 mm/s in v, 5 mN in F).
// Run: scripts/run-bench fitting. `fitting_bench --write-traces DIR` writes the two traces as
// CSV (DIR/clean.csv, DIR/noisy.csv) for bench/scipy_fit.py, the SciPy comparison.

#include <fmt/format.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "fitting/calibration.hpp"
#include "fitting/synthetic_trace.hpp"
#include "src/model_io/trace_file.hpp"

using namespace gi;

int main(int argc, char** argv) {
  std::string trace_dir;
  CLI::App app{
      "Calibration cost against parameter error: each route and algorithm of poncelet_fit on a "
      "5000-sample synthetic trace (two-regime h, linear f), clean and noisy; a Markdown table "
      "on stdout."};
  app.add_option("--write-traces", trace_dir,
                 "only write the two traces as DIR/clean.csv and DIR/noisy.csv (for "
                 "bench/scipy_fit.py) and stop")
      ->check(CLI::ExistingDirectory);
  CLI11_PARSE(app, argc, argv);
  const std::vector<double> truth = {1.6, 0.55, 0.012, 60.0};
  const fitting::ModelFamily family("two-regime", "linear");
  const auto model = family.model(truth, 0.0509, 9.81);
  struct Case {
    std::string name;
    fitting::Trace trace;
  };
  const std::vector<Case> traces = {
      {"clean", fitting::synthesize_trace(model, 3.0, {.samples = 5000})},
      {"noisy",
       fitting::synthesize_trace(
           model, 3.0,
           {.samples = 5000, .noise_z = 2e-5, .noise_v = 2e-3, .noise_F = 5e-3, .seed = 1})}};
  if (!trace_dir.empty()) {
    for (const auto& c : traces) io::write_trace_csv(trace_dir + "/" + c.name + ".csv", c.trace);
    return 0;
  }
  struct Setup {
    fitting::Route route;
    std::string global, local;
    bool start_from_force;
  };
  const std::vector<Setup> setups = {
      {fitting::Route::trajectory, "GN_CRS2_LM", "LM", true},
      {fitting::Route::trajectory, "GN_CRS2_LM", "LM", false},
      {fitting::Route::trajectory, "GN_CRS2_LM", "LM", true},  // without the F column
      {fitting::Route::trajectory, "GN_DIRECT_L", "LM", true},
      {fitting::Route::trajectory, "GN_CRS2_LM", "LN_BOBYQA", true},
      {fitting::Route::trajectory, "GN_CRS2_LM", "LN_NELDERMEAD", true},
      {fitting::Route::trajectory, "GN_ISRES", "LM", true},
      {fitting::Route::force, "GN_CRS2_LM", "LN_BOBYQA", false},
      {fitting::Route::force, "GN_DIRECT_L", "LN_BOBYQA", false},
  };
  fmt::print("## Calibration of two-regime h + linear f to one 5000-sample trace\n\n");
  fmt::print(
      "Error: max over h1, h2, z_s, k of |fitted/true - 1|; time: best of 3 runs, the whole\n");
  fmt::print("fit_family call (bounds, search, uncertainties, final misfits).\n\n");
  fmt::print(
      "The second 'start from force fit' row of each trace drops the F column: the start then\n");
  fmt::print("comes from m (g - dv/dt).\n\n");
  fmt::print(
      "| trace | route | global | local | start from force fit | evaluations | ms | max rel. error "
      "| h1 | h2 | z_s | k |\n");
  fmt::print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  for (const auto& c : traces) {
    for (std::size_t k = 0; k < setups.size(); ++k) {
      const auto& s = setups[k];
      fitting::Trace input = c.trace;
      if (k == 2) input.F.clear();
      fitting::FitOptions o;
      o.route = s.route;
      o.global.algorithm = s.global;
      o.local.algorithm = s.local;
      if (s.local != "LM") o.local.max_evaluations = 3000;
      o.start_from_force = s.start_from_force;
      double best_seconds = 1e9;
      fitting::CandidateFit fit(family);
      for (int run = 0; run < 3; ++run) {
        const auto start = std::chrono::steady_clock::now();
        fit = fitting::fit_family({input}, family, o);
        best_seconds = std::min(
            best_seconds,
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      }
      double worst = 0.0;
      std::vector<double> err(4);
      for (std::size_t i = 0; i < 4; ++i) {
        err[i] = std::abs(fit.theta[i] / truth[i] - 1.0);
        worst = std::max(worst, err[i]);
      }
      fmt::print(
          "| {} | {} | {} | {} | {} | {} | {:.1f} | {:.1e} | {:.1e} | {:.1e} | {:.1e} | {:.1e} |\n",
          c.name, fitting::to_string(s.route), s.global, s.local,
          s.route == fitting::Route::trajectory
              ? (s.start_from_force ? (k == 2 ? "yes, from v(t)" : "yes") : "no")
              : "—",
          fit.evaluations, best_seconds * 1e3, worst, err[0], err[1], err[2], err[3]);
    }
  }
  return 0;
}
