// The DEM engine: Hertz–Mindlin spheres with Coulomb friction between plane walls, under
// gravity, integrated with velocity Verlet (translation and spin).
//
// Storage is struct-of-arrays, indexed by a slot that the spatial sort changes; particles are
// named by their id (their position in the constructor's list), which never changes.
//
// One step: sleeping update → half kick + drift of awake particles → neighbour rebuild when the
// largest displacement since the last build exceeds half the skin (with a spatial sort every
// `sort_every` rebuilds) → pair forces (pairs with at least one awake particle) → per-particle
// gather of the pair forces in a fixed order, plus wall contacts → half kick → guards.
//
// Determinism: every parallel loop writes only its own slots (a pair's force into the pair's
// record, a particle's sum into the particle), and each particle sums its pairs in the order of
// the neighbour list, which does not depend on the thread count; sums over all particles
// (energies) are serial. So 1 and 2 threads give the same bits.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/contact_law.hpp"
#include "dem/material.hpp"
#include "dem/vec3.hpp"

namespace gi::dem {

// A half-space wall: particles live on the side `normal` points to; `point` lies on the plane.
struct Wall {
  std::string name;
  Vec3 point;
  Vec3 normal;  // unit
  int material = 0;
};

struct ParticleSpec {
  Vec3 position;
  Vec3 velocity;
  Vec3 spin;
  double radius = 0.0;
  int material = 0;
  bool can_sleep = true;  // false for the projectile
};

// Sleeping (off unless enabled). A grain is quiet when |v| and R|ω| are below `speed` and the
// net force on it (contacts + gravity) is below `force_ratio` times its weight (times m·1 m/s²
// without gravity). A grain quiet for `quiet_steps` consecutive steps that touches no active
// grain (awake and not quiet) falls asleep: it is not integrated and its contacts with other
// sleeping grains are not computed. A sleeping grain wakes as soon as it touches an active grain.
struct SleepSettings {
  bool enabled = false;
  double speed = 1e-3;       // m/s
  double force_ratio = 0.5;  // of the weight
  int quiet_steps = 100;
  bool wake_on_force = true;  // also wake when the contact forces no longer balance the weight
};

// Guards against a numerical failure: they throw NumericalFailure with a suggested time step.
struct GuardSettings {
  double max_overlap = 0.05;    // of the smaller radius of a contact
  int energy_every = 1000;      // steps between energy checks (0: never)
  double energy_growth = 0.05;  // allowed growth of E_total over its minimum, relative to the
                                // largest kinetic + elastic energy seen (plus a weight-scale floor)
};

struct EngineSettings {
  double dt = 0.0;              // s; 0 = automatic (time_step.hpp)
  double expected_speed = 1.0;  // m/s: fastest relative contact speed, for the automatic step
  double steps_per_contact = 50.0;
  // Adaptive step: every step resolves the shortest contact that the current state can make
  // (time_step.hpp, "adaptive") with `steps_per_contact` steps, at most 0.2 T_R; `dt` is then
  // only the first step. Off: every step is `dt`.
  bool adaptive_dt = false;
  Vec3 gravity{0.0, 0.0, -9.81};
  double skin = 0.0;  // m; 0 = 0.1 × the median diameter
  // Background drag −γ m v and −γ I ω on every awake particle (s^-1). For bed preparation only
  // (it calms a poured bed fast); 0, the default, costs nothing and is what impacts use.
  double viscous_damping = 0.0;
  bool damping_in_spring = false;  // LAMMPS's Coulomb truncation (contact_law.hpp), for comparisons
  int threads = 1;
  int min_particles_per_thread = 2000;  // fewer particles per thread: fewer threads (results
                                        // do not depend on the thread count either way)
  int sort_every = 8;                   // rebuilds between spatial sorts (0 = never)
  SleepSettings sleep;
  GuardSettings guard;
};

class NumericalFailure : public std::runtime_error {
 public:
  NumericalFailure(const std::string& what, double suggested_dt)
      : std::runtime_error(what), suggested_dt_(suggested_dt) {}
  double suggested_dt() const { return suggested_dt_; }

