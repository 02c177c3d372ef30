#pragma once
// A dem_run scene: what a TOML scene file (data/scenes/*.toml, docs/dem-run.md) describes, as
// plain data, validated. Every rejection is an io::InputError naming the file, the key, the
// value and what is expected, raised before anything runs.

#include <string>
#include <vector>

#include "dem/engine.hpp"

namespace gi::dem_run {

inline constexpr int kContainerWalls = 5;

struct BedSpec {
  std::string material;
  double diameter_min = 0.0, diameter_max = 0.0;  // m, uniform distribution of diameters
  long grains = 0;                                // either grains ...
  double height = 0.0;                            // ... or a target bed height (m)
  std::string file;                               // import instead: .txt (x y z radius) or .h5
  double settle_time_max = 2.0;                   // s of simulated deposition at most
  double rest_energy = 1e-5;                      // at rest: kinetic energy per grain below this
                                                  // fraction of m g d (mean grain)
  double softening = 1.0;                         // E divided by this during deposition
  double restitution = 0.0;          // e of every contact during deposition; 0 = the materials'
  double steps_per_contact = 20.0;   // time step of the deposition (the impact: run's own)
  double relax_damping = 0.0;        // 1/s: background drag once the column has fallen (0 = none)
  double stiffening_damping = -1.0;  // 1/s while re-stiffening; < 0: 10 x relax_damping
  bool sleep = true;  // settled grains sleep while the rest still falls (the recorded beds did)
};

struct ProjectileSpec {
  double diameter = 0.0;  // m
  std::string material;
  std::vector<double> speeds;  // m/s, downward
};

// Bounds that keep a run finite (a run ends, its arrays fit in memory): the paper's bed has
// 124 000 grains and its impacts last 0.1 s at 1-10 m/s.
inline constexpr long kMostGrains = 100000000;
inline constexpr double kFastestImpact = 1e3;  // m/s: beyond, no granular contact law holds
inline constexpr double kLongestRun = 100.0;   // s of simulated time (t_max, settling)

struct RunSpec {
  double dt = 0.0;           // s; 0 = automatic (the first step when adaptive)
  bool adaptive_dt = false;  // dt = "adaptive": every step from the state (dem/time_step.hpp)
  double steps_per_contact = 50.0;
  double t_max = 0.05;       // s after first contact
  double stop_ratio = 1e-3;  // stop when |v| / v0 stays below this ...
  double hold = 2e-4;        // ... for this long (s)
  double after_halt = 0.0;   // s: a ball halted this long (impact.hpp, halt_expired) but not at
                             // rest ends "halted"; 0 = never (runs to rest or t_max)
  int threads = 0;           // 0 = all cores
  int min_particles_per_thread = 2000;  // fewer per thread: fewer threads (same results)
  bool damping_in_spring = false;       // coulomb_truncation = "spring+damping" (LAMMPS's)
  bool restore_springs = true;          // start impacts from the bed's contact springs
  double max_overlap = 0.05;            // overlap guard, fraction of the smaller radius
  // The impact's Young's moduli divided by this (a shortcut: longer contacts, larger steps;
  // docs/dem-run.md). The bed keeps the scene's moduli: it is prepared, keyed and stored at them.
  double softening = 1.0;
  // When > 0, each impact softens by at most the factor at which a bed grain struck head-on by
  // the projectile at v0 would overlap it by this fraction of the grain's radius (Hertz), so
  // that the fastest impacts soften less (Scene::impact_softening).
  double softening_overlap = 0.0;
};

struct OutputSpec {
  std::string directory = "dem-output";
  double trace_interval = 1e-6;   // s between trace samples
  double force_window = 25e-6;    // s, the time average of F (the paper's 25 µs)
  std::vector<double> snapshots;  // times after first contact (s)
  double slab_width = 0.0;        // m, contact network slab through the axis; 0 = 2 D
};

struct ExplicitParticle {
  dem::ParticleSpec spec;
  bool track = false;
};

struct Scene {
  std::string source;  // the file (or preset) it came from
  std::string text;    // the scene as given, overrides applied (TOML)
  std::string name;
  unsigned long seed = 1;
  std::vector<dem::Material> materials;
  double box_x = 0.0, box_y = 0.0;  // container (m), walls at 0 and at the size
  int container_material = 0;
  BedSpec bed;
  int bed_material = 0;
  ProjectileSpec projectile;
  int projectile_material = 0;
  RunSpec run;
  dem::SleepSettings sleep;
  OutputSpec output;
  std::vector<ExplicitParticle> particles;  // a scene of explicit particles has no bed

  bool explicit_particles() const { return !particles.empty(); }
  // The container: floor, x = 0, x = box_x, y = 0, y = box_y (kContainerWalls, in this order;
  // none for explicit particles without a box).
  std::vector<dem::Wall> walls() const;
  dem::MaterialTable material_table() const;
  // The softening of the impact at v0: run.softening, lowered (not below 1) where
  // run.softening_overlap asks for it.
  double impact_softening(double v0) const;
  // The impact's: every Young's modulus divided by impact_softening(v0).
  dem::MaterialTable impact_material_table(double v0) const;
  std::string profile;  // the run profile that set some keys (load_scene), or empty
  // The engine settings of a run of this scene (time step, steps per contact, threads, sleeping,
  // truncation rule) for the fastest expected speed; every engine built for a scene uses these.
  dem::EngineSettings engine_settings(double expected_speed, int threads) const;
  // Threads for a run: `requested` when > 0, else run.threads, else every core.
  int thread_count(int requested) const;
  // The fastest expected speed of an explicit-particle scene: twice the fastest particle, at
  // least 0.1 m/s.
  double particles_expected_speed() const;
};

// Parses and validates; `overrides` are `key.path=value` strings (value in TOML syntax, bare
// words taken as strings) applied before validation.
// Checks particles about to be simulated in this scene (an imported bed, explicit particles)
// and throws io::InputError naming `source` and the first particle at fault: a finite position
// and radius, a material of the scene, inside the container (within 1 % of the radius: a settled
// bed from a soft-contact engine presses its outer grains into the walls), and no two
// overlapping by more than run.max_overlap of the smaller radius (the engine's guard would stop
// at the first step). `what` names one ("grain", "particle").
void check_particles(const Scene& scene, const std::vector<dem::ParticleSpec>& particles,
                     const std::string& source, const std::string& what);

Scene parse_scene(const std::string& text, const std::string& source,
                  const std::vector<std::string>& overrides = {});
// Impact speeds given beside a scene (dem_run --speeds, the Python module): each in
// (0, kFastestImpact] m/s, else an InputError naming `option` (the scene's own: parse_scene).
void check_speeds(const std::vector<double>& speeds, const std::string& option);

// Named sets of overrides that cheapen an impact, measured against the careful reference
// (docs/benchmarks.md, "DEM work-precision"); never the default.
struct RunProfile {
  std::string_view name, description;
  std::vector<std::string> overrides;
};
const std::vector<RunProfile>& run_profiles();
const RunProfile* find_run_profile(std::string_view name);  // nullptr when there is none

// Reads a file, or a preset name from data/scenes/. A `profile` (run_profiles) applies its
// overrides before `overrides`, which win; the scene records its name.
Scene load_scene(const std::string& path_or_preset, const std::vector<std::string>& overrides = {},
                 const std::string& profile = {});
// data/scenes/<name>.toml if `name` is a preset, else empty.
std::string preset_path(const std::string& name);
std::vector<std::string> preset_names();

}  // namespace gi::dem_run
