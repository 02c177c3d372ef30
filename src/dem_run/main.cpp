// dem_run: prepare (or import, or reuse) a granular bed, fire projectiles into it, and write
// the reference impact traces that poncelet_fit calibrates against (docs/dem-run.md).
#include <fmt/core.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <exception>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "dem/engine.hpp"
#include "generated/version.hpp"
#include "src/dem_run/bed.hpp"
#include "src/dem_run/impact.hpp"
#include "src/dem_run/lammps.hpp"
#include "src/dem_run/output.hpp"
#include "src/dem_run/scene.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/hdf5_handle.hpp"
#include "src/io/input_error.hpp"
#include "src/io/tool_main.hpp"

namespace {

using namespace gi::dem_run;
using gi::io::InputError;

struct Arguments {
  std::string scene = "small";
  std::vector<std::string> overrides;
  std::string profile;
  std::string bed;
  std::string output;
  std::vector<double> speeds;
  int threads = 0;
  bool prepare_only = false;
  bool quiet = false;
  bool list = false;
  double checkpoint_every = 600.0;
  double stop_at = 0.0;
  double log_every = 0.0;  // s; > 0: plain progress lines even when stderr is not a terminal
  bool resume = false;
  std::string engine = "dem";
  int ranks = 1;
  bool no_run = false;
  bool import = false;
  bool plan = false;
  long probe_steps = 50;
};

// Ctrl-C or a job scheduler's SIGTERM during impacts: the running impacts checkpoint at their
// next sample and stop as "interrupted" (--resume continues them); speeds not yet started are
// skipped. A second signal ends the process at once (the handler restores the default).
std::atomic<bool> stop_requested{false};
std::atomic<int> stop_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free);

void request_stop(int number) {
  stop_signal.store(number);
  stop_requested.store(true);
  std::signal(number, SIG_DFL);
}

// The bed given (--bed, or the scene's bed.file), or the one this scene wrote to DIR/bed.h5
// before (find_bed), saying so when it is reused.
FoundBed existing_bed(const Scene& scene, const Arguments& a, const std::filesystem::path& dir) {
  FoundBed found = find_bed(scene, a.bed, dir);
  if (found.reused && !a.quiet)
    std::cerr << "dem_run: reusing the bed " << found.path
              << " (same materials, container, bed and seed)\n";
  return found;
}

// Progress in a log file (stderr not a terminal): a plain line at most every --log-every seconds,
// none under --quiet or without the option. One per stream of progress (the bed, each impact).
class LogThrottle {
 public:
  explicit LogThrottle(const Arguments& a) : every_(a.quiet ? 0.0 : a.log_every) {}
  bool due() {
    if (!(every_ > 0.0)) return false;
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_).count() < every_) return false;
    last_ = now;
    return true;
  }

 private:
  double every_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

Bed obtain_bed(const Scene& scene, const Arguments& a, const std::filesystem::path& dir,
               int threads, bool chatty, std::string& bed_path) {
  LogThrottle log(a);
  auto say = [&](const std::string& line) {
    if (chatty)
      std::cerr << "\r\033[K" << line << std::flush;
    else if (log.due())
      std::cerr << line << std::endl;
  };
  FoundBed found = existing_bed(scene, a, dir);
  bed_path = found.path;
  if (found.bed) return std::move(*found.bed);
  Bed bed = prepare_bed(scene, threads, say);
  if (chatty) std::cerr << "\r\033[K";
  write_bed(bed_path, bed, scene);
  return bed;
}

// Independent impacts side by side never meet; threads inside one impact meet at every step and
// stop paying below run.min_particles_per_thread particles per thread. Measured on two cores
// with two speeds (docs/benchmarks.md), side by side finishes 1.36x sooner than one
// at a time on two threads at 8000 grains, 1.23x at 30 000 and 1.11-1.23x at 124 000. So: as
// many impacts side by side as there are cores, while there are enough speeds; threads inside an
// impact only for the cores left over. Results are the same bits either way.
struct ImpactLayout {
  int side_by_side = 1, per_impact = 1;
};
ImpactLayout impact_layout(std::size_t particles, const Scene& scene, std::size_t speeds,
                           int threads) {
  const int cap = std::max(
      1,
      static_cast<int>(particles / static_cast<std::size_t>(scene.run.min_particles_per_thread)));
  const int side_by_side = std::max(1, std::min(static_cast<int>(speeds), threads));
  return {side_by_side, std::max(1, std::min(cap, threads / side_by_side))};
}

