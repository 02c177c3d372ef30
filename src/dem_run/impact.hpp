#pragma once
// One impact: the projectile placed at the bed's centre at first contact, fired down at v0, run
// until it stays at rest (|v|/v0 below run.stop_ratio for run.hold), until run.after_halt after
// it halted without coming to rest (when set), or until run.t_max.

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "dem/engine.hpp"
#include "src/dem_run/scene.hpp"

namespace gi::dem_run {

struct Snapshot {
  double time = 0.0;                         // after first contact
  std::vector<dem::ParticleSpec> particles;  // grains then the projectile (last)
  std::vector<dem::Vec3> forces;             // contact force per particle
  std::vector<std::uint8_t> asleep;
  std::vector<dem::ContactView> contacts;  // in the slab through the impact axis
};

struct ImpactResult {
  double v0 = 0.0, mass = 0.0, diameter = 0.0, gravity = 9.81;
  std::vector<double> t, z, v, F, F_avg;  // s, m, m/s, N (z, v down; F resists the motion)
  std::vector<double> contacts;           // projectile contacts per sample
  double depth = 0.0, t_stop = 0.0;
  // The ball's lowest point at first contact, m above the floor, where the ball was placed on the
  // highest grain under it (dem::contact_height); −1: not known.
  double contact_height = -1.0;
  // The halt: the first sample below the rest threshold while touching grains, and z there (−1:
  // never). At rest it is t_stop or earlier (the speed may rise above the threshold again); at
  // t_max it says when the ball stopped penetrating (on the paper bed a relaxing bed can lift a
  // halted ball faster than the threshold for good).
  double t_halt = -1.0, depth_halt = 0.0;
  std::string ended;               // "rest", "halted", "t_max" or "interrupted"
  bool checkpoint_kept = false;    // ended short of rest, its checkpoint kept to extend
  std::string engine = "dem_run";  // or "lammps"
  double dt = 0.0;                 // the step; with dt_mode "adaptive", the mean step
  std::string dt_mode = "fixed";
  double dt_min = 0.0, dt_max = 0.0;  // the shortest and longest step taken
  long steps = 0;
  double wall_seconds = 0.0;
  std::size_t awake_at_end = 0, particles = 0;
  std::vector<Snapshot> snapshots;
};

struct ImpactProgress {
  double time = 0.0, t_max = 0.0, depth = 0.0, speed = 0.0, steps_per_second = 0.0,
         eta_seconds = 0.0;  // to t_max, or to t_halt + after_halt once halted: an upper bound
  std::size_t awake = 0, particles = 0;  // awake counts only with sleeping on (else 0)
  double dt = 0.0;                       // the step now, with the adaptive step (else 0)
};

// One sample is slow enough to count towards rest: |v| below `threshold` while the projectile
// touches grains (a bounce apex in free flight is slow too). The rest test and the halt share it.
bool below_threshold(double speed, double contacts, double threshold);
// The stop rule, one sample at a time: at rest once |v| has stayed below `threshold` while the
// projectile touches grains (a bounce apex in free flight is slow too) for `hold` seconds.
// `below_since` carries the state (−1: not below); returns true when at rest, t_stop then being
// below_since.
bool rest_reached(double t, double speed, double contacts, double threshold, double hold,
                  double& below_since);
// The end of a ball that halted but does not come to rest (on the paper bed at 4-6 m/s the
// relaxing bed lifts it, by ~0.2 mm at 5-13 mm/s, faster than the threshold for good): true once
// `after_halt` seconds have passed since the halt at t_halt (−1: not halted yet); never when
// after_halt is 0. The run then ends "halted", its t_stop being t_halt.
bool halt_expired(double t, double t_halt, double after_halt);
// Every end rule for one sample, in the order both engines apply them: marks the halt (t_halt,
// −1 until then), then "rest" (t_stop = below_since) or "halted" (t_stop = t_halt), else "" to
// go on. run_impact and the LAMMPS trace reader call it; t_max is theirs to test.
std::string end_reached(double t, double speed, double contacts, double threshold,
                        const RunSpec& run, double& below_since, double& t_halt);
// The depth at t_stop (the first sample at or after it); fills r.depth.
void set_depth_at_stop(ImpactResult& r);
// The halt (t_halt, depth_halt) from the trace: the first sample below_threshold.
void set_halt(ImpactResult& r, double threshold);

// Centred moving average of F over `window` seconds (samples at spacing dt_sample).
std::vector<double> time_average(const std::vector<double>& t, const std::vector<double>& f,
                                 double window);

// Checkpoints: written to `path` every `every_seconds` of wall time (0: never) and, when
// stop_at > 0, at the first sample at or after stop_at seconds after first contact, where the run
// then returns with ended = "interrupted". With `resume`, an existing checkpoint at `path` is
// continued (the result equals an uninterrupted run bit for bit). A completed run removes it.
struct CheckpointOptions {
  std::string path;
  double every_seconds = 0.0;
  double stop_at = 0.0;
  bool resume = false;
  // Set (e.g. by a SIGINT handler) to checkpoint at the next sample and stop as "interrupted".
  const std::atomic<bool>* stop_requested = nullptr;
};

// springs: the bed's contact springs at rest (Bed::springs), restored before the first step.
ImpactResult run_impact(const Scene& scene, const std::vector<dem::ParticleSpec>& grains,
                        const std::vector<dem::SpringRecord>& springs, double v0, int threads,
                        const std::function<void(const ImpactProgress&)>& progress,
                        const CheckpointOptions& checkpoint = {});

// What an impact will cost, before running it (dem_run --plan): its first step (fixed, or the
// adaptive step's first), the steps to t_max at that step (an upper bound for a fixed step: an
// impact that comes to rest earlier stops there), and, with the bed's grains given, the wall
// seconds per step measured on a probe of `probe_steps` steps of the impact's own engine (the
// projectile just above the bed, the grains settled as stored). Without grains (no bed yet) the
// step comes from the scene's grain size range and nothing is probed (seconds_per_step = 0).
struct ImpactPlan {
  double dt = 0.0;
  std::string dt_mode = "fixed";
  long steps_to_t_max = 0;
  double seconds_per_step = 0.0;
};
ImpactPlan plan_impact(const Scene& scene, const std::vector<dem::ParticleSpec>& grains,
                       const std::vector<dem::SpringRecord>& springs, double v0, int threads,
                       long probe_steps);

}  // namespace gi::dem_run
