// The cost and the error of dem_run's shortcuts on the s1 scene (8000 glass grains, 10 cm box,
// 20 mm glass projectile at 5 m/s): the automatic time step against the paper's 6e-9 s over the
// first millisecond (where the forces peak), sleeping on and off, the adaptive step, softened
// grains (every Young's modulus divided by 3, 10 or 30: longer contacts, larger steps).
//
// Usage: impact_bench [--bed FILE.h5] [--threads N] [--full [--cases LIST] [--repeats N]]
//   --full adds the runs to rest; --cases picks some of them (comma-separated, run in the given
//   order; default ref, auto, double, sleep, adaptive), the errors being against the first run.
#include <fmt/core.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "src/dem_run/bed.hpp"
#include "src/dem_run/impact.hpp"
#include "src/dem_run/scene.hpp"

using namespace gi::dem_run;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double peak(const std::vector<double>& f) {
  double m = 0.0;
  for (double x : f) m = std::max(m, x);
  return m;
}

// The s1 scene with every Young's modulus divided by `softening` (1: the real one). The bed is
// deposited at the same E/100 as the real one's (bed.softening = 100 / softening), so that the
// softened beds differ from the real bed only by the stiffness they are relaxed at.
Scene softened(Scene scene, double softening) {
  for (auto& m : scene.materials) m.youngs_modulus /= softening;
  scene.bed.softening = std::max(1.0, scene.bed.softening / softening);
  return scene;
}

// The bed for `scene`: read from `file` when present, else prepared (timed) and written there.
Bed bed_for(const Scene& scene, const std::string& file, int threads, const std::string& what) {
  if (std::filesystem::exists(file)) {
    fmt::print("{}: bed read from {}\n\n", what, file);
    return read_bed(file);
  }
  const auto t0 = std::chrono::steady_clock::now();
  Bed bed = prepare_bed(scene, threads, {});
  const double prep = seconds_since(t0);
  std::filesystem::create_directories(std::filesystem::path(file).parent_path());
  write_bed(file, bed, scene);
  fmt::print(
      "{}: bed prepared in {:.0f} s wall ({} threads): {} grains, deposition {:.3f} s simulated "
      "at E/{:g}, height {:.2f} mm, packing fraction {:.4f}, coordination {:.2f}; written to "
      "{}.\n\n",
      what, prep, threads, bed.stats.grains, bed.settle_time, bed.softening, 1e3 * bed.stats.height,
      bed.stats.packing_fraction, bed.stats.coordination_mean, file);
  return bed;
}

}  // namespace