std::string hours(double seconds) {
  if (seconds < 120.0) return fmt::format("{:.0f} s", seconds);
  if (seconds < 7200.0) return fmt::format("{:.0f} min", seconds / 60.0);
  return fmt::format("{:.1f} h", seconds / 3600.0);
}

// --plan: the time step, the steps and (with a bed) the measured cost of each impact, and nothing
// written.
int plan(const Arguments& a, const Scene& scene, const std::filesystem::path& dir, int threads,
         const std::vector<double>& speeds) {
  const FoundBed found = existing_bed(scene, a, dir);
  const std::optional<Bed>& bed = found.bed;
  const std::string& bed_path = found.path;
  const auto [side_by_side, per_impact] =
      impact_layout(bed ? bed->grains.size() + 1 : 1, scene, speeds.size(), threads);
  if (bed)
    fmt::print("plan: {} on the bed {} ({} grains); {} impact(s) side by side, {} thread(s) each\n",
               scene.name, bed_path, bed->grains.size(), side_by_side, per_impact);
  else
    fmt::print(
        "plan: {}; no bed yet at {}: `dem_run {} --prepare-only` prepares it first, so the cost "
        "per step is not measured\n",
        scene.name, bed_path, a.scene);
  const std::vector<gi::dem::SpringRecord> none;
  fmt::print("\n| v0 (m/s) | dt (s) | steps to t_max = {:g} s | s per step | wall to t_max |\n",
             scene.run.t_max);
  fmt::print("| --- | --- | --- | --- | --- |\n");
  std::fflush(stdout);
  double total = 0.0;
  for (double v0 : speeds) {
    const ImpactPlan p = plan_impact(
        scene, bed ? bed->grains : std::vector<gi::dem::ParticleSpec>{},
        bed && scene.run.restore_springs ? bed->springs : none, v0, per_impact, a.probe_steps);
    const std::string step = p.dt_mode == "adaptive" ? fmt::format("{:.3g} (adaptive, first)", p.dt)
                             : scene.run.dt > 0.0    ? fmt::format("{:.3g} (given)", p.dt)
                                                     : fmt::format("{:.3g} (auto)", p.dt);
    const double wall = p.seconds_per_step * static_cast<double>(p.steps_to_t_max);
    total += wall;
    fmt::print("| {:g} | {} | {} | {} | {} |\n", v0, step, p.steps_to_t_max,
               p.seconds_per_step > 0.0 ? fmt::format("{:.3g}", p.seconds_per_step) : "–",
               p.seconds_per_step > 0.0 ? hours(wall) : "–");
    std::fflush(stdout);
  }
  if (bed)
    fmt::print(
        "\nIn all at most {}{}. An upper bound: an impact that comes to rest before t_max stops "
        "there; the cost per step is from {} steps just after first contact.\n",
        hours(total),
        side_by_side > 1 ? fmt::format(" (side by side: about {})", hours(total / side_by_side))
                         : std::string(),
        a.probe_steps);
  return 0;
}

