// dem_run --engine lammps: the parameter mapping (pure), and cross-validation against LAMMPS
// where `lmp` is on the PATH (scripts/install-deps installs it; elsewhere these tests are
// skipped and say why).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "dem/material.hpp"
#include "src/dem_run/lammps.hpp"
#include "src/io/hdf5_handle.hpp"
#include "tests/tools/run_tool.hpp"
#include "tests/tools/test_scenes.hpp"

namespace gi::testing {
namespace {

namespace lmp = dem_run::lammps;
const std::filesystem::path tool = GI_DEM_RUN;

TEST(LammpsMapping, TheRestitutionArgumentGivesOurDampingThroughTsujisPolynomial) {
  for (double e : {0.3, 0.5, 0.9, 0.99, 1.0}) {
    const double alpha = dem::tsuji_damping_coefficient(e);
    const double arg = lmp::restitution_argument_for(alpha);
    EXPECT_NEAR(lmp::tsuji_polynomial(arg), alpha, 1e-12) << "e = " << e;
  }
  // The polynomial is a fit: at e = 0.5 it damps differently from the exact α, so the argument
  // is not e itself.
  EXPECT_GT(std::abs(lmp::restitution_argument_for(dem::tsuji_damping_coefficient(0.5)) - 0.5),
            1e-3);
  EXPECT_THROW(lmp::restitution_argument_for(2.0), std::invalid_argument);
}

TEST(LammpsMapping, HertzArgumentsReproduceOurEffectiveModuli) {
  dem::MaterialTable t(
      {{"glass", 1520, 6.47e10, 0.3, 0.45, 0.9}, {"steel", 7800, 2e11, 0.28, 0.3, 0.8}});
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) {
      const auto& p = t.pair(a, b);
      for (const auto& h : {lmp::pair_arguments(p), lmp::wall_arguments(p)}) {
        // LAMMPS: E* = E/(2(1 − ν²)) (pairs) or E/(2(1 − ν)) (walls); with ν = 0 both are E/2.
        EXPECT_EQ(h.poisson_ratio, 0.0);
        EXPECT_DOUBLE_EQ(h.youngs_modulus / 2.0, p.effective_modulus);
        EXPECT_DOUBLE_EQ(h.tangential_stiffness, 8.0 * p.effective_shear_modulus);
        EXPECT_EQ(h.friction, p.friction);
      }
    }
}

class Lammps : public ::testing::Test {
 protected:
  void SetUp() override {
    if (lmp::find_lmp().empty())
      GTEST_SKIP() << "lmp (Debian package lammps) is not on the PATH; scripts/install-deps "
                      "installs it";
    dir_ = std::filesystem::temp_directory_path() /
           ("gi-lammps-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }

  // Runs the scene in both engines; returns the worst |ΔF| over the run relative to the peak |F|
  // of track `k`, and fills the end velocities.
  double force_difference(const std::string& toml, int k, double* vz_ours = nullptr,
                          double* vz_lammps = nullptr) {
    const auto scene = dir_ / "scene.toml";
    std::ofstream(scene) << toml;
    const auto ours = run_tool(quoted(tool) + " " + quoted(scene) + " -q -o " + quoted(dir_ / "d"));
    EXPECT_EQ(ours.status, 0) << ours.err;
    const auto theirs = run_tool(quoted(tool) + " " + quoted(scene) + " -q --engine lammps -o " +
                                 quoted(dir_ / "l"));
    EXPECT_EQ(theirs.status, 0) << theirs.err;
    auto a = io::hdf5::open_read((dir_ / "d" / "particles.h5").string());
    auto b = io::hdf5::open_read((dir_ / "l" / "particles.h5").string());
    EXPECT_TRUE(a && b);
    if (!a || !b) return 1.0;
    EXPECT_EQ(io::hdf5::read_string_attribute(b, "engine"), "lammps");
    const std::string g = "tracks/" + std::to_string(k) + "/";
    std::size_t ra = 0, rb = 0, c = 0;
    const auto fa = io::hdf5::read_matrix(a, g + "force", ra, c);
    const auto fb = io::hdf5::read_matrix(b, g + "force", rb, c);
    const auto va = io::hdf5::read_matrix(a, g + "velocity", ra, c);
    const auto vb = io::hdf5::read_matrix(b, g + "velocity", rb, c);
    EXPECT_EQ(ra, rb) << "the same samples";
    const std::size_t n = std::min(ra, rb);
    double peak = 0.0, worst = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      double d2 = 0.0, p2 = 0.0;
      for (int j = 0; j < 3; ++j) {
        d2 += std::pow(fa[3 * i + j] - fb[3 * i + j], 2);
        p2 += fa[3 * i + j] * fa[3 * i + j];
      }
      peak = std::max(peak, std::sqrt(p2));
      worst = std::max(worst, std::sqrt(d2));
    }
    if (vz_ours) *vz_ours = va[3 * (n - 1) + 2];
    if (vz_lammps) *vz_lammps = vb[3 * (n - 1) + 2];
    EXPECT_GT(peak, 0.1) << "the particles must collide";
    return worst / peak;
  }
  std::filesystem::path dir_;
};

constexpr const char* kGlass = R"([materials.glass]
density = 1520.0
youngs_modulus = 6.47e10
poisson_ratio = 0.3
friction = 0.45
restitution = 0.5

[run]
t_max = 2e-5

[output]
trace_interval = 1e-8
)";

// A glass sphere thrown obliquely, spinning, onto the floor of a glass box.
constexpr const char* kWall = R"(
[container]
size = [0.02, 0.02]
material = "glass"

[[particles]]
position = [0.01, 0.01, 0.002001]
velocity = [0.3, 0.1, -0.5]
spin = [0.0, 20.0, 0.0]
radius = 2e-3
track = true
)";

