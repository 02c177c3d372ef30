// Scene parsing: the presets load, overrides apply, and every kind of bad input is rejected with
// one line naming the file, the key, the value and what is expected.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <string>

#include "dem/time_step.hpp"
#include "src/dem_run/bed.hpp"
#include "src/dem_run/scene.hpp"
#include "src/io/input_error.hpp"

namespace gi::dem_run {
namespace {

const char* kBase = R"(
[materials.glass]
density = 1520.0
youngs_modulus = 6.47e10
poisson_ratio = 0.3
friction = 0.45
restitution = 0.99

[container]
size = [0.04, 0.04]

[bed]
diameter_min = 3.2e-3
diameter_max = 4.8e-3
grains = 100

[projectile]
diameter = 0.01
speeds = [1.0, 2.0]
)";

std::string rejection(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse_scene(text, "scene.toml", overrides);
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Scene, PresetsLoadAndValidate) {
  for (const char* name : {"small", "s1", "paper-D10", "paper-D5"}) {
    const Scene s = load_scene(name);
    EXPECT_FALSE(s.explicit_particles()) << name;
    EXPECT_GT(s.bed.grains, 0) << name;
    EXPECT_LT(s.projectile.diameter, s.box_x) << name;
  }
  const Scene paper = load_scene("paper-D10");
  EXPECT_DOUBLE_EQ(paper.box_x, 0.3);
  EXPECT_EQ(paper.bed.grains, 124000);
  EXPECT_DOUBLE_EQ(paper.materials[0].restitution, 0.99);
  EXPECT_NEAR(paper.projectile.diameter / 0.004, 10.0, 1e-12);  // D = 10 mean grain diameters
  EXPECT_NEAR(load_scene("paper-D5").projectile.diameter / 0.004, 5.0, 1e-12);
}

TEST(Scene, DefaultsAndOverrides) {
  const Scene s = parse_scene(
      kBase, "scene.toml", {"projectile.diameter=0.02", "run.t_max=0.01", "output.directory=out"});
  EXPECT_DOUBLE_EQ(s.projectile.diameter, 0.02);
  EXPECT_DOUBLE_EQ(s.run.t_max, 0.01);
  EXPECT_EQ(s.output.directory, "out");
  EXPECT_EQ(s.run.dt, 0.0);       // auto
  EXPECT_FALSE(s.sleep.enabled);  // off for impacts until it is accurate (docs/benchmarks.md)
  EXPECT_DOUBLE_EQ(s.run.stop_ratio, 1e-3);
  EXPECT_DOUBLE_EQ(s.output.force_window, 25e-6);
  EXPECT_NE(s.text.find("0.02"), std::string::npos) << "the stored scene carries the override";
  EXPECT_FALSE(s.run.adaptive_dt);
  const Scene a = parse_scene(kBase, "scene.toml", {"run.dt=\"adaptive\""});
  EXPECT_TRUE(a.run.adaptive_dt);
  EXPECT_EQ(a.run.dt, 0.0);  // the first step is the automatic one
  EXPECT_TRUE(a.engine_settings(5.0, 1).adaptive_dt);
}

// The fast profile softens each impact by at most 30, and by less where a grain struck head-on
// by the projectile at v0 would overlap it beyond 3 % of its radius at E / 30: the softening it
// picks puts that collision's Hertz peak overlap (an exact solution, dem/time_step.hpp) at 3 %.
TEST(Scene, ImpactSofteningKeepsTheStruckGrainUnderItsOverlap) {
  const Scene s = load_scene("paper-D5", {}, "fast");
  EXPECT_DOUBLE_EQ(s.impact_softening(1.0), 30.0);
  EXPECT_DOUBLE_EQ(s.impact_softening(5.0), 30.0);
  const double v0 = 10.0, soft = s.impact_softening(v0);
  EXPECT_LT(soft, 30.0);
  EXPECT_GT(soft, 1.0);
  EXPECT_LT(s.impact_softening(20.0), soft);  // faster: stiffer
  const double E = s.impact_material_table(v0).pair(s.bed_material, s.projectile_material)
                       .effective_modulus;
  EXPECT_NEAR(E * soft, s.material_table().pair(0, 0).effective_modulus, 1e-6 * E * soft);
  const double rp = 0.5 * s.projectile.diameter;
  const double mp = s.materials[0].density * std::numbers::pi / 6.0 * std::pow(2.0 * rp, 3);
  double largest = 0.0;
  for (double d : {s.bed.diameter_min, s.bed.diameter_max}) {
    const double r = 0.5 * d, m = s.materials[0].density * std::numbers::pi / 6.0 * d * d * d;
    largest = std::max(largest, dem::hertz_max_overlap(m * mp / (m + mp), r * rp / (r + rp), E, v0) / r);
  }
  EXPECT_NEAR(largest, 0.03, 1e-12);
  // Off (the default), the scene's softening holds at every speed.
  EXPECT_DOUBLE_EQ(load_scene("paper-D5", {"run.softening=30"}).impact_softening(v0), 30.0);
  // Where even real stiffness overlaps more, the impact runs at real stiffness.
  EXPECT_DOUBLE_EQ(s.impact_softening(500.0), 1.0);
}

TEST(Scene, BedSleepSwitch) {
  const Scene on = parse_scene(kBase, "scene.toml");
  const Scene off = parse_scene(kBase, "scene.toml", {"bed.sleep=false"});
  EXPECT_TRUE(on.bed.sleep);  // the deposition sleeps unless told not to
  EXPECT_FALSE(off.bed.sleep);
  // A bed deposited without sleeping is another bed: it must not be reused for the default, and
  // the default's key is the one beds written before the switch carry.
  EXPECT_NE(bed_key(on), bed_key(off));
  EXPECT_EQ(bed_key(on).find("sleep"), std::string::npos);
  EXPECT_EQ(bed_key(parse_scene(kBase, "scene.toml", {"bed.sleep=true"})), bed_key(on));
}

TEST(Scene, RejectsEachKindOfBadInput) {
  struct Case {
    std::vector<std::string> overrides;
    std::string must_contain;
  };
  const std::vector<Case> cases = {
      {{"projectile.colour=\"red\""}, "projectile.colour"},                  // unknown key
      {{"bed.grains=\"many\""}, "bed.grains"},                               // wrong type
      {{"projectile.diameter=-0.01"}, "projectile.diameter = -0.01"},        // negative size
      {{"bed.diameter_min=-1e-3"}, "bed.diameter_min"},                      // negative size
      {{"materials.glass.friction=-0.1"}, "materials.glass.friction"},       // μ < 0
      {{"materials.glass.restitution=1.5"}, "materials.glass.restitution"},  // e > 1
      {{"materials.glass.restitution=0.0"}, "materials.glass.restitution"},  // e = 0
      {{"projectile.diameter=0.05"}, "narrower than the container"},         // wider than the box
      {{"run.dt=1e-5"}, "stability limit"},                                  // above the limit
      {{"run.dt=\"adaptiv\""}, "\"auto\", \"adaptive\" or a positive"},      // unknown word
      {{"projectile.material=\"steel\""}, "projectile.material"},            // undefined material
      {{"projectile.speeds=[1.0, -2.0]"}, "projectile.speeds"},              // negative speed
      {{"bed.height=0.03"}, "exactly one of grains"},  // both grains and height
      {{"frobnicate=1"}, "frobnicate"},                // unknown table
      {{"sleep.enabled=3"}, "sleep.enabled"},          // wrong type
      {{"bed.sleep=\"no\""}, "bed.sleep = \"no\""},    // wrong type
      {{"run.max_overlap=0.7"}, "run.max_overlap"},    // beyond small strain
      {{"run.softening_overlap=0.05"}, "run.softening_overlap"},  // not below the guard
      {{"run.softening_overlap=-0.01"}, "run.softening_overlap"},
      {{"run.hold=2e-3", "run.after_halt=1e-3"}, "run.after_halt = 0.001"},  // shorter than hold
      {{"run.after_halt=-1.0"}, "run.after_halt"},                           // negative
  };
  for (const Case& c : cases) {
    const std::string what = rejection(kBase, c.overrides);
    EXPECT_NE(what.find("scene.toml"), std::string::npos) << c.overrides[0] << ": " << what;
    EXPECT_NE(what.find(c.must_contain), std::string::npos) << c.overrides[0] << ": " << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
  }
  // Several violations in one file: each its own line, none that follows from another.
  {
    const std::string what =
        rejection(kBase, {"materials.glass.friction=-0.1", "materials.glass.restitution=1.5",
                          "run.t_max=-1", "bed.sleep=\"no\"", "projectile.speeds=[-2.0]"});
    std::vector<std::string> lines;
    for (std::size_t start = 0; start <= what.size();) {
      const std::size_t end = std::min(what.find('\n', start), what.size());
      lines.push_back(what.substr(start, end - start));
      start = end + 1;
    }
    ASSERT_EQ(lines.size(), 3u) << what;  // the materials end the reading: the rest name them
    EXPECT_NE(lines[0].find("materials.glass.friction = -0.1"), std::string::npos) << what;
    EXPECT_NE(lines[1].find("materials.glass.restitution = 1.5"), std::string::npos) << what;
    EXPECT_NE(lines[2].find("run.t_max = -1"), std::string::npos) << what;
    const std::string later = rejection(
        kBase, {"run.t_max=-1", "bed.sleep=\"no\"", "projectile.speeds=[-2.0]", "frobnicate=1"});
    for (const char* key : {"run.t_max", "bed.sleep", "projectile.speeds", "frobnicate"})
      EXPECT_NE(later.find(key), std::string::npos) << key << ": " << later;
    EXPECT_EQ(std::count(later.begin(), later.end(), '\n'), 3) << later;
  }
  EXPECT_NE(rejection("[materials.glass]\ndensity = ").find("line"),
            std::string::npos);                                   // TOML syntax
  EXPECT_NE(rejection("").find("materials"), std::string::npos);  // nothing
  EXPECT_NE(rejection(kBase, {"projectile"}).find("key.path=value"),
            std::string::npos);  // bad --set
}

TEST(Scene, ExplicitParticles) {
  const Scene s = parse_scene(R"(
[materials.glass]
density = 1520.0
youngs_modulus = 6.47e10
poisson_ratio = 0.3
friction = 0.0
restitution = 1.0

[[particles]]
position = [0.0, 0.0, 0.0]
velocity = [0.5, 0.0, 0.0]
radius = 2e-3
track = true

[[particles]]
position = [0.00401, 0.0, 0.0]
velocity = [-0.5, 0.0, 0.0]
radius = 2e-3
)",
                              "pair.toml");
  ASSERT_TRUE(s.explicit_particles());
  ASSERT_EQ(s.particles.size(), 2u);
  EXPECT_TRUE(s.particles[0].track);
  EXPECT_FALSE(s.particles[1].track);
  EXPECT_TRUE(s.walls().empty());
}

}  // namespace
}  // namespace gi::dem_run
