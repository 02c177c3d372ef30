// The engine as a whole: friction regimes against the rigid-body limits, conservation laws, the
// static Hertz overlap, the guards, sleeping and determinism across thread counts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <sstream>

#include "dem/engine.hpp"
#include "dem/impact_setup.hpp"
#include "dem/time_step.hpp"
#include "tests/dem/dem_test_support.hpp"

namespace gi::dem {
namespace {

using testing::glass;
using testing::no_gravity;

// A sphere hits the floor obliquely: normal speed vn, tangential vt along x, no spin.
struct Oblique {
  Vec3 v_after, w_after;
  double mass = 0.0;
};

Oblique oblique_impact(double mu, double e, double vn, double vt, double radius) {
  MaterialTable mt({glass(e, mu)});
  std::vector<Wall> walls{{"floor", {0, 0, 0}, {0, 0, 1}, 0}};
  Engine en(mt, walls, {{{0, 0, radius + 1e-6}, {vt, 0, -vn}, {}, radius, 0}}, no_gravity(0.0, vn));
  bool touched = false;
  for (long k = 0; k < 200000; ++k) {
    en.step();
    const bool in = en.position(0).z < radius;
    if (in) touched = true;
    if (touched && !in) break;
  }
  en.run(2);
  return {en.velocity(0), en.spin(0), en.mass(0)};
}

TEST(Friction, GrossSlidingChangesVelocityAndSpinByTheCoulombImpulse) {
  // The contact slides throughout when vt > (7/2) μ (1 + e) vn: then the tangential impulse is
  // μ times the normal one, Δvt = μ (1 + e) vn and Δω = 5 μ (1 + e) vn / (2R).
  for (const double e : {0.5, 0.9}) {
    const double mu = 0.1, vn = 1.0, vt = 2.0, radius = 2e-3;
    const Oblique o = oblique_impact(mu, e, vn, vt, radius);
    const double impulse = mu * (1.0 + e) * vn;
    EXPECT_NEAR((vt - o.v_after.x) / impulse, 1.0, 0.01) << "e = " << e;
    // Spin about y: the floor's friction (−x) at the bottom spins the ball with ω_y < 0 ... sign:
    // τ = r × F with r = (0, 0, −R), F = (−F, 0, 0) gives τ_y = +R F.
    EXPECT_NEAR(o.w_after.y / (5.0 * impulse / (2.0 * radius)), 1.0, 0.01) << "e = " << e;
    EXPECT_NEAR(o.v_after.z / vn, e, 0.01 * e);
  }
}

TEST(Friction, StickingImpactStaysBelowTheCoulombImpulseAndKeepsAngularMomentumAboutTheContact) {
  // A grazing tangential speed far below μ (1 + e) vn: the contact sticks (Mindlin spring), the
  // tangential impulse is well under the sliding value, and because the friction acts at the
  // contact point, m R Δvt = I Δω (angular momentum about the contact point is kept).
  const double mu = 0.45, e = 0.9, vn = 1.0, vt = 0.02, radius = 2e-3;
  const Oblique o = oblique_impact(mu, e, vn, vt, radius);
  const double dvt = vt - o.v_after.x;
  EXPECT_GT(std::abs(dvt), 0.0);
  EXPECT_LT(std::abs(dvt), 0.25 * mu * (1.0 + e) * vn);
  const double inertia = 0.4 * o.mass * radius * radius;
  EXPECT_NEAR(inertia * o.w_after.y / (o.mass * radius * dvt), 1.0, 0.01);
  // The contact point's slip does not grow: |vt − Rω| after ≤ vt before.
  EXPECT_LE(std::abs(o.v_after.x - radius * o.w_after.y), vt);
}

// ---------------------------------------------------------------------------------------------

std::vector<ParticleSpec> gas(int per_side, double box, double speed, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), rad(1.6e-3, 2.4e-3);
  std::vector<ParticleSpec> ps;
  const double h = box / per_side;
  for (int k = 0; k < per_side; ++k)
    for (int j = 0; j < per_side; ++j)
      for (int i = 0; i < per_side; ++i) {
        ParticleSpec p;
        p.position = {(i + 0.5) * h, (j + 0.5) * h, (k + 0.5) * h};
        p.velocity = {speed * u(rng), speed * u(rng), speed * u(rng)};
        p.radius = rad(rng);
        ps.push_back(p);
      }
  return ps;
}

TEST(Conservation, EnergyIsKeptOverAHundredThousandStepsWithoutDampingOrFriction) {
  // 64 grains in a closed box under gravity, e = 1 and μ = 0: kinetic + gravitational + elastic
  // energy is constant; velocity Verlet resolving each contact with 100 steps keeps it to 1e-6
  // (the error falls as dt^2.5: docs/benchmarks.md).
  MaterialTable mt({glass(1.0, 0.0)});
  const auto walls = testing::closed_box(0.03);
  EngineSettings s;
  s.expected_speed = 2.0;
  s.steps_per_contact = 100;  // 50 (the default) gives 1.7e-6, 25 gives 1.0e-5, 200 gives 3e-8
  Engine en(mt, walls, gas(4, 0.03, 0.5, 7), s);
  const double e0 = en.energies().total();
  const double scale = en.energies().translational;
  double worst = 0.0;
  for (int block = 0; block < 100; ++block) {
    en.run(1000);
    worst = std::max(worst, std::abs(en.energies().total() - e0));
  }
  EXPECT_EQ(en.steps(), 100000);
  EXPECT_LT(worst / std::abs(e0), 1e-6) << "E0 = " << e0 << " J, kinetic " << scale << " J";
  EXPECT_LT(worst / scale, 1e-5);
}

TEST(Conservation, MomentumIsKeptInACollidingCloudWithFrictionAndDamping) {
  MaterialTable mt({glass(0.7, 0.45)});
  std::vector<ParticleSpec> ps = gas(5, 0.025, 1.0, 11);
  for (ParticleSpec& p : ps)
    p.velocity += (Vec3{0.0125, 0.0125, 0.0125} - p.position) * 200.0;  // converge
  Engine en(mt, {}, ps, no_gravity(0.0, 6.0));
  const Vec3 p0 = en.momentum(), l0 = en.angular_momentum();
  double scale = 0.0, lscale = 0.0;
  for (const ParticleSpec& p : ps) {
    const double m = 1520.0 * 4.0 / 3.0 * M_PI * std::pow(p.radius, 3);
    scale += m * norm(p.velocity);
    lscale += m * norm(p.velocity) * norm(p.position);
  }
  long touching = 0;
  for (int k = 0; k < 40; ++k) {
    en.run(500);
    touching += static_cast<long>(en.contacts());
  }
  EXPECT_GT(touching, 100) << "the cloud must actually collide";
  EXPECT_LT(norm(en.momentum() - p0) / scale, 1e-13);
  EXPECT_LT(norm(en.angular_momentum() - l0) / lscale, 1e-6);
}

TEST(Statics, SphereOnAWallSettlesToTheHertzOverlap) {
  // At rest the contact carries the weight: k_n ξ^{3/2} = m g, ξ = (m g / k_n)^{2/3}.
  MaterialTable mt({glass(0.5, 0.45)});
  const double radius = 2e-3;
  std::vector<Wall> walls{{"floor", {0, 0, 0}, {0, 0, 1}, 0}};
  EngineSettings s;
  s.expected_speed = 0.01;
  Engine en(mt, walls, {{{0, 0, radius}, {}, {}, radius, 0}}, s);
  en.run(static_cast<long>(0.02 / en.dt()));
  const double kn = 4.0 / 3.0 * mt.pair(0, 0).effective_modulus * std::sqrt(radius);
  const double expected = std::pow(en.mass(0) * 9.81 / kn, 2.0 / 3.0);
  EXPECT_NEAR((radius - en.position(0).z) / expected, 1.0, 1e-3);
  EXPECT_LT(std::abs(en.velocity(0).z), 1e-6);
}

TEST(AdaptiveStep, ASphereLoadedHardRestsAtTheHertzOverlapWithAStepShorterThanTheCap) {
  // Under 1e4 g the static contact is as stiff as a collision at ~0.4 m/s: the step follows the
  // overlap (not only the speeds, which are zero), and the sphere still rests at Hertz's overlap.
  // Under 1 g the same contact allows the cap, 0.2 T_R.
  for (double g : {9.81, 9.81e4}) {
    MaterialTable mt({glass(0.5, 0.45)});
    const double radius = 2e-3;
    std::vector<Wall> walls{{"floor", {0, 0, 0}, {0, 0, 1}, 0}};
    EngineSettings s;
    s.gravity = {0, 0, -g};
    s.expected_speed = 0.01;
    s.adaptive_dt = true;
    Engine en(mt, walls, {{{0, 0, radius}, {}, {}, radius, 0}}, s);
    en.advance_to(0.02);
    EXPECT_EQ(en.time(), 0.02);
    const double kn = 4.0 / 3.0 * mt.pair(0, 0).effective_modulus * std::sqrt(radius);
    const double expected = std::pow(en.mass(0) * g / kn, 2.0 / 3.0);
    EXPECT_NEAR((radius - en.position(0).z) / expected, 1.0, 1e-3) << "g = " << g;
    const Material& m = mt.material(0);
    const double cap =
        0.2 * rayleigh_time(radius, m.density, m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio)),
                            m.poisson_ratio);
    if (g < 10.0)
      EXPECT_DOUBLE_EQ(en.dt(), cap);
    else
      EXPECT_LT(en.dt(), 0.9 * cap);
  }
}

