#pragma once
// The same scene on LAMMPS (GRANULAR package, MPI): an input deck and a data file written from a
// dem_run scene and bed, the run itself when `lmp` is on the PATH, and LAMMPS's output read back
// into dem_run's own results (ImpactResult, ParticleRun), so that the trace and track files and
// everything downstream are the same whichever engine made them. docs/lammps.md maps every
// parameter and says which ones do not map exactly.

#include <string>
#include <vector>

#include "dem/material.hpp"
#include "src/dem_run/impact.hpp"
#include "src/dem_run/output.hpp"
#include "src/dem_run/scene.hpp"

namespace gi::dem_run::lammps {

// --- Parameter mapping (pure) ---------------------------------------------------------------

// LAMMPS's `damping tsuji` turns its restitution argument e' into α by Tsuji's polynomial fit;
// ours solves α(e) exactly. This is the e' whose polynomial gives our α (so both engines damp
// alike), found by bisection on [0, 1.1] where the polynomial decreases.
double tsuji_polynomial(double e);
double restitution_argument_for(double alpha);

// The arguments `hertz/material E e' ν tangential mindlin k_t 1.0 μ` of one contact, chosen so
// that LAMMPS computes our E*, G*, α and μ: E = 2E*, ν = 0, k_t = 8G*, e' from α (pairs and
// walls alike; docs/lammps.md).
struct HertzArguments {
  double youngs_modulus = 0.0, restitution = 0.0, poisson_ratio = 0.0, tangential_stiffness = 0.0,
         friction = 0.0;
};
HertzArguments pair_arguments(const dem::PairMaterial& p);
HertzArguments wall_arguments(const dem::PairMaterial& p);

// --- Decks ------------------------------------------------------------------------------------

struct Deck {
  std::string directory;
  std::string input;          // in.<name>
  std::string data;           // <name>.data
  std::string output;         // what LAMMPS writes (trace or tracks, whitespace-separated columns)
  std::string log;            // log.<name>
  long projectile = 0;        // LAMMPS atom id of the projectile (impacts)
  double z0 = 0.0;            // its centre at first contact (m)
  double mass = 0.0;          // kg
  double dt = 0.0;            // s
  std::vector<long> tracked;  // atom ids written (explicit scenes)
};

// An impact at v0 into `grains` (the bed), with the same start, time step and stop rule as
// run_impact. Writes <dir>/<name>.data and <dir>/in.<name>.
Deck write_impact_deck(const Scene& scene, const std::vector<dem::ParticleSpec>& grains, double v0,
                       const std::string& dir, const std::string& name);
// An explicit-particle scene (tracks of the particles marked `track`).
Deck write_particles_deck(const Scene& scene, const std::string& dir, const std::string& name);

// --- Running and reading back -----------------------------------------------------------------

// The `lmp` executable on the PATH, or empty.
std::string find_lmp();
// The command line that runs a deck (mpirun -np N when ranks > 1).
std::string command_line(const Deck& deck, const std::string& lmp, int ranks);
// Runs it; throws std::runtime_error naming the log when LAMMPS fails.
void run(const Deck& deck, const std::string& lmp, int ranks);

// LAMMPS's trace as dem_run's result: the same samples, time average, stop rule and depth.
ImpactResult read_impact(const Deck& deck, const Scene& scene, double v0);
ParticleRun read_particles(const Deck& deck, const Scene& scene);

}  // namespace gi::dem_run::lammps
