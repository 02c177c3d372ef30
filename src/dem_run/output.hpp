#pragma once
// dem_run's files (docs/dem-run.md): one HDF5 file per impact (/trace, snapshots), VTK files of
// the snapshots for ParaView, and the tracks of an explicit-particle scene. Each is written to a
// temporary name and renamed when complete.

#include <string>
#include <vector>

#include "src/dem_run/impact.hpp"
#include "src/dem_run/scene.hpp"

namespace gi::dem_run {

struct ImpactFileInfo {
  std::string bed;  // the bed file used
  double bed_height = 0.0, packing_fraction = 0.0;
};

// The file stem of the impact at v0: "impact-v" and v0 as %g with the point as p
// (0.5 -> impact-v0p5).
std::string impact_name(double v0);

void write_impact(const std::string& path, const ImpactResult& r, const Scene& scene,
                  const ImpactFileInfo& info);
// <stem>-particles-<k>.vtk and <stem>-contacts-<k>.vtk for each snapshot; returns the paths.
std::vector<std::string> write_snapshot_vtk(const std::string& stem, const ImpactResult& r);

struct Track {
  std::uint32_t id = 0;
  std::vector<double> t;
  std::vector<double> position, velocity, spin, force;  // N × 3
};
struct ParticleRun {
  std::vector<Track> tracks;
  double dt = 0.0;
  long steps = 0;
  double energy_start = 0.0, energy_end = 0.0;
  std::string engine = "dem_run";  // or "lammps"
};
ParticleRun run_particles(const Scene& scene, int threads);
void write_tracks(const std::string& path, const ParticleRun& run, const Scene& scene);

}  // namespace gi::dem_run
