#include "dem/engine.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <istream>
#include <limits>
#include <numbers>
#include <optional>
#include <ostream>
#include <string>
#include <type_traits>

#include "dem/binary_archive.hpp"
#include "dem/contact_batch.hpp"
#include "dem/neighbor_list.hpp"
#include "dem/time_step.hpp"

namespace gi::dem {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string format(const char* fmt, auto... args) {
  char buf[512];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

constexpr std::uint32_t kSideJ = 0x80000000u;  // incidence entry: the particle is the pair's j
constexpr double kRayleighFraction = 0.2;      // of the Rayleigh time: the conventional bound
constexpr double kStepGrowth = 1.02;           // adaptive step: the most it grows per step

// Pairs per chunk of the two-pass force loop (its index buffer lives on the stack).
constexpr std::size_t kPairChunk = 256;

// What a contact remembers across a neighbour rebuild.
struct History {
  std::uint32_t partner = 0;  // new slot of the partner (pairs) or wall index
  Vec3 shear;
  double normal = 0.0, overlap = 0.0;
};

// Cuts slots [0, cost.size()) into `parts` contiguous ranges of about equal total cost; returns
// the parts + 1 range starts (the last is cost.size()).
std::vector<std::size_t> cut_by_cost(const std::vector<double>& cost, int parts) {
  const std::size_t np = cost.size();
  double total = 0.0;
  for (double c : cost) total += c;
  std::vector<std::size_t> begin(static_cast<std::size_t>(parts) + 1, np);
  begin[0] = 0;
  double run = 0.0;
  int b = 1;
  for (std::size_t p = 0; p < np && b < parts; ++p) {
    run += cost[p];
    if (run >= total * b / parts) begin[static_cast<std::size_t>(b++)] = p + 1;
  }
  return begin;
}

}  // namespace

struct Engine::State {
  MaterialTable materials;
  std::vector<Wall> walls;
  EngineSettings settings;
  double dt = 0.0;  // the next step
  double time = 0.0;
  long steps = 0;
  // The adaptive step (time_step.hpp): constants of the stiffest contact, the largest overlaps
  // of the last pair pass and wall pass, the step the state allows before the cut into equal
  // steps, the interval's end (advance_to; +inf: none), the steps' range.
  double contact_time_unit = 0.0;  // shortest t_c at 1 m/s
  double overlap_speed = 0.0;      // c of v_ξ² = c ξ^{5/2}
  double step_cap = 0.0;           // 0.2 T_R
  double xi_max_pairs = 0.0, xi_max_walls = 0.0;
  double dt_wanted = 0.0;
  double target_time = std::numeric_limits<double>::infinity();
  double dt_smallest = 0.0, dt_largest = 0.0;
  void init_adaptive();
  double wanted_step(double vmax2) const;
  // Cuts what is left of the interval into equal steps of at most `want`.
  double split(double want) const {
    const double left = target_time - time;
    if (!std::isfinite(left) || at_target()) return want;
    return left / std::max(1.0, std::ceil(left / want - 1e-9));
  }
  bool at_target() const { return target_time - time <= 1e-9 * dt; }
  long rebuilds = 0;
  bool friction = false;
  PhaseTimes times;

  // Particles (struct of arrays, by slot).
  std::vector<Vec3> x, v, w, f, tq;
  double travel =
      0.0;  // Σ over steps of the largest |v| Δt since the last build: bounds every displacement
  std::vector<double> r, m, inv_m, inv_i;
  std::vector<int> mat;
  std::vector<std::uint8_t> awake, can_sleep;
  std::vector<int> quiet;
  std::vector<std::uint32_t> id, slot;  // slot → id, id → slot
  std::vector<int> reach;

  // Pairs (i-major neighbour list) and their contact records.
  std::vector<std::uint32_t> pi, pj;
  std::vector<ContactConstants> pc;
  std::vector<Vec3> pshear;
  std::vector<double> poverlap, pnormal;
  std::vector<Vec3> pforce, pcross;  // written for pairs touching a boundary particle, and for
                                     // every pair when sleeping is on (a sleeper's wake test)
  bool records_stale = true;         // after a rebuild: compute frozen (both asleep) pairs once too
  std::vector<std::uint32_t> inc_start, inc;  // per particle: its pairs, kSideJ marks side j

  // Force blocks, one per thread: the pair list cut into contiguous ranges at owner boundaries.
  // A particle whose pairs all lie in one block is owned by it and summed there directly, in
  // list order; the others (boundary, owner −1) are summed from pair records in the same order
  // afterwards. Either way a particle's sum runs over its pairs in list order, so where the cuts
  // fall changes no bit of the result: they can follow measured times.
  int blocks = 1;
  std::vector<double> block_seconds;  // pair-phase time per block since the last rebuild
  std::vector<ContactBatch> batches;  // per thread: staging of the pair loop's contacts
  std::vector<std::size_t> block_begin;
  std::vector<std::size_t> slot_begin;  // particle ranges that follow the blocks (same threads
                                        // touch the same particles in every phase)
  // Particle ranges of the finishing pass, one per thread, cut by its own cost (wall contacts
  // and the record sums of boundary particles) rather than the pair blocks' cost: a bed's floor
  // layer lies in the first slots, so following the blocks gave one thread every floor contact.
  // A particle is finished from its own data only, so the cut changes no bit.
  std::vector<std::size_t> finish_begin;
  void cut_finish_ranges() {
    const std::size_t np = n();
    const int parts = std::max(1, threads());
    std::vector<double> cost(np);
    for (std::size_t p = 0; p < np; ++p)
      cost[p] = 1.0 + 4.0 * (wc_start[p + 1] - wc_start[p]) +
                (owner[p] < 0 ? 0.5 * (inc_start[p + 1] - inc_start[p]) : 0.0);
    finish_begin = cut_by_cost(cost, parts);
  }
  std::vector<int> owner;
  std::vector<std::vector<std::uint32_t>> block_owned;

  // Wall candidates (walls within radius + skin), per particle CSR.
  std::vector<std::uint32_t> wc_start, wc_wall;
  std::vector<ContactConstants> wc_c;
  std::vector<Vec3> wc_shear, wc_force;
  std::vector<double> wc_overlap;

  std::optional<NeighborBuilder> builder;
  bool force_rebuild = false;
  std::vector<std::uint8_t> sleep_active;  // scratch of sleep_update (awake and not quiet)
  // Sleepers that touched an awake grain in the last pair pass (or lost a contact with one):
  // only they can have a changed balance, so only they are tested for waking. A sleeper whose
  // partners all sleep has frozen contacts, the forces of its last (negative) test.
  std::vector<std::uint8_t> touched;
  // Per chunk of kPairChunk pairs (global index k / kPairChunk): the number of awake ends. A
  // chunk at zero holds only frozen pairs and is skipped whole; counts follow every sleep or
  // wake, and are recounted after a rebuild or a change from outside (chunks_dirty).
  std::vector<int> chunk_awake;
  bool chunks_dirty = true;
  void count_chunks() {
    chunk_awake.assign((pi.size() + kPairChunk - 1) / kPairChunk, 0);
    for (std::size_t k = 0; k < pi.size(); ++k)
      chunk_awake[k / kPairChunk] += awake[pi[k]] + awake[pj[k]];
    chunks_dirty = false;
  }
  void count_change(std::uint32_t p, int delta) {  // p fell asleep (-1) or woke (+1)
    if (chunks_dirty) return;
    for (std::uint32_t q = inc_start[p]; q < inc_start[p + 1]; ++q)
      std::atomic_ref<int>(chunk_awake[(inc[q] & ~kSideJ) / kPairChunk])
          .fetch_add(delta, std::memory_order_relaxed);
  }

  // Guards.
  double e_min = std::numeric_limits<double>::infinity();
  double e_scale = 0.0;
  double weight_scale = 0.0;

  State(MaterialTable mt, std::vector<Wall> ws, EngineSettings st)
      : materials(std::move(mt)), walls(std::move(ws)), settings(st) {}

  std::size_t n() const { return x.size(); }
  // Below min_particles_per_thread the fork/join costs more than the loops: use fewer threads.
  int threads() const {
    const std::size_t per =
        static_cast<std::size_t>(std::max(1, settings.min_particles_per_thread));
    const int useful = std::max(1, static_cast<int>(x.size() / per));
    return std::max(1, std::min(settings.threads, useful));
  }

  ContactConstants pair_constants(std::uint32_t a, std::uint32_t b) const {
    const double reff = r[a] * r[b] / (r[a] + r[b]);
    const double meff = m[a] * m[b] / (m[a] + m[b]);
    return contact_constants(materials.pair(mat[a], mat[b]), reff, meff);
  }
  ContactConstants wall_constants(std::uint32_t a, int wall) const {
    return contact_constants(materials.pair(mat[a], walls[wall].material), r[a], m[a]);
  }