TEST_F(Lammps, AnObliqueTwoSphereCollisionHasTheSameContactForceWithinATenthOfAPercent) {
  // Unequal spheres, glancing, with friction and damping (e = 0.5): normal, tangential and
  // damping forces all enter.
  const double worst = force_difference(std::string(kGlass) + R"(
[[particles]]
position = [0.0, 0.0, 0.0]
velocity = [0.5, 0.2, 0.0]
radius = 2e-3
track = true

[[particles]]
position = [0.0031634, 0.0015, 0.0]
velocity = [-0.5, 0.0, 0.1]
radius = 1.5e-3
track = true
)",
                                        0);
  std::printf("two spheres: worst |dF| / peak |F| = %.2e\n", worst);
  EXPECT_LT(worst, 1e-3);
}

TEST_F(Lammps, ASphereOnAWallHasTheSameNormalForceAndUndampedFriction) {
  const std::string wall = kWall;
  std::string normal = std::string(kGlass) + wall;  // μ = 0, e = 0.5: Hertz + Tsuji damping
  normal.replace(normal.find("friction = 0.45"), 15, "friction = 0.0");
  double vz_ours = 0, vz_lammps = 0;
  EXPECT_LT(force_difference(normal, 0, &vz_ours, &vz_lammps), 1e-3);
  EXPECT_NEAR(vz_lammps / vz_ours, 1.0, 1e-3) << "the same rebound";
  std::string sticking = std::string(kGlass) + wall;  // μ = 0.45, e = 1: Mindlin + Coulomb
  sticking.replace(sticking.find("restitution = 0.5"), 17, "restitution = 1.0");
  EXPECT_LT(force_difference(sticking, 0), 1e-3);
}

TEST_F(Lammps, ADampedSlidingWallContactAgreesUnderLammpsTruncationRule) {
  // Sliding with damping (e = 0.5, μ = 0.45) is where the two Coulomb truncations differ
  // (docs/lammps.md): under run.coulomb_truncation = "spring+damping" both engines apply
  // LAMMPS's rule and must agree; under ours they must not (else this test proves nothing).
  std::string scene = std::string(kGlass) + kWall;
  const double ours = force_difference(scene, 0);
  scene.replace(scene.find("[run]"), 5, "[run]\ncoulomb_truncation = \"spring+damping\"");
  const double same_rule = force_difference(scene, 0);
  std::printf("damped sliding on a wall: |dF|/peak %.2e (our rule), %.2e (LAMMPS's rule in both)\n",
              ours, same_rule);
  EXPECT_GT(ours, 1e-2);
  EXPECT_LT(same_rule, 1e-3);
}

}  // namespace
}  // namespace gi::testing