// --engine lammps: the same scene as a LAMMPS deck per impact (or one for explicit particles),
// run by `lmp` when it is on the PATH, and read back into the same files dem_run writes.
int run_lammps(const Arguments& a, const Scene& scene, const std::filesystem::path& dir,
               const Bed* bed, const std::string& bed_path, const std::vector<double>& speeds) {
  namespace lmp = gi::dem_run::lammps;
  const std::string exe = lmp::find_lmp();
  const bool run_it = !a.no_run && !a.import;
  if (run_it && exe.empty())
    fmt::print(
        "LAMMPS (lmp) is not on the PATH: writing the decks only. Run each as printed below, then "
        "read the results back with the same command plus --import.\n");
  const bool runs = run_it && !exe.empty();
  if (!scene.run.damping_in_spring)
    fmt::print(
        "note: LAMMPS truncates sliding contacts its own way (run.coulomb_truncation = "
        "\"spring+damping\"); set that key to compare the engines on the same law "
        "(docs/lammps.md)\n");
  const std::filesystem::path ldir = dir / "lammps";
  auto go = [&](const lmp::Deck& deck) {
    const std::string cmd = lmp::command_line(deck, exe.empty() ? "lmp" : exe, a.ranks);
    if (!runs && !a.import) {
      fmt::print("  {}\n", cmd);
      return false;
    }
    if (runs) lmp::run(deck, exe, a.ranks);
    return true;
  };
  if (!bed) {
    const lmp::Deck deck = lmp::write_particles_deck(scene, ldir.string(), "particles");
    if (!go(deck)) return 0;
    ParticleRun run = lmp::read_particles(deck, scene);
    const std::string path = (dir / "particles.h5").string();
    write_tracks(path, run, scene);
    fmt::print("LAMMPS: {} particles, {} steps of {:.3g} s; tracks of {} particles in {}\n",
               scene.particles.size(), run.steps, run.dt, run.tracks.size(), path);
    return 0;
  }
  if (runs || a.import) {
    fmt::print("\n| v0 (m/s) | depth (mm) | t_stop (ms) | ended | dt (s) | wall (s) | file |\n");
    fmt::print("| --- | --- | --- | --- | --- | --- | --- |\n");
  }
  for (double v0 : speeds) {
    const std::string name = impact_name(v0);
    const lmp::Deck deck = lmp::write_impact_deck(scene, bed->grains, v0, ldir.string(), name);
    const auto t0 = std::chrono::steady_clock::now();
    if (!go(deck)) continue;
    ImpactResult r = lmp::read_impact(deck, scene, v0);
    r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.particles = bed->grains.size() + 1;
    const std::string path = (dir / (name + "-lammps.h5")).string();
    write_impact(path, r, scene, {bed_path, bed->stats.height, bed->stats.packing_fraction});
    fmt::print("| {:g} | {:.3f} | {:.3f} | {} | {:.3g} | {:.1f} | {} |\n", v0, 1e3 * r.depth,
               1e3 * r.t_stop, r.ended, r.dt, r.wall_seconds, path);
    std::fflush(stdout);
  }
  return 0;
}

