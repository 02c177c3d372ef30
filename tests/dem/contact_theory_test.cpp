// The contact law against Hertz theory, restitution, friction (Walton's rigid-body limits) and
// the static Hertz overlap: each check has a real tolerance.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dem/engine.hpp"
#include "dem/time_step.hpp"
#include "tests/dem/dem_test_support.hpp"

namespace gi::dem {
namespace {

using testing::glass;
using testing::no_gravity;

struct Collision {
  double duration = 0.0;
  double max_overlap = 0.0;
  double peak_force = 0.0;
  double restitution = 0.0;  // rebound / approach normal speed
  Vec3 v_after, w_after;
};

// Runs until the contact ends; overlap(e) gives the current overlap. Start and end times are
// interpolated linearly between the steps around each sign change.
template <class Overlap, class Force>
Collision collide(Engine& e, Overlap overlap, Force force, double approach_speed,
                  auto rebound_speed) {
  Collision c;
  double t_start = -1.0, prev = overlap(e), prev_t = e.time();
  for (long k = 0; k < 1000000; ++k) {
    e.step();
    const double ov = overlap(e);
    if (t_start < 0.0 && ov > 0.0) t_start = prev_t + (e.time() - prev_t) * (-prev) / (ov - prev);
    if (t_start >= 0.0) {
      c.max_overlap = std::max(c.max_overlap, ov);
      c.peak_force = std::max(c.peak_force, force(e));
      if (ov <= 0.0) {
        const double t_end = prev_t + (e.time() - prev_t) * prev / (prev - ov);
        c.duration = t_end - t_start;
        // A few more steps so the velocities are those of free flight.
        e.run(3);
        c.restitution = rebound_speed(e) / approach_speed;
        return c;
      }
    }
    prev = ov, prev_t = e.time();
  }
  ADD_FAILURE() << "contact never ended";
  return c;
}

struct HertzCase {
  double radius_a, radius_b, speed;
};

class SphereSphere : public ::testing::TestWithParam<HertzCase> {};

TEST_P(SphereSphere, MatchesHertzTheoryAtTheAutomaticStep) {
  const HertzCase hc = GetParam();
  const Material g = glass(1.0, 0.0);
  MaterialTable mt({g});
  const double gap = 1e-5;
  const double va = 0.5 * hc.speed;
  std::vector<ParticleSpec> ps{
      {{0, 0, 0}, {va, 0, 0}, {}, hc.radius_a, 0},
      {{hc.radius_a + hc.radius_b + gap, 0, 0}, {-va, 0, 0}, {}, hc.radius_b, 0}};
  Engine e(mt, {}, ps, no_gravity(0.0, hc.speed));
  auto overlap = [&](const Engine& en) {
    return hc.radius_a + hc.radius_b - norm(en.position(1) - en.position(0));
  };
  auto force = [](const Engine& en) { return norm(en.contact_force(0)); };
  auto rebound = [](const Engine& en) { return en.velocity(1).x - en.velocity(0).x; };
  const Collision c = collide(e, overlap, force, hc.speed, rebound);

  const double ma = e.mass(0), mb = e.mass(1);
  const double meff = ma * mb / (ma + mb);
  const double reff = hc.radius_a * hc.radius_b / (hc.radius_a + hc.radius_b);
  const double estar = mt.pair(0, 0).effective_modulus;
  // The textbook form of the theory, 2.87 (m*²/(R* E*² v))^{1/5}, and our exact constant.
  const double tc_textbook = 2.87 * std::pow(meff * meff / (reff * estar * estar * hc.speed), 0.2);
  EXPECT_NEAR(hertz_contact_time(meff, reff, estar, hc.speed) / tc_textbook, 1.0, 1e-3);
  EXPECT_NEAR(c.duration / hertz_contact_time(meff, reff, estar, hc.speed), 1.0, 0.01);
  EXPECT_NEAR(c.max_overlap / hertz_max_overlap(meff, reff, estar, hc.speed), 1.0, 0.01);
  EXPECT_NEAR(c.peak_force / hertz_peak_force(meff, reff, estar, hc.speed), 1.0, 0.01);
  EXPECT_NEAR(c.restitution, 1.0, 0.01);
}

// The adaptive step, started with the step of a speed 100× lower (2.5× too long for this
// collision): it follows the state, so the collision meets the theory as at the automatic step.
TEST_P(SphereSphere, MatchesHertzTheoryWithTheAdaptiveStep) {
  const HertzCase hc = GetParam();
  MaterialTable mt({glass(1.0, 0.0)});
  const double va = 0.5 * hc.speed;
  std::vector<ParticleSpec> ps{
      {{0, 0, 0}, {va, 0, 0}, {}, hc.radius_a, 0},
      {{hc.radius_a + hc.radius_b + 1e-5, 0, 0}, {-va, 0, 0}, {}, hc.radius_b, 0}};
  EngineSettings s = no_gravity(0.0, 0.01 * hc.speed);
  s.adaptive_dt = true;
  Engine e(mt, {}, ps, s);
  const double first = e.dt();
  auto overlap = [&](const Engine& en) {
    return hc.radius_a + hc.radius_b - norm(en.position(1) - en.position(0));
  };
  auto force = [](const Engine& en) { return norm(en.contact_force(0)); };
  auto rebound = [](const Engine& en) { return en.velocity(1).x - en.velocity(0).x; };
  const Collision c = collide(e, overlap, force, hc.speed, rebound);
  const double meff = e.mass(0) * e.mass(1) / (e.mass(0) + e.mass(1));
  const double reff = hc.radius_a * hc.radius_b / (hc.radius_a + hc.radius_b);
  const double estar = mt.pair(0, 0).effective_modulus;
  if (hertz_contact_time(meff, reff, estar, 0.5 * hc.speed) / 50.0 < 0.9 * first) {
    EXPECT_LT(e.smallest_step(), 0.9 * first) << "the step must have shortened";
  }
  EXPECT_NEAR(c.duration / hertz_contact_time(meff, reff, estar, hc.speed), 1.0, 0.01);
  EXPECT_NEAR(c.max_overlap / hertz_max_overlap(meff, reff, estar, hc.speed), 1.0, 0.01);
  EXPECT_NEAR(c.peak_force / hertz_peak_force(meff, reff, estar, hc.speed), 1.0, 0.01);
  EXPECT_NEAR(c.restitution, 1.0, 0.01);
}

INSTANTIATE_TEST_SUITE_P(SizesAndSpeeds, SphereSphere,
                         ::testing::Values(HertzCase{2e-3, 2e-3, 0.1}, HertzCase{2e-3, 2e-3, 5.0},
                                           HertzCase{1.6e-3, 2.4e-3, 1.0},
                                           HertzCase{1e-2, 2e-3, 5.0},
                                           HertzCase{2e-3, 2e-3, 20.0}));

class SphereWall : public ::testing::TestWithParam<HertzCase> {};

TEST_P(SphereWall, MatchesHertzTheoryAtTheAutomaticStep) {
  const HertzCase hc = GetParam();
  MaterialTable mt({glass(1.0, 0.0)});
  std::vector<Wall> walls{{"floor", {0, 0, 0}, {0, 0, 1}, 0}};
  std::vector<ParticleSpec> ps{{{0, 0, hc.radius_a + 1e-5}, {0, 0, -hc.speed}, {}, hc.radius_a, 0}};
  Engine e(mt, walls, ps, no_gravity(0.0, hc.speed));
  auto overlap = [&](const Engine& en) { return hc.radius_a - en.position(0).z; };
  auto force = [](const Engine& en) { return en.contact_force(0).z; };
  auto rebound = [](const Engine& en) { return en.velocity(0).z; };
  const Collision c = collide(e, overlap, force, hc.speed, rebound);
  const double estar = mt.pair(0, 0).effective_modulus;
  EXPECT_NEAR(c.duration / hertz_contact_time(e.mass(0), hc.radius_a, estar, hc.speed), 1.0, 0.01);
  EXPECT_NEAR(c.max_overlap / hertz_max_overlap(e.mass(0), hc.radius_a, estar, hc.speed), 1.0,
              0.01);
  EXPECT_NEAR(c.peak_force / hertz_peak_force(e.mass(0), hc.radius_a, estar, hc.speed), 1.0, 0.01);
  EXPECT_NEAR(c.restitution, 1.0, 0.01);
}

INSTANTIATE_TEST_SUITE_P(SizesAndSpeeds, SphereWall,
                         ::testing::Values(HertzCase{2e-3, 0, 0.1}, HertzCase{2e-3, 0, 5.0},
                                           HertzCase{1e-2, 0, 2.0}));

TEST(HertzTheory, FinerStepConvergesToTheory) {
  // At 1000 steps per contact the discrete collision is within 0.05% of the analytic one.
  MaterialTable mt({glass(1.0, 0.0)});
  EngineSettings s = no_gravity(0.0, 2.0);
  s.steps_per_contact = 1000;
  std::vector<ParticleSpec> ps{{{0, 0, 0}, {1.0, 0, 0}, {}, 2e-3, 0},
                               {{4.00001e-3, 0, 0}, {-1.0, 0, 0}, {}, 2e-3, 0}};
  Engine e(mt, {}, ps, s);
  auto overlap = [](const Engine& en) { return 4e-3 - norm(en.position(1) - en.position(0)); };
  auto force = [](const Engine& en) { return norm(en.contact_force(0)); };
  auto rebound = [](const Engine& en) { return en.velocity(1).x - en.velocity(0).x; };
  const Collision c = collide(e, overlap, force, 2.0, rebound);
  const double meff = 0.5 * e.mass(0), estar = mt.pair(0, 0).effective_modulus;
  EXPECT_NEAR(c.duration / hertz_contact_time(meff, 1e-3, estar, 2.0), 1.0, 5e-4);
  EXPECT_NEAR(c.max_overlap / hertz_max_overlap(meff, 1e-3, estar, 2.0), 1.0, 5e-4);
  EXPECT_NEAR(c.restitution, 1.0, 5e-4);
}

// ---------------------------------------------------------------------------------------------

TEST(Restitution, DampingCoefficientInvertsTheDimensionlessCollision) {
  for (double target : {0.3, 0.5, 0.9, 0.99}) {
    const double alpha = tsuji_damping_coefficient(target);
    EXPECT_GT(alpha, 0.0);
    EXPECT_NEAR(tsuji_restitution(alpha), target, 1e-9);
  }
  EXPECT_EQ(tsuji_damping_coefficient(1.0), 0.0);
  EXPECT_THROW(tsuji_damping_coefficient(0.0), std::invalid_argument);
  EXPECT_THROW(tsuji_damping_coefficient(1.5), std::invalid_argument);
}

struct RestitutionCase {
  double e, speed;
  bool wall;
};

class Restitution : public ::testing::TestWithParam<RestitutionCase> {};

TEST_P(Restitution, ReboundMatchesTheRequestedCoefficient) {
  const RestitutionCase rc = GetParam();
  MaterialTable mt({glass(rc.e, 0.0)});
  const double radius = 2e-3;
  Collision c;
  if (rc.wall) {
    std::vector<Wall> walls{{"floor", {0, 0, 0}, {0, 0, 1}, 0}};
    Engine e(mt, walls, {{{0, 0, radius + 1e-5}, {0, 0, -rc.speed}, {}, radius, 0}},
             no_gravity(0.0, rc.speed));
    c = collide(
        e, [&](const Engine& en) { return radius - en.position(0).z; },
        [](const Engine& en) { return en.contact_force(0).z; }, rc.speed,
        [](const Engine& en) { return en.velocity(0).z; });
  } else {
    const double va = 0.5 * rc.speed;
    Engine e(mt, {},
             {{{0, 0, 0}, {va, 0, 0}, {}, radius, 0},
              {{2 * radius + 1e-5, 0, 0}, {-va, 0, 0}, {}, radius, 0}},
             no_gravity(0.0, rc.speed));
    c = collide(
        e, [&](const Engine& en) { return 2 * radius - norm(en.position(1) - en.position(0)); },
        [](const Engine& en) { return norm(en.contact_force(0)); }, rc.speed,
        [](const Engine& en) { return en.velocity(1).x - en.velocity(0).x; });
  }
  EXPECT_NEAR(c.restitution / rc.e, 1.0, 0.01) << "e = " << rc.e << ", v = " << rc.speed;
}

TEST(Restitution, AHeadOnFrictionalCollisionUnderGravityStaysFiniteAndRebounds) {
  // Two frictional spheres head on along x while gravity pulls both down alike: their relative
  // tangential speed is rounding only, so the spring grows along the normal; rotating it into
  // the tangent plane once rescaled 0 by ∞ and the run stopped with a non-finite velocity.
  MaterialTable mt({glass(0.99, 0.45)});
  const double radius = 1.6e-3, speed = 1.0;
  EngineSettings s = no_gravity(0.0, speed);
  s.gravity = {0.0, 0.0, -9.81};
  Engine e(mt, {},
           {{{0, 0, 0}, {0.5 * speed, 0, 0}, {}, radius, 0},
            {{2 * radius + 1e-6, 0, 0}, {-0.5 * speed, 0, 0}, {}, radius, 0}},
           s);
  const Collision c = collide(
      e, [&](const Engine& en) { return 2 * radius - norm(en.position(1) - en.position(0)); },
      [](const Engine& en) { return norm(en.contact_force(0)); }, speed,
      [](const Engine& en) { return en.velocity(1).x - en.velocity(0).x; });
  EXPECT_NEAR(c.restitution / 0.99, 1.0, 0.01);
  for (std::uint32_t id : {0u, 1u}) {
    EXPECT_TRUE(std::isfinite(norm(e.velocity(id))) && std::isfinite(norm(e.spin(id))));
    EXPECT_LT(norm(e.spin(id)), 1e-6) << "a head-on contact exerts no torque";
  }
}

TEST(AdaptiveStep, RestitutionIsKeptAndTheStepReturnsToTheCapInFreeFlight) {
  // e = 0.9 against the floor at 2 m/s, no gravity: the step shortens for the contact and grows
  // back, 2% per step at most, to 0.2 T_R once the sphere has left the wall's reach.
  MaterialTable mt({glass(0.9, 0.0)});
  const double radius = 2e-3, speed = 2.0;
  std::vector<Wall> walls{{"floor", {0, 0, 0}, {0, 0, 1}, 0}};
  EngineSettings s = no_gravity(0.0, speed);
  s.adaptive_dt = true;
  Engine e(mt, walls, {{{0, 0, radius + 1e-5}, {0, 0, -speed}, {}, radius, 0}}, s);
  const Collision c = collide(
      e, [&](const Engine& en) { return radius - en.position(0).z; },
      [](const Engine& en) { return en.contact_force(0).z; }, speed,
      [](const Engine& en) { return en.velocity(0).z; });
  EXPECT_NEAR(c.restitution / 0.9, 1.0, 0.01);
  e.advance_to(e.time() + 1e-3);  // 1.8 mm of flight: beyond the skin
  const Material& g = mt.material(0);
  const double cap =
      0.2 * rayleigh_time(radius, g.density, g.youngs_modulus / (2.0 * (1.0 + g.poisson_ratio)),
                          g.poisson_ratio);
  EXPECT_DOUBLE_EQ(e.dt(), cap);  // what the state allows, before the interval's equal cut
  EXPECT_LE(e.largest_step(), cap);
  EXPECT_GT(e.largest_step(), 0.99 * cap);
  EXPECT_LT(e.smallest_step(), 0.6 * cap);
}

INSTANTIATE_TEST_SUITE_P(
    ThreeCoefficientsTwoSpeeds, Restitution,
    ::testing::Values(RestitutionCase{0.5, 0.5, false}, RestitutionCase{0.5, 5.0, false},
                      RestitutionCase{0.9, 0.5, false}, RestitutionCase{0.9, 5.0, false},
                      RestitutionCase{0.99, 0.5, false}, RestitutionCase{0.99, 5.0, false},
                      RestitutionCase{0.5, 1.0, true}, RestitutionCase{0.9, 5.0, true},
                      RestitutionCase{0.99, 2.0, true}));

}  // namespace
}  // namespace gi::dem