TEST(AdaptiveStep, AdvanceToLandsOnTheGridAndAFixedStepKeepsItsCount) {
  EngineSettings s;
  s.expected_speed = 1.0;
  const Engine start(MaterialTable({glass()}), testing::closed_box(0.025), gas(5, 0.025, 1.0, 3),
                     s);
  Engine fixed = start;
  const long per = std::lround(1e-5 / fixed.dt());
  for (int k = 1; k <= 20; ++k) fixed.advance_to(k * 1e-5);
  EXPECT_EQ(fixed.steps(), 20 * per);
  EXPECT_EQ(fixed.time(), 20 * 1e-5);

  s.adaptive_dt = true;
  Engine adaptive(MaterialTable({glass()}), testing::closed_box(0.025), gas(5, 0.025, 1.0, 3), s);
  for (int k = 1; k <= 20; ++k) {
    adaptive.advance_to(k * 1e-5);
    ASSERT_EQ(adaptive.time(), k * 1e-5);
  }
  EXPECT_LE(adaptive.smallest_step(), adaptive.largest_step());
  EXPECT_GT(adaptive.steps(), 20);
}

// ---------------------------------------------------------------------------------------------

TEST(Guards, ATooLargeStepStopsWithTheParticleTheCauseAndASuggestedStep) {
  MaterialTable mt({glass(0.9, 0.45)});
  std::vector<Wall> walls{{"floor", {0, 0, 0}, {0, 0, 1}, 0}};
  EngineSettings s = no_gravity();
  s.expected_speed = 5.0;
  const double good = Engine::automatic_time_step(mt, walls, {{{}, {}, {}, 2e-3, 0}}, 5.0, 50.0);
  s.dt = 400.0 * good;  // a step longer than the contact: the sphere goes deep into the wall
  Engine en(mt, walls, {{{0, 0, 2.001e-3}, {0, 0, -5.0}, {}, 2e-3, 0}}, s);
  try {
    en.run(1000);
    FAIL() << "no guard fired";
  } catch (const NumericalFailure& f) {
    const std::string what = f.what();
    EXPECT_NE(what.find("particle 0"), std::string::npos) << what;
    EXPECT_NE(what.find("floor"), std::string::npos) << what;
    EXPECT_NE(what.find("try dt <="), std::string::npos) << what;
    EXPECT_LE(f.suggested_dt(), 1.5 * good);
    EXPECT_GT(f.suggested_dt(), 0.0);
  }
}