int run(const Arguments& a) {
  if (a.list) {
    for (const auto& n : preset_names()) std::cout << n << "  " << preset_path(n) << '\n';
    return 0;
  }
  if (!(a.log_every >= 0.0 && std::isfinite(a.log_every)))
    throw InputError("--log-every", "", fmt::format("{}", a.log_every),
                     "expected a number of seconds >= 0");
  if (!(a.threads >= 0 && a.threads <= 4096))
    throw InputError("--threads", "", std::to_string(a.threads), "expected 0 (all cores) to 4096");
  if (!(a.ranks >= 1 && a.ranks <= 4096))
    throw InputError("--ranks", "", std::to_string(a.ranks), "expected 1 to 4096");
  if (!(a.checkpoint_every >= 0.0 && std::isfinite(a.checkpoint_every)))
    throw InputError("--checkpoint-every", "", fmt::format("{}", a.checkpoint_every),
                     "expected seconds >= 0 (0: never)");
  if (!(a.stop_at >= 0.0 && std::isfinite(a.stop_at)))
    throw InputError("--stop-at", "", fmt::format("{}", a.stop_at),
                     "expected a time >= 0 after first contact (s; 0: none)");
  if (a.engine != "dem" && a.engine != "lammps")
    throw InputError("--engine", "", a.engine, "expected dem or lammps");
  const Scene scene = load_scene(a.scene, a.overrides, a.profile);
  if (const RunProfile* p = find_run_profile(scene.profile); p && !a.quiet)
    std::cerr << "dem_run: profile " << p->name << ": " << p->description << '\n';
  if (!a.speeds.empty()) check_speeds(a.speeds, "--speeds");  // the scene's own speeds: parse_scene
  if (scene.run.softening_overlap > 0.0 && !scene.explicit_particles() && !a.quiet)
    for (double v0 : a.speeds.empty() ? scene.projectile.speeds : a.speeds)
      if (const double s = scene.impact_softening(v0); s < scene.run.softening)
        std::cerr << fmt::format(
            "dem_run: v0 = {:g} m/s: E / {:.3g} in the impact (at E / {:g} a grain struck at v0 "
            "would overlap by more than {:g} % of its radius)\n",
            v0, s, scene.run.softening, 100.0 * scene.run.softening_overlap);
  const int threads = scene.thread_count(a.threads);
  const bool chatty = !a.quiet && isatty(STDERR_FILENO);
  const std::filesystem::path dir = a.output.empty() ? scene.output.directory : a.output;
  if (a.plan) {
    if (scene.explicit_particles())
      throw InputError("--plan", "", "",
                       "expected a scene with a bed (this one lists its particles explicitly)");
    if (a.engine != "dem")
      throw InputError("--plan", "", "", "expected --engine dem (the plan is of this engine)");
    // --speeds was checked above, the scene's speeds by its reader.
    const std::vector<double> speeds = a.speeds.empty() ? scene.projectile.speeds : a.speeds;
    return plan(a, scene, dir, threads, speeds);
  }
  gi::io::make_output_directory(dir, a.output.empty() ? "output.directory" : "-o");

  if (a.no_run && a.import)
    throw InputError("--import", "", "", "expected either --no-run or --import, not both");
  if (a.engine == "lammps" && scene.explicit_particles())
    return run_lammps(a, scene, dir, nullptr, "", {});
  if (scene.explicit_particles()) {
    const ParticleRun run = run_particles(scene, threads);
    const std::string path = (dir / "particles.h5").string();
    write_tracks(path, run, scene);
    fmt::print(
        "{} particles, {} steps of {:.3g} s; energy {:.6g} J -> {:.6g} J; tracks of {} particles "
        "in {}\n",
        scene.particles.size(), run.steps, run.dt, run.energy_start, run.energy_end,
        run.tracks.size(), path);
    return 0;
  }

  std::string bed_path;
  const Bed bed = obtain_bed(scene, a, dir, threads, chatty, bed_path);
  fmt::print(
      "bed: {} grains ({}), height {:.2f} mm, packing fraction {:.4f} ± {:.4f} (core), mean "
      "coordination {:.2f}",
      bed.stats.grains, bed.origin, 1e3 * bed.stats.height, bed.stats.packing_fraction,
      bed.stats.packing_fraction_error, bed.stats.coordination_mean);
  if (bed.settle_time > 0.0) fmt::print(", deposited for {:.3f} s", bed.settle_time);
  if (bed.softening > 1.0) fmt::print(" with E/{:g} then relaxed at full E", bed.softening);
  if (bed.deposition_restitution > 0.0)
    fmt::print(", restitution {:g} while depositing", bed.deposition_restitution);
  fmt::print("\n  file: {}\n", bed_path);
  // run.restore_springs = false: start from positions alone, as LAMMPS does (comparisons).
  const std::vector<gi::dem::SpringRecord> springs =
      scene.run.restore_springs ? bed.springs : std::vector<gi::dem::SpringRecord>{};
  if (!bed.has_springs && scene.run.restore_springs && !a.quiet)
    std::cerr << "dem_run: note: " << bed_path
              << " stores no contact springs (an imported bed, or one written before they were "
                 "stored): friction starts from zero, so the packing re-settles slightly in the "
                 "first steps and sleeping grains wake; prepare the bed again for a static start\n";
  if (a.prepare_only) return 0;

  const std::vector<double> speeds = a.speeds.empty() ? scene.projectile.speeds : a.speeds;
  if (a.engine == "lammps") return run_lammps(a, scene, dir, &bed, bed_path, speeds);
  fmt::print(
      "\n| v0 (m/s) | depth (mm) | t_stop (ms) | ended | dt (s) | steps | awake at end | wall (s) "
      "| file |\n");
  fmt::print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  std::fflush(stdout);

  const auto [side_by_side, per_impact] =
      impact_layout(bed.grains.size() + 1, scene, speeds.size(), threads);
  if (!a.quiet && speeds.size() > 1)
    std::cerr << fmt::format(
        "dem_run: {} impact(s) side by side, {} thread(s) each{}\n", side_by_side, per_impact,
        side_by_side > 1 ? " (one per core: faster than threads inside one impact)" : "");
  std::mutex io_mutex;  // HDF5 (serial build) and the terminal are used by one impact at a time
  std::atomic<int> done{0};
  auto text = [](double v0, const ImpactProgress& p) {
    return fmt::format(
        "[v0 = {:g} m/s] t = {:.3f}/{:.1f} ms  {:.3g} steps/s  ETA <= {:.0f} s  z = {:.2f} mm  v = "
        "{:.3f} m/s{}{}",
        v0, 1e3 * p.time, 1e3 * p.t_max, p.steps_per_second, p.eta_seconds, 1e3 * p.depth, p.speed,
        p.dt > 0.0 ? fmt::format("  dt {:.3g} s", p.dt) : std::string(),
        p.particles > 0 ? fmt::format("  awake {}/{}", p.awake, p.particles) : std::string());
  };
  auto one = [&](double v0) -> std::string {
    LogThrottle log(a);
    auto progress = [&](const ImpactProgress& p) {
      if (!chatty) {
        if (!log.due()) return;
        std::lock_guard<std::mutex> lock(io_mutex);
        std::cerr << text(v0, p) << std::endl;
        return;
      }
      std::lock_guard<std::mutex> lock(io_mutex);
      if (side_by_side > 1)
        std::cerr << fmt::format(
                         "\r\033[K{} impacts side by side, {} done; v0 = {:g} m/s at t = "
                         "{:.2f}/{:.1f} ms",
                         side_by_side, done.load(), v0, 1e3 * p.time, 1e3 * p.t_max)
                  << std::flush;
      else
        std::cerr << "\r\033[K" << text(v0, p) << std::flush;
    };
    const std::string stem = (dir / impact_name(v0)).string();
    const CheckpointOptions cp{stem + ".checkpoint", a.checkpoint_every, a.stop_at, a.resume,
                               &stop_requested};
    const ImpactResult r = run_impact(scene, bed.grains, springs, v0, per_impact, progress, cp);
    ++done;
    if (r.ended == "interrupted")
      return fmt::format(
          "| {:g} | ({:.3f}) | ({:.3f}) | interrupted | {:.3g} | {} | | {:.1f} | {} (continue with "
          "--resume) |\n",
          v0, 1e3 * r.depth, 1e3 * r.t_stop, r.dt, r.steps, r.wall_seconds, cp.path);
    {
      std::lock_guard<std::mutex> lock(io_mutex);
      write_impact(stem + ".h5", r, scene,
                   {bed_path, bed.stats.height, bed.stats.packing_fraction});
      write_snapshot_vtk(stem, r);
    }
    return fmt::format("| {:g} | {:.3f} | {:.3f} | {} | {:.3g} | {} | {}/{} | {:.1f} | {}{} |\n",
                       v0, 1e3 * r.depth, 1e3 * r.t_stop, r.ended, r.dt, r.steps, r.awake_at_end,
                       r.particles, r.wall_seconds, stem + ".h5",
                       r.checkpoint_kept
                           ? fmt::format(" (not at rest; {}.checkpoint kept: --resume with a "
                                         "larger run.t_max or run.after_halt extends it)",
                                         stem)
                           : std::string());
  };
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  std::size_t skipped = 0;
  if (side_by_side == 1) {
    for (double v0 : speeds) {
      if (stop_requested) {
        ++skipped;
        continue;
      }
      const std::string row = one(v0);
      if (chatty) std::cerr << "\r\033[K" << std::flush;
      fmt::print("{}", row);
      std::fflush(stdout);
    }
  } else {
    // A small pool: each worker takes the next speed; rows are printed in the speeds' order.
    std::vector<std::string> rows(speeds.size());
    std::vector<std::exception_ptr> errors(speeds.size());
    std::atomic<std::size_t> next{0};
    std::vector<std::thread> pool;
    for (int w = 0; w < side_by_side; ++w)
      pool.emplace_back([&] {
        for (std::size_t k; (k = next++) < speeds.size();) {
          if (stop_requested) continue;  // the row stays empty: not started
          try {
            rows[k] = one(speeds[k]);
          } catch (...) {
            errors[k] = std::current_exception();
          }
        }
      });
    for (auto& t : pool) t.join();
    if (chatty) std::cerr << "\r\033[K" << std::flush;
    for (std::size_t k = 0; k < speeds.size(); ++k) {
      if (errors[k]) std::rethrow_exception(errors[k]);
      fmt::print("{}", rows[k]);
      skipped += rows[k].empty();
    }
  }
  if (stop_requested) {
    std::fflush(stdout);
    std::cerr << fmt::format(
        "dem_run: stopped by signal {}: running impacts were checkpointed (--resume continues "
        "them){}\n",
        stop_signal.load(),
        skipped > 0 ? fmt::format("; {} speed(s) not started", skipped) : std::string());
    return 128 + stop_signal.load();
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "dem_run: the DEM engine's impacts. Prepares a granular bed (random loose insertion, "
      "deposition\n"
      "under gravity until at rest; or imports one), fires a sphere into its centre at each speed, "
      "and\n"
      "writes one HDF5 trace per impact (/trace/t,z,v,F; attributes mass, v0, depth, t_stop...) "
      "for\n"
      "poncelet_fit. SCENE is a TOML file or a preset name (dem_run --list).",
      "dem_run"};
  app.set_version_flag("--version", std::string(gi::version));
  Arguments a;
  app.add_option("scene", a.scene, "scene file or preset (paper-D10, paper-D5, s1, small)")
      ->capture_default_str();
  app.add_option("--set", a.overrides,
                 "override a scene key, e.g. --set projectile.diameter=0.02 (repeatable)")
      ->allow_extra_args(false);
  app.add_option("--bed", a.bed,
                 "use this bed: an HDF5 bed from dem_run or a text file of x y z radius (m)");
  app.add_option("-o,--output", a.output,
                 "output directory (default: the scene's output.directory)");
  app.add_option("--speeds", a.speeds, "impact speeds, m/s (comma-separated; default: the scene's)")
      ->delimiter(',')
      ->allow_extra_args(false);
  app.add_option("-j,--threads", a.threads,
                 "threads (default: the scene's run.threads, else all cores)");
  app.add_flag("--prepare-only", a.prepare_only, "prepare (or import) the bed, write it, and stop");
  app.add_flag("--list", a.list, "list the preset scenes and exit");
  std::string profiles;
  for (const auto& p : run_profiles())
    profiles += fmt::format("{}{}: {} (", profiles.empty() ? "" : "; ", p.name, p.description) +
                [&] {
                  std::string s;
                  for (const auto& o : p.overrides) s += (s.empty() ? "" : " ") + o;
                  return s;
                }() +
                ")";
  app.add_option("--profile", a.profile,
                 "a named shortcut for the impacts, its keys set before --set; recorded in every "
                 "impact file (attribute profile). " +
                     profiles);
  app.add_option("--checkpoint-every", a.checkpoint_every,
                 "write DIR/impact-v<v0>.checkpoint every this many wall-clock seconds (0: never)")
      ->capture_default_str();
  app.add_flag("--resume", a.resume,
               "continue impacts from their checkpoints where present (left by --stop-at, "
               "Ctrl-C/SIGTERM, a crash, or a long impact that reached run.t_max short of rest: "
               "give a larger run.t_max to extend it)");
  app.add_option("--stop-at", a.stop_at,
                 "checkpoint and stop each impact at this time after first contact (s), e.g. for a "
                 "job time limit");
  app.add_flag("-q,--quiet", a.quiet, "no progress line on stderr");
  app.add_option("--log-every", a.log_every,
                 "when stderr is not a terminal (a log file), a plain progress line every this "
                 "many seconds (default: none)");
  app.add_option("--engine", a.engine,
                 "dem (this engine) or lammps: write a LAMMPS deck for the same scene and bed, run "
                 "it with lmp when on the PATH, and read the result back (docs/lammps.md)")
      ->capture_default_str();
  app.add_option("--ranks", a.ranks, "MPI ranks for --engine lammps (mpirun -np N)")
      ->capture_default_str();
  app.add_flag("--no-run", a.no_run,
               "with --engine lammps: write the decks and print how to run them");
  app.add_flag("--import", a.import,
               "with --engine lammps: read back the output of decks run by hand");
  app.add_flag("--plan", a.plan,
               "print each impact's time step, steps to t_max and (with a bed) its measured cost "
               "per step and wall time, then stop; writes nothing, prepares no bed");
  app.add_option("--probe-steps", a.probe_steps, "with --plan: steps timed per impact")
      ->check(CLI::Range(1L, 1000000L))
      ->capture_default_str();
  app.footer(
      "Examples:\n"
      "  dem_run small                      # the test scene: a small bed (~25 s), one impact\n"
      "  dem_run s1 --speeds 1,3,5 -o runs/s1\n"
      "  dem_run paper-D10 --set run.t_max=0.02\n"
      "  dem_run s1 --engine lammps --ranks 2   # the same impacts on LAMMPS (MPI)\n"
      "  dem_run paper-D10 --bed results/paper/bed/bed.h5 --plan   # how long, before running\n"
      "Exit status: 0 ok, 2 bad input, 3 numerical failure.");
  if (const auto status = gi::io::parse_command_line(app, argc, argv)) return *status;
  return gi::io::run_tool("dem_run", [&] { return run(a); });
}
