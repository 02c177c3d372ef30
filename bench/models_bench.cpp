// Work-precision of the Poncelet solvers: CVODE (Adams, BDF) over rtol 1e-3 ... 1e-12 against
// the depth-space exact path, and the cost of one exact query per form combination.
// Run: scripts/run-bench (prints the command, the machine and the table).

#include <fmt/format.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "models/cvode_integrator.hpp"
#include "models/depth_space_solver.hpp"
#include "models/form_registry.hpp"
#include "models/forms/linear_resistance.hpp"
#include "models/forms/two_regime_drag.hpp"

using namespace gi::models;
using clock_type = std::chrono::steady_clock;

namespace {

// Seconds per call of fn, repeated until at least `min_seconds` have passed.
template <class Fn>
double time_per_call(Fn&& fn, double min_seconds = 0.3) {
  long calls = 0;
  const auto start = clock_type::now();
  double elapsed = 0.0;
  do {
    for (int i = 0; i < 16; ++i) fn();
    calls += 16;
    elapsed = std::chrono::duration<double>(clock_type::now() - start).count();
  } while (elapsed < min_seconds);
  return elapsed / calls;
}

// Minimum and median of `repeats` measurements of time_per_call: this machine's two vCPUs drift
// by tens of per cent from minute to minute, so one measurement says little.
struct Timing {
  double min = 0.0, median = 0.0;
};
template <class Fn>
Timing timing(Fn&& fn, int repeats) {
  std::vector<double> t;
  for (int i = 0; i < repeats; ++i) t.push_back(time_per_call(fn));
  std::sort(t.begin(), t.end());
  const std::size_t n = t.size();
  return {t.front(), n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2])};
}

// Time per exact query (depth and t_stop), v0 cycling 1, 2, ..., 10 m/s.
Timing exact_query_timing(const DepthSpaceSolver& path, const PonceletModel& m,
                          const SolveLimits& limits, int repeats) {
  int k = 0;
  return timing(
      [&] {
        volatile double sink = path.solve(m, 1.0 + (k++ % 10), limits).time;
        (void)sink;
      },
      repeats);
}