TEST(Guards, EnergyGrowthIsCaughtWhenTheOverlapGuardIsOff) {
  MaterialTable mt({glass(1.0, 0.0)});
  const auto walls = testing::closed_box(0.03);
  EngineSettings s;
  s.expected_speed = 2.0;
  s.guard.max_overlap = 1e9;
  s.guard.energy_every = 10;
  auto ps = gas(4, 0.03, 2.0, 3);
  s.dt = 60.0 * Engine::automatic_time_step(mt, walls, ps, 2.0, 50.0);
  Engine en(mt, walls, ps, s);
  EXPECT_THROW(
      {
        try {
          en.run(200000);
        } catch (const NumericalFailure& f) {
          EXPECT_NE(std::string(f.what()).find("energy"), std::string::npos) << f.what();
          throw;
        }
      },
      NumericalFailure);
}

// ---------------------------------------------------------------------------------------------
// A soft bed (E = 5e7 Pa, so the test runs in seconds) poured and settled once with the
// projectile held above it, then copied (contact history included) for every impact below.

Material soft() {
  return {"soft", 1520.0, 5e7, 0.3, 0.45, 0.5};
}

struct SoftScene {
  Engine engine;
  std::uint32_t projectile;
  Vec3 start;
};

const SoftScene& settled_soft_scene() {
  static const SoftScene scene = [] {
    std::vector<ParticleSpec> ps = testing::lattice_grains(0.05, 0.05, 8, 1.6e-3, 2.4e-3, 5);
    double top = 0.0;
    for (const ParticleSpec& p : ps) top = std::max(top, p.position.z + p.radius);
    const std::uint32_t proj = static_cast<std::uint32_t>(ps.size());
    ps.push_back({{0.025, 0.025, top + 0.01}, {}, {}, 5e-3, 1, false});
    Material steel = soft();
    steel.density = 7800.0;
    EngineSettings s;
    s.expected_speed = 2.0;
    s.threads = 1;                   // settled once on one thread (the bits do not depend on it)
    s.min_particles_per_thread = 1;  // so that the impacts below really use two threads
    s.guard.max_overlap = 0.2;       // the soft test grains overlap by several percent, physically
    Engine en(MaterialTable({soft(), steel}), testing::open_box(0.05, 0.05), ps, s);
    auto hold = [&](double seconds) {
      for (long k = 0, n = static_cast<long>(seconds / en.dt()); k < n; ++k) {
        en.step();
        en.set_velocity(proj, {}, {});
      }
    };
    hold(0.4);  // poured from the lattice: at rest (|v| < 1 mm/s) after about 0.4 s
    std::vector<ParticleSpec> grains = en.particle_specs();
    grains.pop_back();
    Vec3 start{0.025, 0.025, contact_height(grains, 0.025, 0.025, 5e-3)};
    return SoftScene{en, proj, start};
  }();
  return scene;
}

