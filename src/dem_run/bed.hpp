#pragma once
// Beds: prepared by loose random insertion and deposition under gravity, imported from a text
// file, measured (height, packing fraction, coordination), written to and read from HDF5.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "dem/engine.hpp"
#include "src/dem_run/scene.hpp"

namespace gi::dem_run {

struct BedStats {
  std::size_t grains = 0;
  // Bed height: the mean, over square columns 2 d_max wide that lie at least d_max from the
  // side walls, of the highest grain top (z + r) among the grains centred in the column.
  double height = 0.0;
  // Packing fraction in the core: x, y at least 2 d_max from the side walls, z from 2 d_max
  // above the floor to 2 d_max below the surface; Monte Carlo with 400 000 points (error given).
  double packing_fraction = 0.0, packing_fraction_error = 0.0;
  // Coordination of the grains centred in the core: f(n_c) for n_c = 0, 1, ... and the mean.
  std::vector<long> coordination;
  double coordination_mean = 0.0;
  double core[6] = {0, 0, 0, 0, 0, 0};  // x0, x1, y0, y1, z0, z1
};

struct Bed {
  std::vector<dem::ParticleSpec> grains;
  // The tangential springs of its contacts at rest (prepared beds): without them the friction
  // that holds the packing is gone, and the whole bed starts to re-settle at the first step.
  std::vector<dem::SpringRecord> springs;
  bool has_springs = false;  // false: an imported bed, or a file from before they were stored
  BedStats stats;
  std::string origin;                   // "prepared" or "imported from <file>"
  double settle_time = 0.0;             // s of simulated deposition (prepared beds)
  double softening = 1.0;               // E was divided by this during deposition, then restored
  double deposition_restitution = 0.0;  // e of every contact during deposition (0: the scene's)
  double relax_damping = 0.0;           // 1/s, background drag after the fall (0: none)
  double stiffening_damping = 0.0;      // 1/s, background drag while re-stiffening
  bool at_rest = true;
};

using Progress = std::function<void(const std::string&)>;

// Random loose insertion of non-overlapping grains (deterministic for the scene's seed).
std::vector<dem::ParticleSpec> insert_grains(const Scene& scene);
// Insertion, deposition until at rest (BedSpec::rest_energy), restored stiffness, statistics.
Bed prepare_bed(const Scene& scene, int threads, const Progress& progress);
// Statistics of grains at rest in the scene's box (an engine is built to count contacts).
BedStats measure_bed(const Scene& scene, const std::vector<dem::ParticleSpec>& grains);

// A text bed (x y z radius per line) as grains of the scene's bed material.
Bed import_bed_text(const Scene& scene, const std::string& path);
void write_bed(const std::string& path, const Bed& bed, const Scene& scene);
Bed read_bed(const std::string& path);
// A key of what the bed depends on (materials, container, bed, seed), stored in the bed file so
// that a later run reuses it only when it would prepare the same bed.
std::string bed_key(const Scene& scene);

// The bed an impact starts from without preparing one: `given` (an HDF5 bed, or a text file of
// x y z radius per line; checked against the scene), else the one this scene wrote to
// DIR/bed.h5 before (the same bed_key, its springs stored). nullopt when it has to be prepared.
// `path` is where the bed is, or where a prepared one goes; `reused` says it came from DIR.
struct FoundBed {
  std::optional<Bed> bed;
  std::string path;
  bool reused = false;
};
FoundBed find_bed(const Scene& scene, const std::string& given, const std::filesystem::path& dir);

}  // namespace gi::dem_run