 private:
  double suggested_dt_;
};

struct Energies {
  double translational = 0.0;
  double rotational = 0.0;
  double gravitational = 0.0;  // −Σ m g·x
  double elastic = 0.0;        // Hertz + tangential springs, pairs and walls
  double total() const { return translational + rotational + gravitational + elastic; }
};

// Wall-clock seconds spent in each phase since construction.
struct PhaseTimes {
  double neighbor = 0.0;     // cell binning, list build, spatial sort, history transfer
  double contacts = 0.0;     // pair forces
  double walls = 0.0;        // gather of pair forces and wall contacts
  double integration = 0.0;  // kicks and drift
  double sleeping = 0.0;     // quiet/wake bookkeeping
};

// One contact as reported to observers (snapshots): ids, centres and the normal force.
struct ContactView {
  std::uint32_t a = 0;
  std::int64_t b = 0;  // particle id, or −1 − wall index for a wall contact
  Vec3 xa, xb;         // centres (for a wall: the contact point)
  double normal_force = 0.0;
  double overlap = 0.0;
};

// A contact's tangential (Mindlin) spring, by particle ids, as seen from particle a: what a
// static packing needs besides its positions to restart in equilibrium (friction holds it).
struct SpringRecord {
  std::uint32_t a = 0;
  std::int64_t partner = 0;  // particle id, or −1 − wall index for a wall contact
  Vec3 shear;                // m, in the tangent plane
};

class Engine {
 public:
  Engine(MaterialTable materials, std::vector<Wall> walls,
         const std::vector<ParticleSpec>& particles, EngineSettings settings);
  ~Engine();
  // A copy is a full, independent engine (contact history included): settle a bed once, then
  // copy it for each impact.
  Engine(const Engine&);
  Engine& operator=(const Engine&);
  Engine(Engine&&) noexcept;
  Engine& operator=(Engine&&) noexcept;

  void step();
  void run(long steps);
  // Steps until time() == t exactly (t > time()): with a fixed step, round((t − time())/dt)
  // steps and the clock set to t; with the adaptive step, the interval cut into equal steps no
  // longer than the state allows. So samples taken between calls lie on the caller's grid.
  void advance_to(double t);

  double time() const;
  double dt() const;  // the step the next step() takes
  // The shortest and longest step taken so far (both dt() before the first step).
  double smallest_step() const;
  double largest_step() const;
  double skin() const;  // neighbour-list skin (m), resolved from the settings
  long steps() const;
  long rebuilds() const;
  std::size_t neighbor_pairs() const;  // pairs in the Verlet list
  std::size_t contacts() const;        // of which touching
  std::size_t size() const;
  std::size_t awake_count() const;
  const PhaseTimes& phase_times() const;
  const EngineSettings& settings() const;

  // By particle id.
  Vec3 position(std::uint32_t id) const;
  Vec3 velocity(std::uint32_t id) const;
  Vec3 spin(std::uint32_t id) const;
  double radius(std::uint32_t id) const;
  double mass(std::uint32_t id) const;
  bool asleep(std::uint32_t id) const;
  // Sum of the contact forces on the particle at the last step (no gravity).
  Vec3 contact_force(std::uint32_t id) const;
  // Number of particles and walls it touches.
  int contact_count(std::uint32_t id) const;
  // Sets a particle's velocity and spin (and wakes it); the energy guard restarts from here.
  void set_velocity(std::uint32_t id, const Vec3& v, const Vec3& spin);
  // Moves a particle (the neighbour list is rebuilt before the next force evaluation).
  void set_position(std::uint32_t id, const Vec3& x);
  // Settings that may change between steps (nothing else may: the list geometry depends on it).
  void set_sleep(const SleepSettings& sleep);
  void set_threads(int threads);
  void set_viscous_damping(double gamma);
  // New materials (same count; e.g. the real stiffness after a softened deposition) and the
  // time step that goes with them; contact history is kept.
  void set_materials(MaterialTable materials, double dt);
  const MaterialTable& materials() const;

  // The current state as specs, by id (positions, velocities, spins; contact history is not
  // included): to continue from a settled bed in a new engine.
  std::vector<ParticleSpec> particle_specs() const;

  Energies energies() const;
  Vec3 momentum() const;
  Vec3 angular_momentum() const;  // about the origin, orbital + spin
  void for_each_contact(const std::function<void(const ContactView&)>& visit) const;
  // Every touching contact's spring, and their restoration (a saved static bed): each record
  // must name a pair within the neighbour list's reach (else std::invalid_argument); the forces
  // are then recomputed, so the first step starts from the balanced packing.
  std::vector<SpringRecord> springs() const;
  void set_springs(const std::vector<SpringRecord>& records);

  // Checkpoints: the whole state (particles, neighbour list, contact history, counters), so that
  // a loaded engine continues bit for bit as the saved one would have. Threads may differ.
  void save(std::ostream& out) const;
  static Engine load(std::istream& in);

  // The shortest Hertz contact among these particles and walls at relative speed `speed`.
  static double shortest_contact_time(const MaterialTable& materials,
                                      const std::vector<Wall>& walls,
                                      const std::vector<ParticleSpec>& particles, double speed);
  // The automatic step for these particles, materials and walls (time_step.hpp).
  static double automatic_time_step(const MaterialTable& materials, const std::vector<Wall>& walls,
                                    const std::vector<ParticleSpec>& particles, double speed,
                                    double steps_per_contact);

 private:
  struct State;
  Engine() = default;
  std::unique_ptr<State> s_;
};

}  // namespace gi::dem