struct ImpactTrace {
  std::vector<double> z;
  std::size_t asleep_before = 0;
  std::size_t grains = 0;
  double depth = 0.0;
};

ImpactTrace soft_impact(bool sleeping, int threads, long samples,
                        std::vector<ParticleSpec>* final_state = nullptr) {
  const SoftScene& scene = settled_soft_scene();
  Engine en = scene.engine;
  en.set_threads(threads);  // the scene allows two threads on any size (see settled_soft_scene)
  SleepSettings sl;
  sl.enabled = sleeping;
  en.set_sleep(sl);
  ImpactTrace t;
  t.grains = en.size() - 1;
  // Quiet time (the sleeping grains fall asleep), the projectile still held, then fire at 2 m/s.
  for (long k = 0, n = static_cast<long>(0.005 / en.dt()); k < n; ++k) {
    en.step();
    en.set_velocity(scene.projectile, {}, {});
  }
  t.asleep_before = en.size() - en.awake_count();
  en.set_position(scene.projectile, scene.start);
  en.set_velocity(scene.projectile, {0, 0, -2.0}, {});
  const long per_sample = static_cast<long>(2e-4 / en.dt());
  for (long k = 0; k < samples; ++k) {
    en.run(per_sample);
    t.z.push_back(scene.start.z - en.position(scene.projectile).z);
  }
  t.depth = t.z.back();
  if (final_state) *final_state = en.particle_specs();
  return t;
}