  // A sleeper in a pair with an awake grain is marked for the wake test; so are both sleepers of
  // a frozen pair recomputed after a rebuild (its force, last computed while one of them still
  // moved, loses its damping part). Several threads may mark one particle: atomic stores.
  void mark_touched(std::uint32_t a, std::uint32_t b) {
    auto mark = [&](std::uint32_t p) {
      std::atomic_ref<std::uint8_t>(touched[p]).store(1, std::memory_order_relaxed);
    };
    if (!awake[a]) mark(a);
    if (!awake[b]) mark(b);
  }
  void rebuild();
  // The pair list cut into one block per thread (rebuild, and a change of thread count: a
  // resumed run on another count keeps its list, so its rebuilds and bits are the same).
  void cut_blocks();
  void permute(const std::vector<std::uint32_t>& order);
  void pair_forces();
  template <bool Sleep>
  void pair_pass();
  // Sums boundary particles' pairs, adds wall contacts and (kick) the second half kick; returns
  // the first particle with a non-finite state, or n().
  // Contact sums, walls and the closing half kick of every awake particle. With drift_next,
  // also the next step's opening half kick and drift (the same operations in the same order
  // as a separate pass, so the same bits; one pass over the particles fewer).
  // next_h is the next step (its opening kick and drift).
  std::size_t finish_particles(bool kick, bool drift_next = false, double next_h = 0.0);
  void step(bool fuse_next);
  bool drifted_ahead = false;  // the next step's opening kick and drift are done already
  double ahead_vmax2 = 0.0;    // the largest |v|^2 after that drift
  double ahead_vnear2 = 0.0;   // the same over particles with a neighbour pair or wall candidate
  // Per slot: the particle has a neighbour pair or a wall candidate (set by rebuild). Only these
  // can touch anything before the next rebuild, so only their speeds set the adaptive step (a
  // grain in free flight, splashed high above the bed, does not).
  std::vector<std::uint8_t> near;
  void mark_near() {  // (only the adaptive step reads them)
    if (!settings.adaptive_dt) return;
    near.resize(n());
    for (std::size_t p = 0; p < n(); ++p)
      near[p] = inc_start[p + 1] > inc_start[p] || wc_start[p + 1] > wc_start[p];
  }
  void sleep_update();
  void check_energy();
  // Energy came from outside (a velocity, position or stiffness set by the caller): the growth
  // guard starts again from the next check.
  void restart_energy_guard() {
    e_min = std::numeric_limits<double>::infinity();
    e_scale = 0.0;
  }
  Energies compute_energies() const;
  [[noreturn]] void fail_overlap(std::size_t k, bool wall) const;
};

// ---------------------------------------------------------------------------------------------
// Construction

Engine::Engine(MaterialTable materials, std::vector<Wall> walls,
               const std::vector<ParticleSpec>& particles, EngineSettings settings)
    : s_(std::make_unique<State>(std::move(materials), std::move(walls), settings)) {
  State& s = *s_;
  if (particles.empty()) throw std::invalid_argument("Engine: no particles");
  for (std::size_t w = 0; w < s.walls.size(); ++w) {
    Wall& wall = s.walls[w];
    const double len = norm(wall.normal);
    if (!(len > 0.0))
      throw std::invalid_argument("Engine: wall '" + wall.name + "' has a zero normal");
    wall.normal *= 1.0 / len;
    if (wall.material < 0 || wall.material >= s.materials.count())
      throw std::invalid_argument("Engine: wall '" + wall.name + "' names no material");
  }
  const std::size_t n = particles.size();
  s.x.resize(n), s.v.resize(n), s.w.resize(n), s.f.resize(n), s.tq.resize(n);
  s.r.resize(n), s.m.resize(n), s.inv_m.resize(n), s.inv_i.resize(n), s.mat.resize(n);
  s.touched.assign(n, 1);
  s.awake.assign(n, 1), s.can_sleep.resize(n), s.quiet.assign(n, 0), s.id.resize(n),
      s.slot.resize(n);
  s.reach.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const ParticleSpec& p = particles[i];
    if (!(p.radius > 0.0) || !std::isfinite(p.radius))
      throw std::invalid_argument(
          format("Engine: particle %zu has radius %g; expected > 0", i, p.radius));
    if (p.material < 0 || p.material >= s.materials.count())
      throw std::invalid_argument(
          format("Engine: particle %zu names material %d, which does not exist", i, p.material));
    if (!is_finite(p.position) || !is_finite(p.velocity) || !is_finite(p.spin))
      throw std::invalid_argument(
          format("Engine: particle %zu has a non-finite position, velocity or spin", i));
    s.x[i] = p.position, s.v[i] = p.velocity, s.w[i] = p.spin;
    s.r[i] = p.radius;
    s.mat[i] = p.material;
    s.m[i] = s.materials.material(p.material).density * 4.0 / 3.0 * std::numbers::pi * p.radius *
             p.radius * p.radius;
    s.inv_m[i] = 1.0 / s.m[i];
    s.inv_i[i] = 1.0 / (0.4 * s.m[i] * p.radius * p.radius);
    s.can_sleep[i] = p.can_sleep ? 1 : 0;
    s.id[i] = s.slot[i] = static_cast<std::uint32_t>(i);
  }
  s.friction = s.materials.any_friction();

  std::vector<double> sorted(s.r);
  std::sort(sorted.begin(), sorted.end());
  if (s.settings.skin <= 0.0) s.settings.skin = 0.2 * sorted[n / 2];
  if (s.settings.dt <= 0.0) {
    s.settings.dt = automatic_time_step(s.materials, s.walls, particles, s.settings.expected_speed,
                                        s.settings.steps_per_contact);
  }
  if (!(s.settings.dt > 0.0) || !std::isfinite(s.settings.dt))
    throw std::invalid_argument(
        format("Engine: time step %g s; expected a positive number", s.settings.dt));
  s.dt = s.dt_wanted = s.dt_smallest = s.dt_largest = s.settings.dt;
  if (s.settings.adaptive_dt) s.init_adaptive();
  double g = norm(s.settings.gravity);
  if (g == 0.0) g = 1.0;
  double msum = 0.0;
  for (double mi : s.m) msum += mi;
  s.weight_scale = msum * g * sorted[n / 2];
  s.builder.emplace(s.r, s.settings.skin);
  for (std::size_t i = 0; i < n; ++i) s.reach[i] = s.builder->reach(s.r[i]);
  s.rebuild();
  s.pair_forces();
  s.finish_particles(false);
}

Engine::~Engine() = default;
Engine::Engine(const Engine& other) : s_(std::make_unique<State>(*other.s_)) {}
Engine& Engine::operator=(const Engine& other) {
  if (this != &other) s_ = std::make_unique<State>(*other.s_);
  return *this;
}
Engine::Engine(Engine&&) noexcept = default;
Engine& Engine::operator=(Engine&&) noexcept = default;

namespace {

// Smallest and largest radius per material (rmax = 0: the material has no sphere).
struct RadiusExtremes {
  std::vector<double> rmin, rmax;
};
// Over n spheres, the i-th of radius radius(i) and material material(i).
RadiusExtremes radius_extremes(int materials, std::size_t n, auto radius, auto material) {
  RadiusExtremes x{std::vector<double>(materials, std::numeric_limits<double>::infinity()),
                   std::vector<double>(materials, 0.0)};
  for (std::size_t i = 0; i < n; ++i) {
    const int m = material(i);
    x.rmin[m] = std::min(x.rmin[m], radius(i));
    x.rmax[m] = std::max(x.rmax[m], radius(i));
  }
  return x;
}
RadiusExtremes radius_extremes(int materials, const std::vector<ParticleSpec>& particles) {
  return radius_extremes(
      materials, particles.size(), [&](std::size_t i) { return particles[i].radius; },
      [&](std::size_t i) { return particles[i].material; });
}

// The extremes over every pair of sphere sizes (both extremes of each material) and every
// sphere–wall pair: the shortest Hertz contact at `speed`, and the largest coefficient c of
// v_ξ² = c ξ^{5/2} (time_step.hpp). The shortest contact is between the smallest spheres.
struct ContactExtremes {
  double contact_time = std::numeric_limits<double>::infinity();
  double overlap_speed = 0.0;
};
ContactExtremes contact_extremes(const MaterialTable& materials, const std::vector<Wall>& walls,
                                 const RadiusExtremes& ext, double speed) {
  const int nm = materials.count();
  auto mass = [&](int a, double rad) {
    return materials.material(a).density * 4.0 / 3.0 * std::numbers::pi * rad * rad * rad;
  };
  ContactExtremes x;
  auto pair = [&](double meff, double reff, double estar) {
    x.contact_time = std::min(x.contact_time, hertz_contact_time(meff, reff, estar, speed));
    x.overlap_speed = std::max(x.overlap_speed, overlap_speed_coefficient(meff, reff, estar));
  };
  for (int a = 0; a < nm; ++a) {
    if (ext.rmax[a] == 0.0) continue;
    for (double ra : {ext.rmin[a], ext.rmax[a]}) {
      for (int b = 0; b < nm; ++b) {
        if (ext.rmax[b] == 0.0) continue;
        for (double rb : {ext.rmin[b], ext.rmax[b]}) {
          const double reff = ra * rb / (ra + rb);
          const double meff = mass(a, ra) * mass(b, rb) / (mass(a, ra) + mass(b, rb));
          pair(meff, reff, materials.pair(a, b).effective_modulus);
        }
      }
      for (const Wall& w : walls)
        pair(mass(a, ra), ra, materials.pair(a, w.material).effective_modulus);
    }
  }
  return x;
}

// The Rayleigh-wave bound, a fraction of T_R of the smallest sphere of each material: rarely
// the tighter one for hard grains at metres per second, but it keeps slow scenes safe.
double rayleigh_bound(const MaterialTable& materials, const RadiusExtremes& ext) {
  double tr = std::numeric_limits<double>::infinity();
  for (int a = 0; a < materials.count(); ++a) {
    if (ext.rmax[a] == 0.0) continue;
    const Material& mat = materials.material(a);
    const double shear = mat.youngs_modulus / (2.0 * (1.0 + mat.poisson_ratio));
    tr = std::min(tr, rayleigh_time(ext.rmin[a], mat.density, shear, mat.poisson_ratio));
  }
  return kRayleighFraction * tr;
}

}  // namespace