int main(int argc, char** argv) {
  std::string bed_file = "build/bench-cache/s1-bed.h5";
  int threads = 2;
  bool full = false;
  int repeats = 1;
  const std::vector<std::string> every = {"ref",      "auto",  "double", "sleep",
                                          "adaptive", "soft3", "soft10", "soft30"};
  const std::vector<std::string> by_default = {"ref", "auto", "double", "sleep", "adaptive"};
  std::vector<std::string> chosen = by_default;
  CLI::App app{
      "The cost and the error of dem_run's shortcuts on the s1 scene (5 m/s impact): the time "
      "step over the first millisecond against the paper's 6e-9 s, and with --full whole impacts "
      "to rest (sleeping on and off, half and double the step, the adaptive step, softened "
      "grains); a Markdown table on stdout."};
  app.add_option("--bed", bed_file,
                 "s1 bed (HDF5); prepared and written there when missing (a softened case's "
                 "bed: the same name with -softN before .h5)")
      ->capture_default_str();
  app.add_option("--threads", threads, "threads per run")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_flag("--full", full, "also the whole impacts to rest (tens of minutes)");
  app.add_option("--repeats", repeats,
                 "with --full, run each case this many times at dt x (1 + k 1e-6), k = 0.."
                 "N-1, and compare the cases' means (a perturbation far below any error, so "
                 "the spread is the packing's chaos)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--cases", chosen,
                 "with --full, only these runs to rest (comma-separated; errors are against "
                 "the first): ref (sleeping off, dt/2), auto, double (2 dt), sleep, adaptive, "
                 "softN (every E / N, N = 3, 10, 30, on a bed relaxed at that stiffness, auto "
                 "dt)")
      ->delimiter(',')
      ->check(CLI::IsMember(every))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const bool all = chosen == by_default && app.count("--cases") == 0;
  Scene scene = load_scene("s1");
  fmt::print("## dem_run shortcuts on s1\n\n");
  Bed bed = bed_for(scene, bed_file, threads, "s1");

  // The automatic step exactly as dem_run takes it (from this bed's grains and the projectile):
  // a step that differs in the fourth digit already moves the depth to rest by ~1.5% on s1
  // (the packing's chaos), so the bench must not approximate it.
  auto automatic_step = [&](const Scene& s, const Bed& b) {
    Scene a = s;
    a.run.dt = 0.0;
    a.run.adaptive_dt = false;
    return plan_impact(a, b.grains, b.springs, 5.0, threads, 1).dt;
  };
  const double auto_dt = automatic_step(scene, bed);
  // 1. The time step over the first millisecond (sleeping off): 6e-9 s is the reference.
  if (all) {
    fmt::print(
        "### Time step over the first millisecond after impact (5 m/s, sleeping off, {} "
        "threads)\n\n",
        threads);
    fmt::print(
        "| dt (s) | steps | wall (s) | z(1 ms) (mm) | error in z | v(1 ms) (m/s) | error in v | "
        "peak "
        "F_avg (N) | "
        "error in peak |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
    Scene first = scene;
    first.run.t_max = 1e-3;
    first.sleep.enabled = false;
    ImpactResult ref;
    for (double dt : {6e-9, 0.5 * auto_dt, auto_dt, 2.0 * auto_dt, 0.0}) {
      first.run.dt = dt;
      first.run.adaptive_dt = dt == 0.0;  // the adaptive step (its mean is printed)
      const auto t0 = std::chrono::steady_clock::now();
      const ImpactResult r = run_impact(first, bed.grains, bed.springs, 5.0, threads, {});
      const double wall = seconds_since(t0);
      if (dt == 6e-9) ref = r;
      const double z = r.z.back(), v = r.v.back(), p = peak(r.F_avg);
      fmt::print(
          "| {:.3g}{} | {} | {:.1f} | {:.5f} | {:.1e} | {:.5f} | {:.1e} | {:.4g} | {:.1e} |\n",
          r.dt,
          dt == auto_dt         ? " (auto, 50 steps per contact)"
          : dt == 2.0 * auto_dt ? " (25 steps per contact)"
          : dt == 0.0           ? " (adaptive, mean step)"
                                : "",
          r.steps, wall, 1e3 * z, std::abs(z / ref.z.back() - 1.0), v,
          std::abs(v / ref.v.back() - 1.0), p, std::abs(p / peak(ref.F_avg) - 1.0));
      std::fflush(stdout);
    }
  }

  if (!full && all) return 0;
  // 2. Whole impacts to rest: sleeping on (the default), off, and off at half the step (reference).
  fmt::print("\n### Whole impact to rest (5 m/s, {} threads)\n\n", threads);
  fmt::print(
      "| run | dt (s) | steps | wall (s) | depth (mm) | error in depth | t_stop (ms) | error in "
      "t_stop | awake at end |\n"
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  struct Case {
    const char* key;
    const char* name;
    double dt_factor;  // of the automatic step; 0: adaptive
    bool sleep;
    double softening;
  };
  const Case cases[] = {
      {"ref", "sleeping off, dt/2 (reference)", 0.5, false, 1.0},
      {"auto", "sleeping off, auto dt", 1.0, false, 1.0},
      {"double", "sleeping off, 2 x auto dt (25 steps per contact)", 2.0, false, 1.0},
      {"sleep", "sleeping on, auto dt", 1.0, true, 1.0},
      {"adaptive", "sleeping off, adaptive dt (mean step)", 0.0, false, 1.0},
      {"soft3", "E / 3, sleeping off, auto dt", 1.0, false, 3.0},
      {"soft10", "E / 10, sleeping off, auto dt", 1.0, false, 10.0},
      {"soft30", "E / 30, sleeping off, auto dt", 1.0, false, 30.0}};
  struct Ensemble {
    std::string name;
    std::vector<double> depth, t_stop;
    double wall = 0.0;
  };
  std::vector<Ensemble> ensembles;
  ImpactResult first;
  bool have_first = false;
  for (const std::string& key : chosen) {
    const Case& c = *std::find_if(std::begin(cases), std::end(cases),
                                  [&](const Case& x) { return key == x.key; });
    Scene s = softened(scene, c.softening);
    Bed soft;
    if (c.softening != 1.0) {
      const std::filesystem::path f(bed_file);
      const std::string file =
          (f.parent_path() / fmt::format("{}-soft{:g}.h5", f.stem().string(), c.softening))
              .string();
      soft = bed_for(s, file, threads, fmt::format("E / {:g}", c.softening));
    }
    const Bed& b = c.softening != 1.0 ? soft : bed;
    const double dt = automatic_step(s, b);
    s.run.adaptive_dt = c.dt_factor == 0.0;
    s.sleep.enabled = c.sleep;
    s.run.t_max = 0.1;
    Ensemble e{c.name, {}, {}, 0.0};
    for (int k = 0; k < repeats; ++k) {
      // Run k: the step (or the adaptive step's first) times 1 + k 1e-6, a perturbation far
      // below any integration error, so that the runs sample the packing's chaos.
      s.run.dt = c.dt_factor * dt * (1.0 + 1e-6 * k);
      const auto t0 = std::chrono::steady_clock::now();
      const ImpactResult r = run_impact(s, b.grains, b.springs, 5.0, threads, {});
      const double wall = seconds_since(t0);
      if (!have_first) first = r, have_first = true;
      e.depth.push_back(r.depth), e.t_stop.push_back(r.t_stop), e.wall += wall;
      fmt::print("| {}{} | {:.10g} | {} | {:.0f} | {:.4f} | {:.1e} | {:.3f} | {:.1e} | {}/{} |\n",
                 c.name, repeats > 1 ? fmt::format(", run {}", k) : std::string(), r.dt, r.steps,
                 wall, 1e3 * r.depth, std::abs(r.depth / first.depth - 1.0), 1e3 * r.t_stop,
                 std::abs(r.t_stop / first.t_stop - 1.0), r.awake_at_end, r.particles);
      std::fflush(stdout);
    }
    ensembles.push_back(std::move(e));
  }
  if (repeats < 2) return 0;
  // Mean and sample standard deviation; a case's bias is its mean minus the first case's, with
  // the standard error of that difference.
  auto stats = [](const std::vector<double>& x) {
    double m = 0.0, q = 0.0;
    for (double a : x) m += a / static_cast<double>(x.size());
    for (double a : x) q += (a - m) * (a - m) / static_cast<double>(x.size() - 1);
    return std::pair{m, std::sqrt(q)};
  };
  fmt::print(
      "\n### Ensembles: {} runs per case at dt x (1 + k 1e-6), k = 0..{}; differences against "
      "the first case, ± their standard error\n\n"
      "| run | depth (mm), mean ± std | relative std | depth difference (mm) | relative | "
      "t_stop (ms), mean ± std | relative std | t_stop difference (ms) | wall per run (s) |\n"
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
      repeats, repeats - 1);
  const auto [d0, sd0] = stats(ensembles.front().depth);
  const auto [t0, st0] = stats(ensembles.front().t_stop);
  const double n = repeats;
  for (const auto& e : ensembles) {
    const auto [d, sd] = stats(e.depth);
    const auto [t, st] = stats(e.t_stop);
    // The first case is the reference: no difference to itself.
    const bool reference = &e == &ensembles.front();
    const double se_d = std::sqrt((sd * sd + sd0 * sd0) / n);
    const double se_t = std::sqrt((st * st + st0 * st0) / n);
    const std::string depth_diff =
        reference
            ? "reference | "
            : fmt::format("{:+.3f} ± {:.3f} | {:+.1e}", 1e3 * (d - d0), 1e3 * se_d, d / d0 - 1.0);
    const std::string t_stop_diff =
        reference ? "reference" : fmt::format("{:+.2f} ± {:.2f}", 1e3 * (t - t0), 1e3 * se_t);
    fmt::print("| {} | {:.3f} ± {:.3f} | {:.1e} | {} | {:.2f} ± {:.2f} | {:.1e} | {} | {:.0f} |\n",
               e.name, 1e3 * d, 1e3 * sd, sd / d, depth_diff, 1e3 * t, 1e3 * st, st / t,
               t_stop_diff, e.wall / n);
  }
  return 0;
}