TEST(Sleeping, AnImpactGivesTheSameTrajectoryWithAndWithoutSleeping) {
  const ImpactTrace off = soft_impact(false, 1, 60);
  const ImpactTrace on = soft_impact(true, 1, 60);
  EXPECT_EQ(off.asleep_before, 0u);
  EXPECT_GT(on.asleep_before, on.grains / 2) << "most of the settled bed should sleep";
  ASSERT_GT(off.depth, 5e-4) << "the projectile must penetrate";
  double worst = 0.0;
  for (std::size_t k = 0; k < off.z.size(); ++k)
    worst = std::max(worst, std::abs(on.z[k] - off.z[k]));
  // Stated tolerance: 2% of the final depth at every sample, 1% on the depth itself.
  std::printf(
      "sleeping: %zu of %zu grains asleep at impact; depth %.4g mm (off) vs %.4g mm (on); worst "
      "|dz| %.3g mm\n",
      on.asleep_before, on.grains, 1e3 * off.depth, 1e3 * on.depth, 1e3 * worst);
  EXPECT_LT(worst, 0.02 * off.depth) << "depth " << off.depth;
  EXPECT_NEAR(on.depth / off.depth, 1.0, 0.01);
}

// A packing at rest restarted from its positions alone has lost the friction that held it; with
// its contact springs (what dem_run stores in a bed file) it restarts balanced and stays still.
struct Restart {
  double worst_imbalance = 0.0;  // max over grains of |contact force + m g| / (m g) at restart
  double fastest = 0.0;          // the fastest grain after 2 ms, m/s
};

Restart restart_settled_bed(bool with_springs) {
  const SoftScene& scene = settled_soft_scene();
  std::vector<ParticleSpec> ps = scene.engine.particle_specs();
  for (ParticleSpec& p : ps) p.velocity = {}, p.spin = {};
  EngineSettings s;
  s.expected_speed = 2.0;
  s.threads = 1;
  s.guard.max_overlap = 0.2;
  Material steel = soft();
  steel.density = 7800.0;
  Engine en(MaterialTable({soft(), steel}), testing::open_box(0.05, 0.05), ps, s);
  if (with_springs) en.set_springs(scene.engine.springs());
  Restart out;
  const double g = 9.81;
  for (std::uint32_t id = 0; id < scene.projectile; ++id) {
    const Vec3 net = en.contact_force(id) + Vec3{0, 0, -g * en.mass(id)};
    out.worst_imbalance = std::max(out.worst_imbalance, norm(net) / (g * en.mass(id)));
  }
  for (long k = 0, n = static_cast<long>(0.002 / en.dt()); k < n; ++k) {
    en.step();
    en.set_velocity(scene.projectile, {}, {});
  }
  for (std::uint32_t id = 0; id < scene.projectile; ++id)
    out.fastest = std::max(out.fastest, norm(en.velocity(id)));
  return out;
}

TEST(Springs, ABedRestartedWithItsContactSpringsIsBalancedAndStaysAtRest) {
  const Restart with = restart_settled_bed(true);
  const Restart without = restart_settled_bed(false);
  std::printf(
      "restart: worst imbalance %.3g (springs) vs %.3g (none) of the weight; fastest "
      "grain after 2 ms %.3g vs %.3g m/s\n",
      with.worst_imbalance, without.worst_imbalance, with.fastest, without.fastest);
  // The settled bed moved at under 1 mm/s: its forces balance the weights to a few percent.
  EXPECT_LT(with.worst_imbalance, 0.1);
  EXPECT_GT(without.worst_imbalance, 0.3) << "friction carries part of the load at rest";
  EXPECT_LT(with.fastest, 1e-3);  // still at rest (the bed's own criterion: |v| < 1 mm/s)
  EXPECT_GT(without.fastest, 3.0 * with.fastest);
}

TEST(Springs, ARecordForAPairOutOfReachIsRejected) {
  Engine en = settled_soft_scene().engine;
  std::vector<SpringRecord> bad{{0, static_cast<std::int64_t>(en.size()) - 1, {1e-6, 0, 0}}};
  EXPECT_THROW(en.set_springs(bad), std::invalid_argument);  // grain 0 and the projectile
  bad = {{0, -99, {}}};
  EXPECT_THROW(en.set_springs(bad), std::invalid_argument);  // no such wall
}

bool same_bits(const std::vector<ParticleSpec>& a, const std::vector<ParticleSpec>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (std::memcmp(&a[k].position, &b[k].position, sizeof(Vec3)) != 0) return false;
    if (std::memcmp(&a[k].velocity, &b[k].velocity, sizeof(Vec3)) != 0) return false;
    if (std::memcmp(&a[k].spin, &b[k].spin, sizeof(Vec3)) != 0) return false;
  }
  return true;
}

