// The cost and the error of dem_run's shortcuts on the s1 scene (8000 glass grains, 10 cm box,
// 20 mm glass projectile at 5 m/s): the automatic time step against the paper's 6e-9 s over the
// first millisecond (where the forces peak), sleeping on and off, the trace sampling interval.
//
// Usage: impact_bench [--bed FILE.h5] [--threads N] [--full [--cases LIST]]
//   --full adds the runs to rest; --cases picks some of them (comma-separated, in this order:
//   ref, auto, double, sleep, adaptive; default all), the errors being against the first run.
#include <fmt/core.h>

#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>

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

}  // namespace

int main(int argc, char** argv) {
  std::string bed_file = "build/bench-cache/s1-bed.h5";
  int threads = 2;
  bool full = false;
  std::string picked = "ref,auto,double,sleep,adaptive";
  std::string chosen = picked;
  CLI::App app{
      "The cost and the error of dem_run's shortcuts on the s1 scene (5 m/s impact): the time "
      "step over the first millisecond against the paper's 6e-9 s, and with --full whole impacts "
      "to rest (sleeping on and off, half and double the step, the adaptive step); a Markdown "
      "table on stdout."};
  app.add_option("--bed", bed_file, "s1 bed (HDF5); prepared and written there when missing")
      ->capture_default_str();
  app.add_option("--threads", threads, "threads per run")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_flag("--full", full, "also the whole impacts to rest (tens of minutes)");
  app.add_option("--cases", chosen,
                 "with --full, only these runs to rest (comma-separated, of "
                 "ref,auto,double,sleep,adaptive; errors are against the first)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  {
    const std::string known = ",ref,auto,double,sleep,adaptive,";
    std::string item;
    for (std::size_t i = 0; i <= chosen.size(); ++i)
      if (i == chosen.size() || chosen[i] == ',') {
        if (known.find("," + item + ",") == std::string::npos) {
          fmt::print(stderr, "impact_bench: --cases: unknown run '{}' (expected some of {})\n",
                     item, known.substr(1, known.size() - 2));
          return 1;
        }
        item.clear();
      } else {
        item += chosen[i];
      }
    if (chosen != picked) picked = "," + chosen + ",";
  }
  Scene scene = load_scene("s1");
  Bed bed;
  if (std::filesystem::exists(bed_file)) {
    bed = read_bed(bed_file);
    fmt::print("## dem_run shortcuts on s1 (bed read from {})\n\n", bed_file);
  } else {
    const auto t0 = std::chrono::steady_clock::now();
    bed = prepare_bed(scene, threads, {});
    const double prep = seconds_since(t0);
    std::filesystem::create_directories(std::filesystem::path(bed_file).parent_path());
    write_bed(bed_file, bed, scene);
    fmt::print(
        "## dem_run shortcuts on s1\n\nBed prepared in {:.0f} s wall ({} threads): {} grains, "
        "deposition {:.3f} s "
        "simulated at E/{:g}, height {:.2f} mm, packing fraction {:.4f}, coordination {:.2f}.\n\n",
        prep, threads, bed.stats.grains, bed.settle_time, bed.softening, 1e3 * bed.stats.height,
        bed.stats.packing_fraction, bed.stats.coordination_mean);
  }

  const bool all = picked == "ref,auto,double,sleep,adaptive";
  const double auto_dt = gi::dem::Engine::automatic_time_step(
      scene.material_table(), scene.walls(),
      {{{}, {}, {}, 0.5 * 3.2e-3, 0}, {{}, {}, {}, 0.5 * 4.8e-3, 0}, {{}, {}, {}, 0.01, 0}}, 5.0,
      50.0);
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
    double dt;
    bool sleep;
    bool adaptive;
  };
  const Case cases[] = {
      {"ref", "sleeping off, dt/2 (reference)", 0.5 * auto_dt, false, false},
      {"auto", "sleeping off, auto dt", auto_dt, false, false},
      {"double", "sleeping off, 2 x auto dt (25 steps per contact)", 2.0 * auto_dt, false, false},
      {"sleep", "sleeping on, auto dt", auto_dt, true, false},
      {"adaptive", "sleeping off, adaptive dt (mean step)", 0.0, false, true}};
  ImpactResult best;
  bool have_best = false;
  for (const Case& c : cases) {
    if (picked.find("," + std::string(c.key) + ",") == std::string::npos &&
        picked != "ref,auto,double,sleep,adaptive")
      continue;
    Scene s = scene;
    s.run.dt = c.dt;
    s.run.adaptive_dt = c.adaptive;
    s.sleep.enabled = c.sleep;
    s.run.t_max = 0.1;
    const auto t0 = std::chrono::steady_clock::now();
    const ImpactResult r = run_impact(s, bed.grains, bed.springs, 5.0, threads, {});
    const double wall = seconds_since(t0);
    if (!have_best) best = r, have_best = true;
    fmt::print("| {} | {:.3g} | {} | {:.0f} | {:.4f} | {:.1e} | {:.3f} | {:.1e} | {}/{} |\n",
               c.name, r.dt, r.steps, wall, 1e3 * r.depth, std::abs(r.depth / best.depth - 1.0),
               1e3 * r.t_stop, std::abs(r.t_stop / best.t_stop - 1.0), r.awake_at_end, r.particles);
    std::fflush(stdout);
  }
  return 0;
}