double Engine::shortest_contact_time(const MaterialTable& materials, const std::vector<Wall>& walls,
                                     const std::vector<ParticleSpec>& particles, double speed) {
  if (!(speed > 0.0))
    throw std::invalid_argument("shortest_contact_time: expected speed must be > 0");
  return contact_extremes(materials, walls, radius_extremes(materials.count(), particles), speed)
      .contact_time;
}

double Engine::automatic_time_step(const MaterialTable& materials, const std::vector<Wall>& walls,
                                   const std::vector<ParticleSpec>& particles, double speed,
                                   double steps_per_contact) {
  const double tc = shortest_contact_time(materials, walls, particles, speed);
  return std::min(tc / steps_per_contact,
                  rayleigh_bound(materials, radius_extremes(materials.count(), particles)));
}

void Engine::State::init_adaptive() {
  const RadiusExtremes ext = radius_extremes(
      materials.count(), n(), [&](std::size_t p) { return r[p]; },
      [&](std::size_t p) { return mat[p]; });
  const ContactExtremes c = contact_extremes(materials, walls, ext, 1.0);
  contact_time_unit = c.contact_time;
  overlap_speed = c.overlap_speed;
  step_cap = rayleigh_bound(materials, ext);
}

double Engine::State::wanted_step(double vmax2) const {
  const double xi = std::max(xi_max_pairs, xi_max_walls);
  const double v2 = std::max(vmax2, overlap_speed * xi * xi * std::sqrt(xi));
  double h = step_cap;
  if (v2 > 0.0)
    h = std::min(h, contact_time_unit * std::pow(v2, -0.1) / settings.steps_per_contact);
  return std::min(h, kStepGrowth * dt_wanted);
}

// ---------------------------------------------------------------------------------------------
// Neighbour rebuild with history transfer

void Engine::State::permute(const std::vector<std::uint32_t>& order) {
  auto apply = [&](auto& vec) {
    auto copy = vec;
    for (std::size_t k = 0; k < order.size(); ++k) vec[k] = copy[order[k]];
  };
  apply(x), apply(v), apply(w), apply(f), apply(tq);
  apply(r), apply(m), apply(inv_m), apply(inv_i), apply(mat);
  apply(awake), apply(can_sleep), apply(quiet), apply(id), apply(reach), apply(touched);
  for (std::size_t k = 0; k < order.size(); ++k) slot[id[k]] = static_cast<std::uint32_t>(k);
}

void Engine::State::cut_blocks() {
  const std::size_t np = n();
  const std::size_t P = pi.size();
  // Force blocks: one per thread, cut so that each takes about the same time. The cuts are
  // placed in particle slots: with the last interval's times per block (cost spread evenly over
  // its slots) when there are any, else with a contact costing twelve near pairs.
  {
    const int old_blocks = blocks;
    blocks = threads();
    std::vector<double> density(np, 0.0);  // cost per owner slot
    const bool timed =
        old_blocks == blocks && blocks > 1 &&
        slot_begin.size() == static_cast<std::size_t>(blocks) + 1 &&
        std::all_of(block_seconds.begin(), block_seconds.end(), [](double t) { return t > 0.0; });
    if (timed) {
      for (int b = 0; b < blocks; ++b) {
        const std::size_t lo = std::min(slot_begin[b], np), hi = std::min(slot_begin[b + 1], np);
        for (std::size_t p = lo; p < hi; ++p)
          density[p] = block_seconds[b] / static_cast<double>(hi - lo);
      }
    } else {
      for (std::size_t k = 0; k < P; ++k) density[pi[k]] += poverlap[k] > 0.0 ? 12.0 : 1.0;
    }
    slot_begin = cut_by_cost(density, blocks);
    block_begin.assign(static_cast<std::size_t>(blocks) + 1, P);
    for (int c = 0; c < blocks; ++c)
      block_begin[c] = static_cast<std::size_t>(
          std::lower_bound(pi.begin(), pi.end(), static_cast<std::uint32_t>(slot_begin[c])) -
          pi.begin());
    block_seconds.assign(static_cast<std::size_t>(blocks), 0.0);
  }
  owner.assign(np, -2);  // −2: no pair yet
  for (int b = 0; b < blocks; ++b)
    for (std::size_t k = block_begin[b]; k < block_begin[b + 1]; ++k)
      for (std::uint32_t p : {pi[k], pj[k]}) owner[p] = owner[p] == -2 || owner[p] == b ? b : -1;
  block_owned.assign(static_cast<std::size_t>(blocks), {});
  for (std::size_t p = 0; p < np; ++p) {
    if (owner[p] == -2)
      owner[p] = static_cast<int>(p * blocks / np);  // isolated: any block zeroes it
    if (owner[p] >= 0) block_owned[owner[p]].push_back(static_cast<std::uint32_t>(p));
  }

  finish_begin.clear();  // the finishing ranges follow the owners
}