namespace gi::testing {
namespace {

TEST_F(Lammps, TheSmallBedImpactStopsAtTheSameDepthAndTimeInBothEngines) {
  // One bed (prepared by dem_run), one impact at 2 m/s in each engine, stopped when |v| stays
  // below 2% of v0 for 2 ms. The stricter default (0.1%) ends in a slow creep whose end moves by
  // tens of ms under any perturbation, in either engine: a 1e-9 change of v0 moved our t_stop
  // from 130 to 82 ms and the depth by 3% (docs/lammps.md), so no engine can be held to 10% there.
  const std::string common =
      " small -q --speeds 2 --set run.stop_ratio=0.02 -o " + quoted(dir_) + " -j 1";
  // Both from the bed's positions alone: the LAMMPS deck cannot carry our contact springs.
  const auto ours = run_tool(quoted(tool) + common + " --set run.restore_springs=false");
  ASSERT_EQ(ours.status, 0) << ours.err;
  const auto theirs = run_tool(quoted(tool) + common + " --engine lammps");
  ASSERT_EQ(theirs.status, 0) << theirs.err;
  auto a = io::hdf5::open_read((dir_ / "impact-v2.h5").string());
  auto b = io::hdf5::open_read((dir_ / "impact-v2-lammps.h5").string());
  ASSERT_TRUE(a && b);
  EXPECT_EQ(io::hdf5::read_string_attribute(a, "ended"), "rest");
  EXPECT_EQ(io::hdf5::read_string_attribute(b, "ended"), "rest");
  const double da = io::hdf5::read_double_attribute(a, "depth"),
               db = io::hdf5::read_double_attribute(b, "depth");
  const double ta = io::hdf5::read_double_attribute(a, "t_stop"),
               tb = io::hdf5::read_double_attribute(b, "t_stop");
  std::printf(
      "small bed at 2 m/s: depth %.3f mm (dem_run) vs %.3f mm (LAMMPS); t_stop %.1f vs %.1f ms\n",
      1e3 * da, 1e3 * db, 1e3 * ta, 1e3 * tb);
  EXPECT_GT(da, 5e-3) << "the projectile must penetrate";
  EXPECT_NEAR(db / da, 1.0, 0.03);
  EXPECT_NEAR(tb / ta, 1.0, 0.10);
  EXPECT_GT(io::hdf5::read_vector(b, "trace/t").size(), 100u);
  // ... and poncelet_fit reads LAMMPS's trace as it reads ours.
  const auto fit =
      run_tool(quoted(GI_PONCELET_FIT) + " --trace " + quoted(dir_ / "impact-v2-lammps.h5") +
               " -o " + quoted(dir_ / "m.json"));
  EXPECT_EQ(fit.status, 0) << fit.err;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "m.json"));
}

}  // namespace
}  // namespace gi::testing

namespace gi::testing {
namespace {

TEST(LammpsDecks, WithoutRunningTheDeckIsWrittenAndTheCommandPrinted) {
  // The route for a machine without lmp (or a cluster): --no-run writes the deck and prints how
  // to run it; this needs no LAMMPS at all.
  const auto dir =
      std::filesystem::temp_directory_path() / ("gi-lammps-norun-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto scene = dir / "pair.toml";
  std::ofstream(scene) << kGlass << kHeadOnPair;
  const auto r = run_tool(quoted(tool) + " " + quoted(scene) + " -q --engine lammps --no-run -o " +
                          quoted(dir));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("-in in.particles"), std::string::npos) << r.out;
  std::ifstream deck(dir / "lammps" / "in.particles");
  std::stringstream text;
  text << deck.rdbuf();
  for (const char* line : {"pair_style granular", "damping tsuji limit_damping",
                           "fix integrate all nve/sphere", "read_data particles.data"})
    EXPECT_NE(text.str().find(line), std::string::npos) << line;
  EXPECT_TRUE(std::filesystem::exists(dir / "lammps" / "particles.data"));
  EXPECT_FALSE(std::filesystem::exists(dir / "particles.h5")) << "nothing ran, nothing to read";
  std::filesystem::remove_all(dir);
}

TEST_F(Lammps, ADeckRunByHandIsReadBackWithImport) {
  const auto scene = dir_ / "pair.toml";
  std::ofstream(scene) << kGlass << kHeadOnPair;
  const std::string base =
      quoted(tool) + " " + quoted(scene) + " -q --engine lammps -o " + quoted(dir_);
  const auto written = run_tool(base + " --no-run");
  ASSERT_EQ(written.status, 0) << written.err;
  const auto at = written.out.find("cd '");
  ASSERT_NE(at, std::string::npos) << written.out;
  const std::string command = written.out.substr(at, written.out.find('\n', at) - at);
  ASSERT_EQ(std::system((command + " > /dev/null 2>&1").c_str()), 0) << command;  // "by hand"
  const auto read = run_tool(base + " --import");
  ASSERT_EQ(read.status, 0) << read.err;
  auto f = io::hdf5::open_read((dir_ / "particles.h5").string());
  ASSERT_TRUE(f);
  EXPECT_EQ(io::hdf5::read_string_attribute(f, "engine"), "lammps");
  EXPECT_GT(io::hdf5::read_vector(f, "tracks/0/t").size(), 100u);
}

}  // namespace
}  // namespace gi::testing
