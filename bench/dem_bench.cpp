// DEM engine throughput on the settled S1 bed (../shared/data/s1-bed.txt: 8000 glass grains in
// a 10 cm box) with a 20 mm projectile at 5 m/s, dt = 1e-7 s: particle-steps per second on 1 and
// 2 threads, with and without sleeping, and the time per phase.
//
// Usage: dem_bench [bed.txt] [--steps N] [--relax N] [--quiet N] [--repeats N]  (--help)
#include <fmt/core.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "dem/engine.hpp"
#include "dem/impact_setup.hpp"
#include "dem/vec3.hpp"
#include "src/io/bed_text.hpp"

using namespace gi::dem;

int main(int argc, char** argv) {
  std::string bed = GI_SHARED_DATA "/s1-bed.txt";
  long steps = 2000, relax = 20000, quiet = 500;
  int repeats = 3;
  CLI::App app{
      "DEM engine throughput on a settled bed (default: the shared S1 bed, 8000 grains, 10 cm "
      "box) with a 20 mm projectile at 5 m/s, dt = 1e-7 s: particle-steps per second on 1 and 2 "
      "threads, sleeping off and on, and the time per phase (a Markdown table on stdout)."};
  app.add_option("bed", bed, "bed as text, `x y z radius` per line in metres")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  app.add_option("--steps", steps, "steps per timed segment")
      ->check(CLI::Range(1L, 1000000000L))
      ->capture_default_str();
  app.add_option("--relax", relax, "calming steps before the runs")
      ->check(CLI::Range(0L, 1000000000L))
      ->capture_default_str();
  app.add_option("--quiet", quiet, "steps of standing bed before each run")
      ->check(CLI::Range(0L, 1000000000L))
      ->capture_default_str();
  app.add_option("--repeats", repeats, "timed segments per row (the best is kept)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  std::vector<gi::io::BedGrain> grains;
  try {
    grains = gi::io::read_bed_text(bed);
  } catch (const std::exception& e) {
    fmt::print(stderr, "dem_bench: {}\n", e.what());
    return 1;
  }
  Material glass{"glass", 1520.0, 6.47e10, 0.3, 0.45, 0.99};
  const std::vector<Wall> walls{{"floor", {0, 0, 0}, {0, 0, 1}, 0},
                                {"x-", {0, 0, 0}, {1, 0, 0}, 0},
                                {"x+", {0.1, 0, 0}, {-1, 0, 0}, 0},
                                {"y-", {0, 0, 0}, {0, 1, 0}, 0},
                                {"y+", {0, 0.1, 0}, {0, -1, 0}, 0}};
  std::vector<ParticleSpec> ps;
  for (const auto& g : grains) ps.push_back({{g.x, g.y, g.z}, {}, {}, g.radius, 0, true});
  const double proj_r = 0.01;
  const double contact_z = contact_height(ps, 0.05, 0.05, proj_r);
  ps.push_back({{0.05, 0.05, contact_z + 0.005}, {}, {}, proj_r, 0, false});
  const std::uint32_t projectile = static_cast<std::uint32_t>(ps.size() - 1);

  // The imported bed is not at rest under our contact law (its own engine's overlaps): calm it
  // with a strong background drag, then let it stand free, the projectile held above.
  EngineSettings base;
  base.dt = 1e-7;
  base.threads = 2;
  base.viscous_damping = 2000.0;
  Engine bed_engine(MaterialTable({glass}), walls, ps, base);
  auto hold = [&](Engine& e, long n) {
    for (long k = 0; k < n; ++k) {
      e.step();
      e.set_velocity(projectile, {}, {});
    }
  };
  hold(bed_engine, relax);
  bed_engine.set_viscous_damping(0.0);
  hold(bed_engine, relax / 4);
  double vmax = 0.0;
  for (std::uint32_t i = 0; i < projectile; ++i)
    vmax = std::max(vmax, norm(bed_engine.velocity(i)));

  fmt::print("## DEM engine: S1 bed, {} grains + 20 mm projectile at 5 m/s, dt = 1e-7 s\n\n",
             grains.size());
  fmt::print(
      "The imported bed is calmed ({} steps with a 2000/s background drag, {} free; then the "
      "fastest grain "
      "moves at {:.2g} m/s, {} neighbour pairs, {} contacts). Each row starts from a copy of that "
      "state: "
      "{} quiet steps, the projectile placed at first contact and fired, then the best of {} "
      "segments of {} "
      "steps.\n\n",
      relax, relax / 4, vmax, bed_engine.neighbor_pairs(), bed_engine.contacts(), quiet, repeats,
      steps);
  fmt::print(
      "| threads | sleeping | awake (end) | Mparticle-steps/s | neighbour s | contacts s | "
      "gather+walls s | "
      "integration s | sleeping s | rebuilds | projectile depth (mm) |\n");
  fmt::print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  for (bool sleeping : {false, true}) {
    for (int threads : {1, 2}) {
      Engine e = bed_engine;
      e.set_threads(threads);
      SleepSettings sl;
      sl.enabled = sleeping;
      e.set_sleep(sl);
      hold(e, quiet);
      e.set_position(projectile, {0.05, 0.05, contact_z});
      e.set_velocity(projectile, {0, 0, -5.0}, {});
      // Best of `repeats` consecutive segments (this machine is a shared VM: single runs vary by
      // up to 25%); phases are those of the best segment.
      double best_rate = 0.0;
      PhaseTimes best{};
      long best_rebuilds = 0;
      for (int rep = 0; rep < repeats; ++rep) {
        const PhaseTimes before = e.phase_times();
        const long rebuilds0 = e.rebuilds();
        const auto t0 = std::chrono::steady_clock::now();
        e.run(steps);
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double rate = static_cast<double>(e.size()) * static_cast<double>(steps) / wall / 1e6;
        if (rate > best_rate) {
          const PhaseTimes& t = e.phase_times();
          best_rate = rate;
          best = {t.neighbor - before.neighbor, t.contacts - before.contacts,
                  t.walls - before.walls, t.integration - before.integration,
                  t.sleeping - before.sleeping};
          best_rebuilds = e.rebuilds() - rebuilds0;
        }
      }
      fmt::print(
          "| {} | {} | {} | {:.1f} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {} | {:.3f} |\n",
          threads, sleeping ? "on" : "off", e.awake_count(), best_rate, best.neighbor,
          best.contacts, best.walls, best.integration, best.sleeping, best_rebuilds,
          1e3 * (contact_z - e.position(projectile).z));
      std::fflush(stdout);
    }
  }
  return 0;
}