TEST(ThreadsDeterminism, OneAndTwoThreadsGiveIdenticalBitsInAnImpact) {
  for (bool sleeping : {false, true}) {
    std::vector<ParticleSpec> one, two;
    const ImpactTrace a = soft_impact(sleeping, 1, 10, &one);
    const ImpactTrace b = soft_impact(sleeping, 2, 10, &two);
    EXPECT_TRUE(same_bits(one, two)) << "sleeping " << sleeping;
    EXPECT_EQ(a.z, b.z);
  }
}

TEST(Determinism, RunFusesStepsWithoutChangingABit) {
  // run(n) folds each step's opening kick and drift into the previous step's closing pass;
  // step() by step() never does. Same operations in the same order: the same bits. A colliding
  // cloud with friction and walls, the energy checked every 700 steps (where fusing must stop).
  EngineSettings s;
  s.expected_speed = 2.0;
  s.guard.energy_every = 700;
  const Engine start(MaterialTable({glass()}), testing::closed_box(0.025), gas(5, 0.025, 1.0, 5),
                     s);
  Engine fused = start, single = start;
  long touching = 0;
  for (int block = 0; block < 10; ++block) {
    fused.run(1000);
    for (int k = 0; k < 1000; ++k) single.step(), touching += single.contacts() > 0;
  }
  EXPECT_GT(touching, 100) << "steps with a contact: the grains must collide";
  EXPECT_TRUE(same_bits(fused.particle_specs(), single.particle_specs()));
  EXPECT_EQ(fused.time(), single.time());
}

TEST(ThreadsDeterminism, PouringIsBitwiseRepeatableAcrossThreadCounts) {
  auto pour = [](int threads, bool adaptive = false) {
    EngineSettings s;
    s.adaptive_dt = adaptive;
    s.expected_speed = 0.5;
    s.threads = threads;
    s.min_particles_per_thread = 1;
    Engine en(MaterialTable({glass()}), testing::open_box(0.04, 0.04),
              testing::lattice_grains(0.04, 0.04, 5, 1.6e-3, 2.4e-3, 9), s);
    en.run(3000);
    return en.particle_specs();
  };
  EXPECT_TRUE(same_bits(pour(1), pour(2)));
  EXPECT_TRUE(same_bits(pour(1, true), pour(2, true))) << "with the adaptive step";
}

}  // namespace
}  // namespace gi::dem

namespace gi::dem {
namespace {

TEST(ThreadsCheckpoint, ASavedAndLoadedEngineContinuesBitForBitOnAnotherThreadCount) {
  for (bool adaptive : {false, true}) {
    EngineSettings s;
    s.adaptive_dt = adaptive;
    s.expected_speed = 0.5;
    s.threads = 1;
    s.min_particles_per_thread = 1;
    s.sleep.enabled = true;
    const Engine start(MaterialTable({glass()}), testing::open_box(0.04, 0.04),
                       testing::lattice_grains(0.04, 0.04, 5, 1.6e-3, 2.4e-3, 13), s);
    Engine straight = start;
    straight.run(4000);

    Engine first = start;
    first.run(1500);
    if (adaptive) {  // and on a sampling grid, as dem_run drives it
      Engine a = start, b = start;
      for (int k = 1; k <= 40; ++k) a.advance_to(k * 2e-5);
      for (int k = 1; k <= 15; ++k) b.advance_to(k * 2e-5);
      std::stringstream saved;
      b.save(saved);
      Engine c = Engine::load(saved);
      for (int k = 16; k <= 40; ++k) c.advance_to(k * 2e-5);
      EXPECT_EQ(a.steps(), c.steps());
      EXPECT_TRUE(same_bits(a.particle_specs(), c.particle_specs())) << "advance_to";
    }
    std::stringstream blob;
    first.save(blob);
    Engine resumed = Engine::load(blob);
    resumed.set_threads(2);  // a resumed run may use another thread count
    resumed.run(2500);
    EXPECT_EQ(resumed.steps(), straight.steps());
    EXPECT_EQ(resumed.time(), straight.time());
    EXPECT_TRUE(same_bits(resumed.particle_specs(), straight.particle_specs()));

    std::stringstream truncated(blob.str().substr(0, 100));
    EXPECT_THROW(Engine::load(truncated), std::runtime_error);
  }
}

}  // namespace
}  // namespace gi::dem