void Engine::State::rebuild() {
  const auto t0 = Clock::now();
  records_stale = true;
  const std::size_t np = n();
  // 1. Remember the live contacts by particle id (slots change with the sort).
  struct Kept {
    std::uint32_t a, b;  // ids
    History h;
  };
  std::vector<Kept> kept;
  kept.reserve(pi.size() / 2 + 1);
  for (std::size_t k = 0; k < pi.size(); ++k)
    if (poverlap[k] > 0.0 || norm2(pshear[k]) > 0.0)
      kept.push_back({id[pi[k]], id[pj[k]], {0, pshear[k], pnormal[k], poverlap[k]}});
  struct KeptWall {
    std::uint32_t a;
    std::uint32_t wall;
    Vec3 shear, force;
    double overlap;
  };
  std::vector<KeptWall> kept_walls;
  for (std::size_t p = 0; p + 1 < wc_start.size(); ++p)
    for (std::uint32_t k = wc_start[p]; k < wc_start[p + 1]; ++k)
      if (wc_overlap[k] > 0.0 || norm2(wc_shear[k]) > 0.0)
        kept_walls.push_back({id[p], wc_wall[k], wc_shear[k], wc_force[k], wc_overlap[k]});

  // 2. Spatial sort every few rebuilds.
  if (settings.sort_every > 0 && rebuilds % settings.sort_every == 0)
    permute(builder->spatial_order(x));

  // 3. Bucket the remembered contacts by their new owner, oriented owner → partner.
  std::vector<std::uint32_t> kept_start(np + 1, 0);
  std::vector<History> kept_h(kept.size());
  {
    std::vector<std::uint32_t> owner(kept.size());
    for (std::size_t k = 0; k < kept.size(); ++k) {
      const std::uint32_t sa = slot[kept[k].a], sb = slot[kept[k].b];
      owner[k] = NeighborBuilder::owns(reach[sa], sa, reach[sb], sb) ? sa : sb;
      ++kept_start[owner[k] + 1];
    }
    for (std::size_t p = 0; p < np; ++p) kept_start[p + 1] += kept_start[p];
    std::vector<std::uint32_t> fill(kept_start.begin(), kept_start.end() - 1);
    for (std::size_t k = 0; k < kept.size(); ++k) {
      const std::uint32_t sa = slot[kept[k].a], sb = slot[kept[k].b];
      History h = kept[k].h;
      if (owner[k] == sa) {
        h.partner = sb;
      } else {  // seen from b the spring flips
        h.partner = sa;
        h.shear = -h.shear;
      }
      kept_h[fill[owner[k]]++] = h;
    }
  }

  // 4. The new list; each pair picks up its history (a short scan of its owner's bucket).
  builder->build(x, r, threads(), pi, pj);
  const std::size_t P = pi.size();
  pc.resize(P), pshear.assign(P, {}), pforce.assign(P, {}), pcross.assign(P, {}),
      poverlap.assign(P, 0.0);
  pnormal.assign(P, 0.0);
#pragma omp parallel for num_threads(threads()) schedule(static)
  for (std::size_t k = 0; k < P; ++k) {
    const std::uint32_t a = pi[k], b = pj[k];
    pc[k] = pair_constants(a, b);
    for (std::uint32_t q = kept_start[a]; q < kept_start[a + 1]; ++q)
      if (kept_h[q].partner == b) {
        pshear[k] = kept_h[q].shear, pnormal[k] = kept_h[q].normal, poverlap[k] = kept_h[q].overlap;
        break;
      }
  }

  // 5. Incidence lists: each particle's pairs in list order.
  inc_start.assign(np + 1, 0);
  for (std::size_t k = 0; k < P; ++k) ++inc_start[pi[k] + 1], ++inc_start[pj[k] + 1];
  for (std::size_t p = 0; p < np; ++p) inc_start[p + 1] += inc_start[p];
  inc.resize(2 * P);
  {
    std::vector<std::uint32_t> fill(inc_start.begin(), inc_start.end() - 1);
    for (std::size_t k = 0; k < P; ++k) {
      inc[fill[pi[k]]++] = static_cast<std::uint32_t>(k);
      inc[fill[pj[k]]++] = static_cast<std::uint32_t>(k) | kSideJ;
    }
  }

  cut_blocks();  // 6.

  // 7. Wall candidates: only particles within reach of a wall pay for wall checks.
  std::vector<std::uint32_t> kw_start(np + 1, 0);
  for (const KeptWall& k : kept_walls) ++kw_start[slot[k.a] + 1];
  for (std::size_t p = 0; p < np; ++p) kw_start[p + 1] += kw_start[p];
  std::vector<const KeptWall*> kw(kept_walls.size());
  {
    std::vector<std::uint32_t> fill(kw_start.begin(), kw_start.end() - 1);
    for (const KeptWall& k : kept_walls) kw[fill[slot[k.a]]++] = &k;
  }
  wc_start.assign(np + 1, 0);
  wc_wall.clear(), wc_c.clear(), wc_shear.clear(), wc_force.clear(), wc_overlap.clear();
  for (std::size_t p = 0; p < np; ++p) {
    for (std::size_t wi = 0; wi < walls.size(); ++wi) {
      const double gap = dot(x[p] - walls[wi].point, walls[wi].normal) - r[p];
      if (gap >= settings.skin) continue;
      wc_wall.push_back(static_cast<std::uint32_t>(wi));
      wc_c.push_back(wall_constants(static_cast<std::uint32_t>(p), static_cast<int>(wi)));
      Vec3 shear, force;
      double overlap = 0.0;
      for (std::uint32_t q = kw_start[p]; q < kw_start[p + 1]; ++q)
        if (kw[q]->wall == wi) shear = kw[q]->shear, force = kw[q]->force, overlap = kw[q]->overlap;
      wc_shear.push_back(shear), wc_force.push_back(force), wc_overlap.push_back(overlap);
    }
    wc_start[p + 1] = static_cast<std::uint32_t>(wc_wall.size());
  }
  finish_begin.clear();  // recut by the next finishing pass
  mark_near();
  travel = 0.0;
  chunks_dirty = true;
  ++rebuilds;
  times.neighbor += seconds_since(t0);
}

// ---------------------------------------------------------------------------------------------
// Forces

void Engine::State::fail_overlap(std::size_t k, bool wall) const {
  // Suggest the step that resolves this contact at its current normal speed.
  std::uint32_t a = 0;
  double ratio = 0.0, vn = 0.0, reff = 0.0, meff = 0.0, estar = 0.0;
  std::string with;
  if (!wall) {
    a = pi[k];
    const std::uint32_t b = pj[k];
    ratio = poverlap[k] / std::min(r[a], r[b]);
    const Vec3 nrm = (x[a] - x[b]) * (1.0 / norm(x[a] - x[b]));
    vn = std::abs(dot(v[a] - v[b], nrm));
    reff = r[a] * r[b] / (r[a] + r[b]);
    meff = m[a] * m[b] / (m[a] + m[b]);
    estar = materials.pair(mat[a], mat[b]).effective_modulus;
    with = format("particle %u", id[b]);
  } else {
    for (std::size_t p = 0; p + 1 < wc_start.size(); ++p)
      if (k >= wc_start[p] && k < wc_start[p + 1]) a = static_cast<std::uint32_t>(p);
    ratio = wc_overlap[k] / r[a];
    vn = std::abs(dot(v[a], walls[wc_wall[k]].normal));
    reff = r[a], meff = m[a];
    estar = materials.pair(mat[a], walls[wc_wall[k]].material).effective_modulus;
    with = "wall '" + walls[wc_wall[k]].name + "'";
  }
  const double speed = std::max(vn, 1e-3);
  const double suggested =
      std::min(0.5 * dt, hertz_contact_time(meff, reff, estar, speed) / settings.steps_per_contact);
  // Which cause: a step that lets a contact overshoot (it closes by a large part of the excess in
  // one step), or a load beyond Hertz's small-overlap range that no step size cures (a grain
  // pinched between the projectile and a wall closes slowly, by a tiny fraction per step).
  // A well-resolved collision closes by ~10% of its peak overlap per step; a pinch builds its
  // overlap over many steps, and beyond what a binary collision at this speed would reach.
  const double per_step = vn * dt / r[a];
  const double binary = hertz_max_overlap(meff, reff, estar, speed) / r[a];
  const bool overshoot = per_step > 0.02 * ratio || binary >= settings.guard.max_overlap;
  const std::string cause =
      overshoot ? format("the time step %.3g s is too large, try dt <= %.3g s", dt, suggested)
                : format(
                      "it closes by only %.2g%% of the radius per step, so the time step "
                      "(%.3g s) is not the cause: the contact is loaded beyond the small "
                      "overlaps Hertz's law assumes (a grain pinched between the projectile "
                      "and a wall?); lower the impact speed, or raise run.max_overlap if the "
                      "strain is acceptable",
                      100.0 * per_step, dt);
  throw NumericalFailure(format("numerical failure at t = %.6g s (step %ld): particle %u overlaps "
                                "%s by %.3g%% of its radius (guard: %.3g%%) at a normal speed of "
                                "%.3g m/s; %s",
                                time, steps, id[a], with.c_str(), 100.0 * ratio,
                                100.0 * settings.guard.max_overlap, vn, cause.c_str()),
                         suggested);
}

void Engine::State::pair_forces() {
  if (settings.sleep.enabled)
    pair_pass<true>();
  else
    pair_pass<false>();
}