PonceletModel paper_like(std::string_view h_form, std::string_view f_form) {
  auto h = make_velocity_drag(h_form);
  if (h_form == "constant") h->set_parameter("h", 0.6);
  if (h_form == "two-regime") h->set_parameters(std::vector{1.6, 0.55, 0.012});
  auto f = make_depth_resistance(f_form);
  if (f_form == "linear") f->set_parameter("k", 60.0);
  if (f_form == "quadratic") f->set_parameter("k", 4000.0);
  if (f_form == "exponential") f->set_parameters(std::vector{3.0, 0.02});
  return PonceletModel(0.0509, 9.81, std::move(h), std::move(f));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Work-precision of the Poncelet solvers: CVODE Adams and BDF over rtol 1e-3 ... 1e-12 "
      "against the exact depth-space path (error in depth and stopping time, time per "
      "trajectory), and the time per exact query of every form combination; Markdown on stdout."};
  int repeats = 5;
  app.add_option("--repeats", repeats, "timings per row; the table shows their minimum and median")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const std::vector<double> speeds = {1.0, 2.0, 5.0, 10.0};
  const auto model = paper_like("two-regime", "linear");
  const DepthSpaceSolver exact;

  fmt::print("## CVODE work-precision: two-regime h (1.6, 0.55 kg/m, z_s = 12 mm), f = 60 z N,\n");
  fmt::print(
      "## m = 0.0509 kg, v0 = 1, 2, 5, 10 m/s; error = max relative error vs the exact path\n\n");
  fmt::print(
      "| method | rtol | steps | max rel. error d | max rel. error t_stop | µs / trajectory, min "
      "| median of {} |\n",
      repeats);
  fmt::print("| --- | --- | --- | --- | --- | --- | --- |\n");
  std::vector<ImpactResult> reference;
  for (double v0 : speeds) reference.push_back(exact.solve(model, v0));
  for (auto method : {CvodeMethod::adams, CvodeMethod::bdf}) {
    for (int e = 3; e <= 12; ++e) {
      const double rtol = std::pow(10.0, -e);
      CvodeIntegrator cvode(CvodeOptions{.method = method, .rel_tol = rtol});
      double err_d = 0.0, err_t = 0.0;
      long steps = 0;
      for (std::size_t i = 0; i < speeds.size(); ++i) {
        const auto r = cvode.integrate(model, speeds[i]);
        err_d = std::max(err_d, std::abs(r.depth / reference[i].depth - 1.0));
        err_t = std::max(err_t, std::abs(r.time / reference[i].time - 1.0));
        steps += r.steps;
      }
      std::size_t k = 0;
      const auto seconds = timing(
          [&] {
            volatile double sink = cvode.integrate(model, speeds[k++ % speeds.size()]).depth;
            (void)sink;
          },
          repeats);
      fmt::print("| {} | 1e-{:02d} | {:.0f} | {:.1e} | {:.1e} | {:.1f} | {:.1f} |\n",
                 method == CvodeMethod::adams ? "Adams" : "BDF", e,
                 static_cast<double>(steps) / speeds.size(), err_d, err_t, seconds.min * 1e6,
                 seconds.median * 1e6);
    }
  }

  fmt::print(
      "\n## Exact depth-space path: time per query (depth and t_stop), v0 cycling 1..10 m/s\n\n");
  fmt::print(
      "| h | f | µs / query, min | median of {} | integrand evaluations / query | agreement with "
      "CVODE rtol 1e-12 (max rel. d, t) |\n",
      repeats);
  fmt::print("| --- | --- | --- | --- | --- | --- |\n");
  for (auto h : velocity_drag_forms()) {
    for (auto f : depth_resistance_forms()) {
      const auto m = paper_like(h, f);
      const SolveLimits limits{.max_depth = 0.5, .max_time = 2.0};
      CvodeIntegrator tight(CvodeOptions{.rel_tol = 1e-12});
      double err_d = 0.0, err_t = 0.0;
      long evaluations = 0;
      for (double v0 : speeds) {
        const auto a = exact.solve(m, v0, limits), b = tight.integrate(m, v0, limits);
        evaluations += a.evaluations;
        err_d = std::max(err_d, std::abs(b.depth / a.depth - 1.0));
        err_t = std::max(err_t, std::abs(b.time / a.time - 1.0));
      }
      const auto seconds = exact_query_timing(exact, m, limits, repeats);
      fmt::print("| {} | {} | {:.2f} | {:.2f} | {:.0f} | {:.1e}, {:.1e} |\n", h, f,
                 seconds.min * 1e6, seconds.median * 1e6,
                 static_cast<double>(evaluations) / speeds.size(), err_d, err_t);
    }
  }

  // The exact path's own work-precision: its one tolerance is that of the t(z) quadrature
  // (the depth is a root found to the last bits at any tolerance). Error: max relative t_stop
  // error over v0 = 1, 2, ..., 10 m/s (the speeds timed) against the same path at 1e-14.
  const std::vector<double> tolerances = {1e-7, 1e-9, 1e-11, 1e-13};
  fmt::print(
      "\n## Exact depth-space path: work-precision of the t(z) quadrature tolerance "
      "(default {:.0e})\n\n",
      DepthSpaceOptions{}.time_rel_tol);
  fmt::print(
      "Each cell: max relative t_stop error against the same path at 1e-14; integrand "
      "evaluations per query; µs per query (min of {}).\n\n",
      repeats);
  fmt::print("| h | f |");
  for (double tol : tolerances) fmt::print(" tol {:.0e} |", tol);
  fmt::print("\n| --- | --- |");
  for (std::size_t i = 0; i < tolerances.size(); ++i) fmt::print(" --- |");
  fmt::print("\n");
  const DepthSpaceSolver reference_path(DepthSpaceOptions{.time_rel_tol = 1e-14});
  for (auto h : velocity_drag_forms()) {
    for (auto f : depth_resistance_forms()) {
      const auto m = paper_like(h, f);
      const SolveLimits limits{.max_depth = 0.5, .max_time = 2.0};
      std::vector<double> reference_time;  // at v0 = 1, 2, ..., 10 m/s
      for (int v0 = 1; v0 <= 10; ++v0)
        reference_time.push_back(reference_path.solve(m, v0, limits).time);
      fmt::print("| {} | {} |", h, f);
      for (double tol : tolerances) {
        const DepthSpaceSolver path(DepthSpaceOptions{.time_rel_tol = tol});
        double err_t = 0.0;
        long evaluations = 0;
        for (int v0 = 1; v0 <= 10; ++v0) {
          const auto a = path.solve(m, v0, limits);
          evaluations += a.evaluations;
          err_t = std::max(err_t, std::abs(a.time / reference_time[v0 - 1] - 1.0));
        }
        const auto seconds = exact_query_timing(path, m, limits, repeats);
        fmt::print(" {:.0e}, {:.1f}, {:.2f} |", err_t, evaluations / 10.0, seconds.min * 1e6);
      }
      fmt::print("\n");
    }
  }

  // A new model at every query (as in a fit to one trace): the exponential f's lambda moves by
  // one ulp per query.
  fmt::print(
      "\n## Exact path, a new model at every query (lambda + 1 ulp each): µs / query, min "
      "and median of {}\n\n",
      repeats);
  fmt::print("| h | f | µs / query, min | median |\n| --- | --- | --- | --- |\n");
  const SolveLimits new_model_limits{.max_depth = 0.5, .max_time = 2.0};
  for (std::string_view h : {"constant", "two-regime"}) {
    auto m = paper_like(h, "exponential");
    std::array<double, 2> params{3.0, 0.02};
    int k = 0;
    const auto seconds = timing(
        [&] {
          params[1] = std::nextafter(params[1], 1.0);
          m.f->set_parameters(params);
          volatile double sink = exact.solve(m, 1.0 + (k++ % 10), new_model_limits).time;
          (void)sink;
        },
        repeats);
    fmt::print("| {} | exponential | {:.2f} | {:.2f} |\n", h, seconds.min * 1e6,
               seconds.median * 1e6);
  }

  return 0;
}