// Sleep: sleeping is on, so some grains may be asleep (frozen pairs, wake marks, every pair's
// record kept). Off, every grain is awake and the pass reads no sleep state at all. The loops
// work on raw pointers held in locals: the one-byte stores of the wake marks may alias anything,
// which otherwise makes the compiler reload every array's address for every pair.
template <bool Sleep>
void Engine::State::pair_pass() {
  const auto t0 = Clock::now();
  const std::size_t P = pi.size();
  const bool fr = friction;
  const bool lammps_cap = settings.damping_in_spring;
  const double h = dt;
  const double limit = settings.guard.max_overlap;
  const bool stale = records_stale;
  records_stale = false;
  const bool skip_frozen = Sleep && !stale;
  if (Sleep && chunks_dirty) count_chunks();
  if (batches.size() < static_cast<std::size_t>(blocks))
    batches.resize(static_cast<std::size_t>(blocks));
  std::size_t worst = P;  // first pair (lowest index) over the overlap guard
  double xi_max = 0.0;
  const std::uint32_t* const PI = pi.data();
  const std::uint32_t* const PJ = pj.data();
  const Vec3* const X = x.data();
  const Vec3* const V = v.data();
  const Vec3* const W = w.data();
  const double* const R = r.data();
  const std::uint8_t* const AWAKE = awake.data();
  const int* const OWNER = owner.data();
  const ContactConstants* const PC = pc.data();
  Vec3* const SHEAR = pshear.data();
  double* const OVERLAP = poverlap.data();
  double* const NORMAL = pnormal.data();
  Vec3* const FORCE = pforce.data();
  Vec3* const CROSS = pcross.data();
  Vec3* const F = f.data();
  Vec3* const TQ = tq.data();
#pragma omp parallel num_threads(blocks) reduction(max : xi_max)
  {
    std::size_t my_worst = P;
#pragma omp for schedule(static, 1) nowait
    for (int blk = 0; blk < blocks; ++blk) {
      const auto tb = Clock::now();
      // Sleeping particles keep the force they fell asleep with (their first half kick on
      // waking), untouched here, so it cannot depend on where the blocks are cut.
      for (std::uint32_t p : block_owned[blk])
        if (!Sleep || AWAKE[p]) F[p] = {}, TQ[p] = {};
      // Two passes over chunks of the block's pairs: the first finds the touching ones without
      // a branch on the outcome (whether a neighbour pair touches is a coin toss the branch
      // predictor loses, and each miss stalls the long dependent chain of a contact), the
      // second computes their forces in list order, so the sums and their bits are unchanged.
      std::uint32_t touching[kPairChunk];
      Vec3 separation[kPairChunk];  // x[a] − x[b] of the touching pairs, kept from the first sweep
      double separation2[kPairChunk];
      ContactBatch& batch = batches[static_cast<std::size_t>(omp_get_thread_num())];
      // Chunks follow the global chunk grid, so that a whole frozen chunk can be skipped.
      for (std::size_t k0 = block_begin[blk], k1 = k0; k0 < block_begin[blk + 1]; k0 = k1) {
        k1 = std::min((k0 / kPairChunk + 1) * kPairChunk, block_begin[blk + 1]);
        if (skip_frozen && chunk_awake[k0 / kPairChunk] == 0) continue;
        std::size_t nt = 0;
        for (std::size_t k = k0; k < k1; ++k) {
          const std::uint32_t a = PI[k], b = PJ[k];
          // Bitwise, not short-circuit, so that the only branch is the rarely taken reset.
          const bool live = !Sleep || (stale | (AWAKE[a] | AWAKE[b]));  // both asleep: frozen
          const double sum = R[a] + R[b];
          const Vec3 d = X[a] - X[b];
          const double dist2 = norm2(d);
          const bool close = dist2 < sum * sum;
          const bool touch = live & close;
          touching[nt] = static_cast<std::uint32_t>(k);
          separation[nt] = d, separation2[nt] = dist2;
          nt += touch;
          // Just separated: forget the contact. One branch, rarely taken: a live, apart pair
          // that still holds a record. Written on the overlap's bits (sign dropped), because
          // with `&` of the comparisons the compiler splits it into a branch per term, the first
          // of them (has a record: touching) a coin toss.
          const std::uint64_t apart = std::uint64_t{0} - static_cast<std::uint64_t>(live & !close);
          if (((std::bit_cast<std::uint64_t>(OVERLAP[k]) << 1) & apart) != 0) {
            OVERLAP[k] = 0.0, NORMAL[k] = 0.0, SHEAR[k] = {};
            if constexpr (Sleep) mark_touched(a, b);
          }
        }
        // The touching pairs in batches: staged, computed together (contact_batch.hpp, the
        // same bits as the scalar law), then summed one by one in list order as before.
        for (std::size_t t0 = 0; t0 < nt; t0 += kContactBatch) {
          const std::size_t nb = std::min(kContactBatch, nt - t0);
          for (std::size_t i = 0; i < nb; ++i) {
            const std::size_t k = touching[t0 + i];
            const std::uint32_t a = PI[k], b = PJ[k];
            const Vec3& d = separation[t0 + i];
            batch.dx[i] = d.x, batch.dy[i] = d.y, batch.dz[i] = d.z;
            batch.d2[i] = separation2[t0 + i];
            batch.ra[i] = R[a], batch.rb[i] = R[b];
            const Vec3 dv = V[a] - V[b];
            batch.dvx[i] = dv.x, batch.dvy[i] = dv.y, batch.dvz[i] = dv.z;
            batch.wax[i] = W[a].x, batch.way[i] = W[a].y, batch.waz[i] = W[a].z;
            batch.wbx[i] = W[b].x, batch.wby[i] = W[b].y, batch.wbz[i] = W[b].z;
            const ContactConstants& c = PC[k];
            batch.kn[i] = c.kn, batch.eta[i] = c.eta, batch.kt[i] = c.kt, batch.mu[i] = c.mu;
            batch.sx[i] = SHEAR[k].x, batch.sy[i] = SHEAR[k].y, batch.sz[i] = SHEAR[k].z;
          }
          hertz_mindlin_batch(batch, nb, h, fr, lammps_cap);
          for (std::size_t i = 0; i < nb; ++i) {
            const std::size_t k = touching[t0 + i];
            const std::uint32_t a = PI[k], b = PJ[k];
            const double xi = batch.xi[i];
            const double half = 0.5 * xi;
            const Vec3 force{batch.fx[i], batch.fy[i], batch.fz[i]};
            const Vec3 n_cross_ft{batch.cx[i], batch.cy[i], batch.cz[i]};
            if (fr) SHEAR[k] = {batch.sx[i], batch.sy[i], batch.sz[i]};
            OVERLAP[k] = xi, NORMAL[k] = batch.normal[i];
            const bool own_a = OWNER[a] == blk && (!Sleep || AWAKE[a]);
            const bool own_b = OWNER[b] == blk && (!Sleep || AWAKE[b]);
            if (own_a) F[a] += force, TQ[a] -= n_cross_ft * (R[a] - half);
            if (own_b) F[b] -= force, TQ[b] -= n_cross_ft * (R[b] - half);
            if (Sleep || !(own_a && own_b)) FORCE[k] = force, CROSS[k] = n_cross_ft;
            if constexpr (Sleep) mark_touched(a, b);
            xi_max = std::max(xi_max, xi);
            if (xi > limit * std::min(R[a], R[b]) && k < my_worst) my_worst = k;
          }
        }
      }
      block_seconds[blk] += seconds_since(tb);
    }
#pragma omp critical
    worst = std::min(worst, my_worst);
  }
  times.contacts += seconds_since(t0);
  xi_max_pairs = xi_max;
  if (worst < P) fail_overlap(worst, false);
}

std::size_t Engine::State::finish_particles(bool kick, bool drift_next, double next_h) {
  const auto t0 = Clock::now();
  const std::size_t np = n();
  const bool fr = friction;
  const bool lammps_cap = settings.damping_in_spring;
  const double h = dt;
  const double half_dt = 0.5 * dt;
  const double gamma = settings.viscous_damping;
  const Vec3 g = settings.gravity;
  const double limit = settings.guard.max_overlap;
  std::size_t worst = wc_wall.size();
  std::size_t bad = np;
  const double next_half = 0.5 * next_h;
  const bool adaptive = settings.adaptive_dt;
  double vmax2 = 0.0, vnear2 = 0.0;
  double xi_max = 0.0;
  // Cut after every rebuild (which clears them), a load, or a change of thread count.
  if (finish_begin.size() != static_cast<std::size_t>(std::max(1, threads())) + 1)
    cut_finish_ranges();
#pragma omp parallel num_threads(threads()) reduction(max : vmax2, vnear2, xi_max)
  {
    std::size_t my_worst = wc_wall.size();
    std::size_t my_bad = np;
    auto finish = [&](std::size_t p) {
      if (!awake[p]) return;
      Vec3 fs = f[p], ts = tq[p];
      if (owner[p] < 0) fs = {}, ts = {};
      for (std::uint32_t q = owner[p] < 0 ? inc_start[p] : inc_start[p + 1]; q < inc_start[p + 1];
           ++q) {
        const std::uint32_t e = inc[q];
        const std::uint32_t k = e & ~kSideJ;
        if (poverlap[k] <= 0.0) continue;
        if (e & kSideJ)
          fs -= pforce[k];
        else
          fs += pforce[k];
        ts -= pcross[k] * (r[p] - 0.5 * poverlap[k]);
      }
      for (std::uint32_t k = wc_start[p]; k < wc_start[p + 1]; ++k) {
        const Wall& wall = walls[wc_wall[k]];
        const double xi = r[p] - dot(x[p] - wall.point, wall.normal);
        if (xi <= 0.0) {
          wc_overlap[k] = 0.0, wc_shear[k] = {}, wc_force[k] = {};
          continue;
        }
        const double arm = r[p] - 0.5 * xi;
        const Vec3 vrel = v[p] - cross(w[p], wall.normal) * arm;
        const ContactForce c =
            hertz_mindlin(wc_c[k], wall.normal, xi, vrel, h, fr, wc_shear[k], lammps_cap);
        wc_force[k] = c.force, wc_overlap[k] = xi;
        fs += c.force;
        ts -= c.n_cross_ft * arm;
        xi_max = std::max(xi_max, xi);
        if (xi > limit * r[p] && k < my_worst) my_worst = k;
      }
      if (gamma > 0.0) {
        fs -= v[p] * (gamma * m[p]);
        ts -= w[p] * (gamma / inv_i[p]);
      }
      f[p] = fs, tq[p] = ts;
      if (kick) {
        v[p] += (fs * inv_m[p] + g) * half_dt;
        w[p] += ts * (inv_i[p] * half_dt);
        if (drift_next) {
          v[p] += (fs * inv_m[p] + g) * next_half;
          w[p] += ts * (inv_i[p] * next_half);
          x[p] += v[p] * next_h;
          const double v2 = norm2(v[p]);
          vmax2 = std::max(vmax2, v2);
          if (adaptive && near[p]) vnear2 = std::max(vnear2, v2);
        }
        if (!(is_finite(v[p]) && is_finite(w[p]) && is_finite(x[p])) && p < my_bad) my_bad = p;
      }
    };
    // Each thread finishes one range of slots (finish_begin), owned and boundary particles alike.
    const int parts = static_cast<int>(finish_begin.size()) - 1;
#pragma omp for schedule(static, 1) nowait
    for (int part = 0; part < parts; ++part)
      for (std::size_t p = finish_begin[part]; p < finish_begin[part + 1]; ++p) finish(p);
#pragma omp critical
    {
      worst = std::min(worst, my_worst);
      bad = std::min(bad, my_bad);
    }
  }
  times.walls += seconds_since(t0);
  drifted_ahead = drift_next;
  ahead_vmax2 = vmax2;
  ahead_vnear2 = vnear2;
  xi_max_walls = xi_max;
  if (worst < wc_wall.size()) fail_overlap(worst, true);
  return bad;
}

// ---------------------------------------------------------------------------------------------
// Sleeping

void Engine::State::sleep_update() {
  const auto t0 = Clock::now();
  const std::size_t np = n();
  const SleepSettings& ss = settings.sleep;
  double g = norm(settings.gravity);
  if (g == 0.0) g = 1.0;
  // Quiet flags from this step's velocities and forces.
  std::vector<std::uint8_t>& active = sleep_active;
  active.resize(np);
#pragma omp parallel for num_threads(threads()) schedule(static)
  for (std::size_t p = 0; p < np; ++p) {
    if (!awake[p]) {
      active[p] = 0;
      continue;
    }
    const double v2 = ss.speed * ss.speed;
    const Vec3 net = f[p] + settings.gravity * m[p];
    const double fl = ss.force_ratio * m[p] * g;
    const bool q =
        can_sleep[p] && norm2(v[p]) < v2 && norm2(w[p]) * r[p] * r[p] < v2 && norm2(net) < fl * fl;
    quiet[p] = q ? quiet[p] + 1 : 0;
    active[p] = q ? 0 : 1;
  }
  // Decisions read `active` and the contact records and write only the particle's own state.
  // A sleeper wakes when it touches an active particle, or when the forces its contacts now
  // carry (recomputed every step where the partner is awake) no longer balance its weight: a
  // load passed on through slow neighbours, which are not active themselves, still wakes it.
#pragma omp parallel for num_threads(threads()) schedule(static)
  for (std::size_t p = 0; p < np; ++p) {
    const bool sleeping = !awake[p];
    if (!sleeping && quiet[p] < ss.quiet_steps) continue;
    if (sleeping && !touched[p]) continue;  // frozen contacts: the same answer as last time
    touched[p] = 0;
    bool touches_active = false;
    const bool weigh = sleeping && ss.wake_on_force;  // only a sleeper's balance is tested
    Vec3 net = settings.gravity * m[p];
    for (std::uint32_t q = inc_start[p]; q < inc_start[p + 1] && !touches_active; ++q) {
      const std::uint32_t k = inc[q] & ~kSideJ;
      if (poverlap[k] <= 0.0) continue;
      const std::uint32_t other = (inc[q] & kSideJ) ? pi[k] : pj[k];
      touches_active = active[other] != 0;
      if (weigh) net += (inc[q] & kSideJ) ? -pforce[k] : pforce[k];
    }
    if (weigh && !touches_active) {
      for (std::uint32_t k = wc_start[p]; k < wc_start[p + 1]; ++k)
        if (wc_overlap[k] > 0.0) net += wc_force[k];
      const double fl = ss.force_ratio * m[p] * g;
      touches_active = norm2(net) >= fl * fl;
    }
    if (sleeping && touches_active) {
      awake[p] = 1;
      quiet[p] = 0;
      count_change(static_cast<std::uint32_t>(p), +1);
    } else if (!sleeping && !touches_active) {
      awake[p] = 0;
      count_change(static_cast<std::uint32_t>(p), -1);
      v[p] = {}, w[p] = {};
    }
  }
  times.sleeping += seconds_since(t0);
}

// ---------------------------------------------------------------------------------------------
// Stepping

void Engine::State::step(bool fuse_next) {
  const std::size_t np = n();
  const double h = dt;
  const double half = 0.5 * h;
  const Vec3 g = settings.gravity;
  const int nt = threads();

  // Sleeping decides between the closing kick of one step and the opening kick of the next,
  // and the energy check reads the velocities at the end of a step: neither lets the two fuse.
  const bool checks_energy =
      settings.guard.energy_every > 0 && (steps + 1) % settings.guard.energy_every == 0;
  fuse_next = fuse_next && !settings.sleep.enabled && !checks_energy;
  if (settings.sleep.enabled) sleep_update();

  const bool adaptive = settings.adaptive_dt;
  double vmax2 = ahead_vmax2, vnear2 = ahead_vnear2;
  if (!drifted_ahead) {
    const auto t0 = Clock::now();
    vmax2 = 0.0, vnear2 = 0.0;
#pragma omp parallel for num_threads(nt) schedule(static, 1) reduction(max : vmax2, vnear2)
    for (int blk = 0; blk < blocks; ++blk)
      for (std::size_t p = slot_begin[blk]; p < slot_begin[blk + 1]; ++p) {
        if (!awake[p]) continue;
        v[p] += (f[p] * inv_m[p] + g) * half;
        w[p] += tq[p] * (inv_i[p] * half);
        x[p] += v[p] * h;
        const double v2 = norm2(v[p]);
        vmax2 = std::max(vmax2, v2);
        if (adaptive && near[p]) vnear2 = std::max(vnear2, v2);
      }
    times.integration += seconds_since(t0);
  }
  drifted_ahead = false;
  time += h;
  ++steps;
  dt_smallest = std::min(dt_smallest, h), dt_largest = std::max(dt_largest, h);
  // No particle has moved further than `travel` since the list was built: rebuild at half the
  // skin (a bound, so no per-particle displacement needs storing or checking).
  travel += std::sqrt(vmax2) * h;
  if (travel > 0.5 * settings.skin || force_rebuild) {
    force_rebuild = false;
    rebuild();
    if (settings.adaptive_dt) {  // grains just listed count at once
      vnear2 = 0.0;
      for (std::size_t p = 0; p < np; ++p)
        if (near[p] && awake[p]) vnear2 = std::max(vnear2, norm2(v[p]));
    }
  }

  if (blocks != threads()) cut_blocks();
  pair_forces();
  double next_h = h;
  if (settings.adaptive_dt) {
    dt_wanted = wanted_step(vnear2);
    next_h = split(dt_wanted);
    fuse_next = fuse_next && !at_target();  // the next interval cuts its own steps
  }
  const std::size_t bad = finish_particles(true, fuse_next, next_h);
  dt = next_h;
  if (bad < np)
    throw NumericalFailure(
        format("numerical failure at t = %.6g s (step %ld): particle %u has a non-finite "
               "position or velocity; try a time step below %.3g s",
               time, steps, id[bad], 0.1 * h),
        0.1 * h);
  if (checks_energy) check_energy();
}

void Engine::step() {
  s_->step(false);
}

void Engine::run(long steps) {
  for (long k = 0; k < steps; ++k) s_->step(k + 1 < steps);
}

void Engine::advance_to(double t) {
  State& s = *s_;
  if (!(t > s.time)) return;
  if (!s.settings.adaptive_dt) {
    run(std::max(1L, std::lround((t - s.time) / s.dt)));
    s.time = t;
    return;
  }
  s.target_time = t;
  s.dt = s.split(s.dt_wanted);  // (no step is ahead: run and advance_to end unfused)
  try {
    while (!s.at_target()) s.step(true);
  } catch (...) {
    s.target_time = std::numeric_limits<double>::infinity();
    throw;
  }
  s.target_time = std::numeric_limits<double>::infinity();
  s.time = t;
  s.dt = s.dt_wanted;
}

Energies Engine::State::compute_energies() const {
  Energies e;
  for (std::size_t p = 0; p < n(); ++p) {
    e.translational += 0.5 * m[p] * norm2(v[p]);
    e.rotational += 0.5 / inv_i[p] * norm2(w[p]);
    e.gravitational -= m[p] * dot(settings.gravity, x[p]);
  }
  for (std::size_t k = 0; k < pi.size(); ++k)
    if (poverlap[k] > 0.0) e.elastic += contact_energy(pc[k], poverlap[k], pshear[k]);
  for (std::size_t k = 0; k < wc_wall.size(); ++k)
    if (wc_overlap[k] > 0.0) e.elastic += contact_energy(wc_c[k], wc_overlap[k], wc_shear[k]);
  return e;
}

void Engine::State::check_energy() {
  // Gravity is in the potential and walls do not move, so nothing feeds energy in: the total
  // may only fall (damping, friction, sleeping), up to the integrator's bounded error.
  const Energies e = compute_energies();
  const double total = e.total();
  e_scale = std::max(e_scale, e.translational + e.rotational + e.elastic);
  e_min = std::min(e_min, total);
  const double allowed = settings.guard.energy_growth * (e_scale + weight_scale);
  if (!(total - e_min <= allowed)) {
    std::size_t fastest = 0;
    for (std::size_t p = 1; p < n(); ++p)
      if (norm2(v[p]) > norm2(v[fastest])) fastest = p;
    throw NumericalFailure(
        format("numerical failure at t = %.6g s (step %ld): the total energy grew by %.3g J with "
               "no source "
               "(allowed %.3g J); fastest: particle %u at %.3g m/s; try a time step below %.3g s",
               time, steps, total - e_min, allowed, id[fastest], norm(v[fastest]), 0.5 * dt),
        0.5 * dt);
  }
}

// ---------------------------------------------------------------------------------------------
// Checkpoints

namespace {

constexpr std::uint64_t kCheckpointMagic = 0x4749444543484b33ull;  // "GIDECHK3"

}  // namespace

void Engine::save(std::ostream& out) const {
  const State& s = *s_;
  BinaryWriter w(out);
  w.pod(kCheckpointMagic);
  const auto& mats = s.materials.materials();
  w.pod(static_cast<std::uint64_t>(mats.size()));
  for (const Material& m : mats) {
    w.str(m.name);
    w.pod(m.density), w.pod(m.youngs_modulus), w.pod(m.poisson_ratio), w.pod(m.friction),
        w.pod(m.restitution);
  }
  for (int a = 0; a < s.materials.count(); ++a)
    for (int b = a; b < s.materials.count(); ++b)
      w.pod(s.materials.pair(a, b).friction), w.pod(s.materials.pair(a, b).restitution);
  w.pod(static_cast<std::uint64_t>(s.walls.size()));
  for (const Wall& wall : s.walls)
    w.str(wall.name), w.pod(wall.point), w.pod(wall.normal), w.pod(wall.material);
  w.pod(s.settings);
  w.pod(s.dt), w.pod(s.time), w.pod(s.steps), w.pod(s.rebuilds), w.pod(s.friction), w.pod(s.times),
      w.pod(s.travel);
  w.vec(s.x), w.vec(s.v), w.vec(s.w), w.vec(s.f), w.vec(s.tq);
  w.vec(s.r), w.vec(s.m), w.vec(s.inv_m), w.vec(s.inv_i), w.vec(s.mat);
  w.vec(s.awake), w.vec(s.can_sleep), w.vec(s.quiet), w.vec(s.id), w.vec(s.slot), w.vec(s.reach);
  w.vec(s.pi), w.vec(s.pj), w.vec(s.pc), w.vec(s.pshear), w.vec(s.poverlap), w.vec(s.pnormal);
  w.vec(s.pforce), w.vec(s.pcross), w.vec(s.inc_start), w.vec(s.inc);
  w.pod(s.blocks), w.vec(s.block_seconds), w.vec(s.block_begin), w.vec(s.slot_begin),
      w.vec(std::vector<std::uint32_t>{}), w.vec(s.owner);  // (once the boundary list: empty)
  w.pod(static_cast<std::uint64_t>(s.block_owned.size()));
  for (const auto& b : s.block_owned) w.vec(b);
  w.vec(s.wc_start), w.vec(s.wc_wall), w.vec(s.wc_c), w.vec(s.wc_shear), w.vec(s.wc_force),
      w.vec(s.wc_overlap);
  w.pod(s.force_rebuild), w.pod(s.records_stale), w.pod(s.e_min), w.pod(s.e_scale),
      w.pod(s.weight_scale);
  w.pod(s.dt_wanted), w.pod(s.dt_smallest), w.pod(s.dt_largest), w.pod(s.xi_max_pairs),
      w.pod(s.xi_max_walls);
  w.pod(kCheckpointMagic);
  if (!out) throw std::runtime_error("checkpoint: write failed");
}

Engine Engine::load(std::istream& in) {
  BinaryReader r(in);
  if (r.pod<std::uint64_t>() != kCheckpointMagic)
    throw std::runtime_error("checkpoint: not an engine checkpoint");
  std::vector<Material> mats(static_cast<std::size_t>(r.pod<std::uint64_t>()));
  for (Material& m : mats) {
    m.name = r.str();
    m.density = r.pod<double>(), m.youngs_modulus = r.pod<double>(),
    m.poisson_ratio = r.pod<double>();
    m.friction = r.pod<double>(), m.restitution = r.pod<double>();
  }
  MaterialTable table(mats);
  for (int a = 0; a < table.count(); ++a)
    for (int b = a; b < table.count(); ++b) {
      const double mu = r.pod<double>(), e = r.pod<double>();
      table.set_pair(a, b, mu, e);
    }
  std::vector<Wall> walls(static_cast<std::size_t>(r.pod<std::uint64_t>()));
  for (Wall& wall : walls)
    wall.name = r.str(), wall.point = r.pod<Vec3>(), wall.normal = r.pod<Vec3>(),
    wall.material = r.pod<int>();
  const EngineSettings settings = r.pod<EngineSettings>();
  Engine e;
  e.s_ = std::make_unique<State>(std::move(table), std::move(walls), settings);
  State& s = *e.s_;
  s.dt = r.pod<double>(), s.time = r.pod<double>(), s.steps = r.pod<long>(),
  s.rebuilds = r.pod<long>();
  s.friction = r.pod<bool>(), s.times = r.pod<PhaseTimes>(), s.travel = r.pod<double>();
  r.vec(s.x), r.vec(s.v), r.vec(s.w), r.vec(s.f), r.vec(s.tq);
  r.vec(s.r), r.vec(s.m), r.vec(s.inv_m), r.vec(s.inv_i), r.vec(s.mat);
  r.vec(s.awake), r.vec(s.can_sleep), r.vec(s.quiet), r.vec(s.id), r.vec(s.slot), r.vec(s.reach);
  s.touched.assign(s.awake.size(), 1);  // test every sleeper once: no state needs saving
  s.chunks_dirty = true;
  r.vec(s.pi), r.vec(s.pj), r.vec(s.pc), r.vec(s.pshear), r.vec(s.poverlap), r.vec(s.pnormal);
  r.vec(s.pforce), r.vec(s.pcross), r.vec(s.inc_start), r.vec(s.inc);
  s.blocks = r.pod<int>();
  std::vector<std::uint32_t> unused;  // the boundary list of older checkpoints
  r.vec(s.block_seconds), r.vec(s.block_begin), r.vec(s.slot_begin), r.vec(unused), r.vec(s.owner);
  s.block_owned.resize(static_cast<std::size_t>(r.pod<std::uint64_t>()));
  for (auto& b : s.block_owned) r.vec(b);
  r.vec(s.wc_start), r.vec(s.wc_wall), r.vec(s.wc_c), r.vec(s.wc_shear), r.vec(s.wc_force),
      r.vec(s.wc_overlap);
  s.force_rebuild = r.pod<bool>(), s.records_stale = r.pod<bool>(), s.e_min = r.pod<double>(),
  s.e_scale = r.pod<double>(), s.weight_scale = r.pod<double>();
  s.dt_wanted = r.pod<double>(), s.dt_smallest = r.pod<double>(), s.dt_largest = r.pod<double>(),
  s.xi_max_pairs = r.pod<double>(), s.xi_max_walls = r.pod<double>();
  if (r.pod<std::uint64_t>() != kCheckpointMagic)
    throw std::runtime_error("checkpoint: corrupt (end marker)");
  const std::size_t n = s.x.size();
  if (n == 0 || s.v.size() != n || s.r.size() != n || s.id.size() != n || s.slot.size() != n ||
      s.inc_start.size() != n + 1 || s.pi.size() != s.pj.size() || s.pc.size() != s.pi.size() ||
      s.wc_start.size() != n + 1 || static_cast<int>(s.block_owned.size()) != s.blocks)
    throw std::runtime_error("checkpoint: inconsistent array sizes");
  s.builder.emplace(s.r, s.settings.skin);
  s.mark_near();
  if (s.settings.adaptive_dt) s.init_adaptive();
  return e;
}

// ---------------------------------------------------------------------------------------------
// Queries

double Engine::time() const {
  return s_->time;
}
double Engine::dt() const {
  return s_->dt;
}
double Engine::smallest_step() const {
  return s_->dt_smallest;
}
double Engine::largest_step() const {
  return s_->dt_largest;
}
double Engine::skin() const {
  return s_->settings.skin;
}
long Engine::steps() const {
  return s_->steps;
}
long Engine::rebuilds() const {
  return s_->rebuilds;
}
std::size_t Engine::neighbor_pairs() const {
  return s_->pi.size();
}
std::size_t Engine::contacts() const {
  return static_cast<std::size_t>(
      std::count_if(s_->poverlap.begin(), s_->poverlap.end(), [](double xi) { return xi > 0.0; }));
}
std::size_t Engine::size() const {
  return s_->n();
}
std::size_t Engine::awake_count() const {
  return static_cast<std::size_t>(std::count(s_->awake.begin(), s_->awake.end(), std::uint8_t{1}));
}
const PhaseTimes& Engine::phase_times() const {
  return s_->times;
}
const EngineSettings& Engine::settings() const {
  return s_->settings;
}

Vec3 Engine::position(std::uint32_t id) const {
  return s_->x[s_->slot.at(id)];
}
Vec3 Engine::velocity(std::uint32_t id) const {
  return s_->v[s_->slot.at(id)];
}
Vec3 Engine::spin(std::uint32_t id) const {
  return s_->w[s_->slot.at(id)];
}
double Engine::radius(std::uint32_t id) const {
  return s_->r[s_->slot.at(id)];
}
double Engine::mass(std::uint32_t id) const {
  return s_->m[s_->slot.at(id)];
}
bool Engine::asleep(std::uint32_t id) const {
  return s_->awake[s_->slot.at(id)] == 0;
}
Vec3 Engine::contact_force(std::uint32_t id) const {
  return s_->f[s_->slot.at(id)];
}

int Engine::contact_count(std::uint32_t id) const {
  const State& s = *s_;
  const std::uint32_t p = s.slot.at(id);
  int count = 0;
  for (std::uint32_t q = s.inc_start[p]; q < s.inc_start[p + 1]; ++q)
    if (s.poverlap[s.inc[q] & ~kSideJ] > 0.0) ++count;
  for (std::uint32_t k = s.wc_start[p]; k < s.wc_start[p + 1]; ++k)
    if (s.wc_overlap[k] > 0.0) ++count;
  return count;
}

void Engine::set_velocity(std::uint32_t id, const Vec3& v, const Vec3& spin) {
  const std::uint32_t p = s_->slot.at(id);
  if (!s_->awake[p]) s_->chunks_dirty = true;
  s_->v[p] = v, s_->w[p] = spin, s_->awake[p] = 1, s_->quiet[p] = 0;
  s_->restart_energy_guard();
}

void Engine::set_position(std::uint32_t id, const Vec3& x) {
  if (!is_finite(x)) throw std::invalid_argument("Engine::set_position: non-finite position");
  const std::uint32_t p = s_->slot.at(id);
  if (!s_->awake[p]) s_->chunks_dirty = true;
  s_->x[p] = x, s_->awake[p] = 1, s_->quiet[p] = 0;
  s_->force_rebuild = true;
  s_->restart_energy_guard();
}

void Engine::set_sleep(const SleepSettings& sleep) {
  s_->settings.sleep = sleep;
  if (!sleep.enabled) std::fill(s_->awake.begin(), s_->awake.end(), std::uint8_t{1});
  s_->chunks_dirty = true;
}
void Engine::set_materials(MaterialTable materials, double dt) {
  if (materials.count() != s_->materials.count())
    throw std::invalid_argument("Engine::set_materials: the number of materials cannot change");
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw std::invalid_argument("Engine::set_materials: expected a positive time step");
  s_->materials = std::move(materials);
  s_->friction = s_->materials.any_friction();
  s_->dt = s_->dt_wanted = s_->settings.dt = dt;
  if (s_->settings.adaptive_dt) s_->init_adaptive();
  s_->force_rebuild = true;  // pair and wall constants are recomputed there
  s_->restart_energy_guard();
}

void Engine::set_threads(int threads) {
  s_->settings.threads = std::max(1, threads);  // the blocks follow at the next step
}
void Engine::set_viscous_damping(double gamma) {
  if (!(gamma >= 0.0)) throw std::invalid_argument("Engine::set_viscous_damping: expected >= 0");
  s_->settings.viscous_damping = gamma;
}

Energies Engine::energies() const {
  return s_->compute_energies();
}

std::vector<ParticleSpec> Engine::particle_specs() const {
  const State& s = *s_;
  std::vector<ParticleSpec> out(s.n());
  for (std::size_t p = 0; p < s.n(); ++p)
    out[s.id[p]] = {s.x[p], s.v[p], s.w[p], s.r[p], s.mat[p], s.can_sleep[p] != 0};
  return out;
}

Vec3 Engine::angular_momentum() const {
  const State& s = *s_;
  Vec3 sum;
  for (std::size_t p = 0; p < s.n(); ++p)
    sum += cross(s.x[p], s.v[p] * s.m[p]) + s.w[p] * (1.0 / s.inv_i[p]);
  return sum;
}

Vec3 Engine::momentum() const {
  Vec3 sum;
  for (std::size_t p = 0; p < s_->n(); ++p) sum += s_->v[p] * s_->m[p];
  return sum;
}

std::vector<SpringRecord> Engine::springs() const {
  const State& s = *s_;
  std::vector<SpringRecord> out;
  for (std::size_t k = 0; k < s.pi.size(); ++k)
    if (s.poverlap[k] > 0.0)
      out.push_back({s.id[s.pi[k]], static_cast<std::int64_t>(s.id[s.pj[k]]), s.pshear[k]});
  for (std::size_t p = 0; p + 1 < s.wc_start.size(); ++p)
    for (std::uint32_t k = s.wc_start[p]; k < s.wc_start[p + 1]; ++k)
      if (s.wc_overlap[k] > 0.0)
        out.push_back({s.id[p], -1 - static_cast<std::int64_t>(s.wc_wall[k]), s.wc_shear[k]});
  // In id order, so that the record list does not depend on the slots of the spatial sort.
  std::sort(out.begin(), out.end(), [](const SpringRecord& x, const SpringRecord& y) {
    return x.a != y.a ? x.a < y.a : x.partner < y.partner;
  });
  return out;
}

void Engine::set_springs(const std::vector<SpringRecord>& records) {
  State& s = *s_;
  const std::size_t np = s.n();
  if (s.force_rebuild) s.rebuild(), s.force_rebuild = false;
  for (const SpringRecord& rec : records) {
    if (rec.a >= np || rec.partner >= static_cast<std::int64_t>(np) ||
        rec.partner < -static_cast<std::int64_t>(s.walls.size()) || !is_finite(rec.shear))
      throw std::invalid_argument(
          format("Engine::set_springs: the record of particle %u and "
                 "partner %lld names no particle or wall, or is not finite",
                 rec.a, static_cast<long long>(rec.partner)));
    const std::uint32_t p = s.slot[rec.a];
    bool found = false;
    if (rec.partner < 0) {
      const auto wall = static_cast<std::uint32_t>(-1 - rec.partner);
      for (std::uint32_t k = s.wc_start[p]; k < s.wc_start[p + 1] && !found; ++k)
        if (s.wc_wall[k] == wall) s.wc_shear[k] = rec.shear, found = true;
    } else {
      const std::uint32_t q = s.slot[static_cast<std::uint32_t>(rec.partner)];
      for (std::uint32_t i = s.inc_start[p]; i < s.inc_start[p + 1] && !found; ++i) {
        const std::uint32_t k = s.inc[i] & ~kSideJ;
        const bool side_j = (s.inc[i] & kSideJ) != 0;
        if ((side_j ? s.pi[k] : s.pj[k]) != q) continue;
        s.pshear[k] = side_j ? -rec.shear : rec.shear;  // pshear is seen from side i
        found = true;
      }
    }
    if (!found)
      throw std::invalid_argument(
          format("Engine::set_springs: particle %u and %s %lld are not within the neighbour "
                 "list's reach (the springs belong to other positions)",
                 rec.a, rec.partner < 0 ? "wall" : "particle",
                 static_cast<long long>(rec.partner < 0 ? -1 - rec.partner : rec.partner)));
  }
  s.records_stale = true;
  s.pair_forces();
  s.finish_particles(false);
  s.restart_energy_guard();
}

void Engine::for_each_contact(const std::function<void(const ContactView&)>& visit) const {
  const State& s = *s_;
  for (std::size_t k = 0; k < s.pi.size(); ++k) {
    if (s.poverlap[k] <= 0.0) continue;
    const std::uint32_t a = s.pi[k], b = s.pj[k];
    ContactView c{s.id[a], s.id[b], s.x[a], s.x[b], s.pnormal[k], s.poverlap[k]};
    visit(c);
  }
  for (std::size_t p = 0; p + 1 < s.wc_start.size(); ++p)
    for (std::uint32_t k = s.wc_start[p]; k < s.wc_start[p + 1]; ++k) {
      if (s.wc_overlap[k] <= 0.0) continue;
      const Wall& wall = s.walls[s.wc_wall[k]];
      ContactView c{s.id[p],
                    -1 - static_cast<std::int64_t>(s.wc_wall[k]),
                    s.x[p],
                    s.x[p] - wall.normal * (s.r[p] - s.wc_overlap[k]),
                    dot(s.wc_force[k], wall.normal),
                    s.wc_overlap[k]};
      visit(c);
    }
}

}  // namespace gi::dem
