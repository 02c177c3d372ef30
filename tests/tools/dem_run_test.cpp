// dem_run end to end on the `small` scene and on explicit-particle scenes, and whole-impact
// determinism across thread counts through the library.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "dem/impact_setup.hpp"
#include "dem/time_step.hpp"
#include "src/dem_run/bed.hpp"
#include "src/dem_run/impact.hpp"
#include "src/dem_run/scene.hpp"
#include "src/io/hdf5_handle.hpp"
#include "src/model_io/trace_file.hpp"
#include "tests/tools/run_tool.hpp"
#include "tests/tools/temp_dir_test.hpp"
#include "tests/tools/test_scenes.hpp"

namespace gi::testing {
namespace {

const std::filesystem::path tool = GI_DEM_RUN;

class DemRun : public TempDirTest {
 protected:
  DemRun() : TempDirTest("dem-run") {}
};

struct Outcome {
  double depth, t_stop, height, packing, coordination;
  std::size_t samples;
};

Outcome small_impact(const std::filesystem::path& dir, unsigned seed) {
  const auto r = run_tool(quoted(tool) + " small -q -o " + quoted(dir) +
                          " --set scene.seed=" + std::to_string(seed));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("impact-v2.h5"), std::string::npos) << r.out;
  Outcome o{};
  {
    auto bed = io::hdf5::open_read((dir / "bed.h5").string());
    EXPECT_TRUE(bed);
    o.height = io::hdf5::read_double_attribute(bed, "height");
    o.packing = io::hdf5::read_double_attribute(bed, "packing_fraction");
    o.coordination = io::hdf5::read_double_attribute(bed, "coordination_mean");
    std::size_t rows = 0, cols = 0;
    const auto x = io::hdf5::read_matrix(bed, "grains/position", rows, cols);
    const auto radius = io::hdf5::read_vector(bed, "grains/radius");
    EXPECT_EQ(rows, 800u);
    // The contact springs that hold the bed at rest, one per touching contact.
    const auto grain = io::hdf5::read_int_vector(bed, "springs/grain");
    const auto partner = io::hdf5::read_int_vector(bed, "springs/partner");
    std::size_t srows = 0, scols = 0;
    const auto shear = io::hdf5::read_matrix(bed, "springs/shear", srows, scols);
    EXPECT_GT(grain.size(), rows) << "a settled bed has more contacts than grains";
    EXPECT_EQ(partner.size(), grain.size());
    EXPECT_EQ(srows, grain.size());
    EXPECT_EQ(scols, 3u);
    double largest = 0.0;
    for (double s : shear) largest = std::max(largest, std::abs(s));
    EXPECT_GT(largest, 0.0) << "friction carries part of the load at rest";
    EXPECT_LT(largest, 1e-4) << "a spring is a micro-slip, far below a grain radius";
    for (std::size_t k = 0; k < rows; ++k) {  // inside the 4 cm box, above the floor
      EXPECT_GE(x[3 * k] - radius[k], -1e-6);
      EXPECT_LE(x[3 * k] + radius[k], 0.04 + 1e-6);
      EXPECT_GE(x[3 * k + 1] - radius[k], -1e-6);
      EXPECT_LE(x[3 * k + 1] + radius[k], 0.04 + 1e-6);
      EXPECT_GE(x[3 * k + 2] - radius[k], -1e-6);
    }
  }
  auto file = io::hdf5::open_read((dir / "impact-v2.h5").string());
  EXPECT_TRUE(file);
  o.depth = io::hdf5::read_double_attribute(file, "depth");
  o.t_stop = io::hdf5::read_double_attribute(file, "t_stop");
  EXPECT_EQ(io::hdf5::read_string_attribute(file, "ended"), "rest");
  // At rest it had halted: the first sample below the threshold while touching, at or before
  // t_stop, and the depth there within the ball's last creep of the final depth.
  EXPECT_TRUE(io::hdf5::has_attribute(file, "t_halt"));
  if (io::hdf5::has_attribute(file, "t_halt")) {
    EXPECT_GT(io::hdf5::read_double_attribute(file, "t_halt"), 0.0);
    EXPECT_LE(io::hdf5::read_double_attribute(file, "t_halt"), o.t_stop);
    EXPECT_NEAR(io::hdf5::read_double_attribute(file, "depth_halt"), o.depth, 0.1 * o.depth);
  }
  // The trace is what poncelet_fit reads.
  const fitting::Trace t = io::read_trace((dir / "impact-v2.h5").string());
  EXPECT_DOUBLE_EQ(t.v0, 2.0);
  EXPECT_GT(t.mass, 0.0);
  EXPECT_TRUE(t.has_speed());
  EXPECT_TRUE(t.has_force());
  o.samples = t.t.size();
  EXPECT_NEAR(t.v.front(), 2.0, 1e-12);
  EXPECT_LT(std::abs(t.v.back()), 2.0 * 1e-2 * 2.0);  // at rest: below the scene's 1e-2 v0 (x2)
  return o;
}

TEST_F(DemRun, SmallBedIsAtRestAndAnImpactStopsStablyUnderASeedChange) {
  const Outcome a = small_impact(dir_ / "seed1", 1);
  const Outcome b = small_impact(dir_ / "seed2", 2);
  for (const Outcome& o : {a, b}) {
    // A poured bed of 3.2-4.8 mm spheres: random loose to random close packing.
    EXPECT_GT(o.packing, 0.53);
    EXPECT_LT(o.packing, 0.66);
    EXPECT_GT(o.coordination, 3.0);
    EXPECT_LT(o.coordination, 7.0);
    EXPECT_GT(o.height, 0.02);
    EXPECT_LT(o.height, 0.045);
    EXPECT_TRUE(std::isfinite(o.depth) && o.depth > 5e-4);
    EXPECT_TRUE(std::isfinite(o.t_stop) && o.t_stop > 1e-3);
  }
  // Another seed is another bed: the depth and the stopping time move, but not by much (seeds 1
  // and 2 measured 18.3 and 15.2 mm, 16.7 and 16.1 mm with sleeping on; a light glass ball, whose
  // depth hinges on single grains, gave 1.2 to 5.8 mm and fails this). t_stop is taken at the
  // scene's stop_ratio of 1e-2: at 1e-3 the seeds gave 130 and 71 ms, inside the scatter that a
  // 1e-9 change of v0 alone produces (data/scenes/small.toml).
  EXPECT_NEAR(b.depth / a.depth, 1.0, 0.25) << a.depth << " vs " << b.depth;
  EXPECT_NEAR(b.t_stop / a.t_stop, 1.0, 0.3) << a.t_stop << " vs " << b.t_stop;
  std::printf("seeds 1, 2: depth %.2f, %.2f mm; t_stop %.1f, %.1f ms\n", 1e3 * a.depth,
              1e3 * b.depth, 1e3 * a.t_stop, 1e3 * b.t_stop);
}

TEST_F(DemRun, LogEveryWritesPlainProgressLinesWhenStderrIsAFile) {
  // run_tool captures stderr in a file: no terminal, so no progress line unless asked for one.
  // The impact reports its progress every 0.5 s of wall time: 30 ms simulated (~200 000 steps)
  // last longer than that on any machine.
  const std::string common =
      quoted(tool) + " small --set bed.grains=300 --set run.t_max=0.03 -j 1 -o " + quoted(dir_);
  const auto silent = run_tool(common);
  ASSERT_EQ(silent.status, 0) << silent.err;
  EXPECT_EQ(silent.err.find("[v0 = 2 m/s] t ="), std::string::npos) << silent.err;
  EXPECT_EQ(silent.err.find("bed: deposition"), std::string::npos) << silent.err;
  std::filesystem::remove(dir_ / "impact-v2.h5");
  std::filesystem::remove(dir_ / "bed.h5");  // the bed's preparation reports its stages too
  const auto logged = run_tool(common + " --log-every 1e-9");
  ASSERT_EQ(logged.status, 0) << logged.err;
  EXPECT_NE(logged.err.find("[v0 = 2 m/s] t ="), std::string::npos) << logged.err;
  EXPECT_NE(logged.err.find("bed: deposition"), std::string::npos) << logged.err;
  EXPECT_EQ(logged.err.find('\r'), std::string::npos) << "plain lines, no carriage returns";
  EXPECT_EQ(logged.err.find("\033["), std::string::npos) << "no terminal escapes";
}

// The rows of a --plan table: v0 -> (dt, steps to t_max, seconds per step; 0 when "–").
struct PlanRow {
  double dt = 0.0;
  long steps = 0;
  double seconds_per_step = 0.0;
};
std::map<double, PlanRow> plan_rows(const std::string& out) {
  std::map<double, PlanRow> rows;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    double v0 = 0.0, dt = 0.0;
    long steps = 0;
    char rest[64] = {};
    if (std::sscanf(line.c_str(), "| %lf | %lf (%*[^)]) | %ld | %63[^|]", &v0, &dt, &steps, rest) !=
        4)
      continue;
    rows[v0] = {dt, steps, std::atof(rest)};  // "–" reads as 0
  }
  return rows;
}

TEST_F(DemRun, PlanGivesTheHertzStepAndTheMeasuredCostWithoutWritingAnything) {
  const std::string common = quoted(tool) + " small --set bed.grains=300 --speeds 1,4 -j 1 -o ";
  // No bed yet: the step from the scene's grain sizes, nothing prepared, nothing written.
  const auto first = run_tool(common + quoted(dir_ / "plan") + " --plan");
  ASSERT_EQ(first.status, 0) << first.err;
  EXPECT_NE(first.out.find("no bed yet"), std::string::npos) << first.out;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "plan")) << "--plan writes nothing";
  auto rows = plan_rows(first.out);
  ASSERT_EQ(rows.size(), 2u) << first.out;
  // The automatic step is the Hertz contact time over 50: t_c ∝ v^(-1/5), so the steps to the
  // same t_max go as v^(1/5) (both well below the Rayleigh cap at these speeds).
  EXPECT_NEAR(static_cast<double>(rows[4.0].steps) / static_cast<double>(rows[1.0].steps),
              std::pow(4.0, 0.2), 1e-5);
  EXPECT_EQ(rows[1.0].seconds_per_step, 0.0) << "no bed: nothing probed";
  // With the bed: each step's cost measured, and the step the impact then takes.
  ASSERT_EQ(run_tool(common + quoted(dir_ / "plan") + " -q --prepare-only").status, 0);
  const auto second = run_tool(common + quoted(dir_ / "plan") + " --plan --probe-steps 20");
  ASSERT_EQ(second.status, 0) << second.err;
  rows = plan_rows(second.out);
  ASSERT_EQ(rows.size(), 2u) << second.out;
  for (const auto& [v0, row] : rows) {
    EXPECT_GT(row.seconds_per_step, 0.0) << v0;
    EXPECT_TRUE(std::isfinite(row.seconds_per_step)) << v0;
  }
  EXPECT_FALSE(std::filesystem::exists(dir_ / "plan" / "impact-v1.h5"));
  const auto run = run_tool(common + quoted(dir_ / "plan") + " -q --speeds 1 --set run.t_max=2e-4");
  ASSERT_EQ(run.status, 0) << run.err;
  auto file = io::hdf5::open_read((dir_ / "plan" / "impact-v1.h5").string());
  ASSERT_TRUE(file);
  EXPECT_NEAR(io::hdf5::read_double_attribute(file, "dt") / rows[1.0].dt, 1.0, 5e-3)
      << "the plan's step (3 digits) is the impact's";
  // Bad input is refused before any plan: one line, exit 2.
  const auto bad = run_tool(quoted(tool) + " small --plan --speeds 0");
  EXPECT_EQ(bad.status, 2) << bad.err;
  EXPECT_NE(bad.err.find("expected impact speeds in (0, 1e3] m/s"), std::string::npos) << bad.err;
}

// --profile fast sets its keys, says so, and every impact file records the profile and the
// softening that impact ran at: E / 30 where a struck grain stays under 3 % overlap, less above.
TEST_F(DemRun, TheFastProfileIsRecordedWithEachImpactsSoftening) {
  const std::string common = quoted(tool) + " small --set bed.grains=300 -j 1 -o " +
                             quoted(dir_ / "fast") + " --set run.t_max=1e-4";
  ASSERT_EQ(run_tool(common + " -q --prepare-only").status, 0);
  const dem_run::Scene scene = dem_run::load_scene("small", {"bed.grains=300"}, "fast");
  ASSERT_DOUBLE_EQ(scene.impact_softening(1.0), 30.0);
  ASSERT_LT(scene.impact_softening(20.0), 30.0);
  const auto r = run_tool(common + " --profile fast --speeds 1,20");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("profile fast"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("v0 = 20 m/s: E / "), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("v0 = 1 m/s: E / "), std::string::npos) << r.err;
  for (double v0 : {1.0, 20.0}) {
    auto file = io::hdf5::open_read(
        (dir_ / "fast" / ("impact-v" + std::to_string(static_cast<int>(v0)) + ".h5")).string());
    ASSERT_TRUE(file) << v0;
    EXPECT_EQ(io::hdf5::read_string_attribute(file, "profile"), "fast");
    EXPECT_DOUBLE_EQ(io::hdf5::read_double_attribute(file, "softening"),
                     scene.impact_softening(v0));
  }
  // The ball starts on the highest grain under it: its lowest point there, against the bed's mean
  // surface, is what the impact file records.
  const dem_run::Bed bed = dem_run::read_bed((dir_ / "fast" / "bed.h5").string());
  const double radius = 0.5 * scene.projectile.diameter;
  const double start = dem::contact_height(bed.grains, 0.5 * scene.box_x, 0.5 * scene.box_y,
                                           radius) - radius;
  auto first = io::hdf5::open_read((dir_ / "fast" / "impact-v1.h5").string());
  ASSERT_TRUE(first);
  EXPECT_DOUBLE_EQ(io::hdf5::read_double_attribute(first, "contact_above_surface"),
                   start - io::hdf5::read_double_attribute(first, "bed_height"));
  // Without a profile: "none", and the scene's softening (1).
  const auto none = run_tool(quoted(tool) + " small --set bed.grains=300 -j 1 -q --speeds 1 " +
                             "--set run.t_max=1e-4 --bed " + quoted(dir_ / "fast" / "bed.h5") +
                             " -o " + quoted(dir_ / "plain"));
  ASSERT_EQ(none.status, 0) << none.err;
  auto plain = io::hdf5::open_read((dir_ / "plain" / "impact-v1.h5").string());
  ASSERT_TRUE(plain);
  EXPECT_EQ(io::hdf5::read_string_attribute(plain, "profile"), "none");
  EXPECT_DOUBLE_EQ(io::hdf5::read_double_attribute(plain, "softening"), 1.0);
}

TEST_F(DemRun, ABedWhoseSpringsDoNotBelongToItsGrainsIsRejectedWithTheFileAndKey) {
  const dem_run::Scene scene = dem_run::load_scene("small", {"bed.grains=300"});
  const dem_run::Bed bed = dem_run::prepare_bed(scene, 1, {});
  ASSERT_TRUE(bed.has_springs);
  ASSERT_FALSE(bed.springs.empty());
  auto farthest = [&](std::uint32_t a) {  // the grain farthest from grain a
    std::uint32_t best = a;
    double d2 = 0.0;
    for (std::uint32_t j = 0; j < bed.grains.size(); ++j) {
      const double e = dem::norm2(bed.grains[j].position - bed.grains[a].position);
      if (e > d2) d2 = e, best = j;
    }
    return best;
  };
  struct Case {
    std::int64_t partner;
    const char* says;
  };
  const std::uint32_t a = bed.springs.front().a;
  for (const Case& c : {Case{farthest(a), "a grain touching grain"}, Case{99999, "[0, 300)"}}) {
    dem_run::Bed bad = bed;
    bad.springs.front().partner = c.partner;
    const auto file = dir_ / "bad-bed.h5";
    dem_run::write_bed(file.string(), bad, scene);
    const auto r = run_tool(quoted(tool) + " small -q --set bed.grains=300 --bed " + quoted(file) +
                            " -o " + quoted(dir_ / "out"));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("bad-bed.h5: springs/partner = " + std::to_string(c.partner)),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir_ / "out" / "impact-v2.h5"));
  }
}

// A bed settled by a soft-contact engine presses its outer grains into the walls by a small
// elastic overlap (2e-5 of the radius in ../shared/data/s1-bed.txt); such a bed imports, while a
// grain half outside the box is refused with the file, the key and the value.
TEST_F(DemRun, ATextBedImportsWithGrainsPressedIntoTheWallsButNotWithGrainsOutside) {
  auto write = [&](const char* name, double x) {
    const auto file = dir_ / name;
    std::ofstream out(file);
    out.precision(17);
    out << x << " 0.02 0.002 0.002\n"     // against the wall x = 0 (x = r) or beyond it
        << "0.02 0.02 0.0019999 0.002\n"  // pressed 1e-7 m into the floor
        << "0.02 0.038 0.002 0.002\n";    // against the wall y = 0.04
    return file;
  };
  const auto pressed = write("pressed.txt", 0.002 - 2e-8);
  auto r = run_tool(quoted(tool) + " small -q --prepare-only --bed " + quoted(pressed) + " -o " +
                    quoted(dir_ / "ok"));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("bed: 3 grains (imported from"), std::string::npos) << r.out;
  const auto outside = write("outside.txt", 0.001);
  r = run_tool(quoted(tool) + " small -q --prepare-only --bed " + quoted(outside) + " -o " +
               quoted(dir_ / "bad"));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("outside.txt: grain 0 = (0.001, 0.02, 0.002) radius 0.002"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("inside the scene's container"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("bed: 3 grains"), std::string::npos) << r.out;
}

TEST_F(DemRun, ExplicitParticlesReproduceAHertzCollision) {
  const auto scene = dir_ / "pair.toml";
  std::ofstream(scene) << R"([materials.glass]
density = 1520.0
youngs_modulus = 6.47e10
poisson_ratio = 0.3
friction = 0.0
restitution = 1.0

[run]
t_max = 2e-5

[output]
trace_interval = 1e-8
)" << kHeadOnPair;
  const auto r = run_tool(quoted(tool) + " " + quoted(scene) + " -q -o " + quoted(dir_));
  ASSERT_EQ(r.status, 0) << r.err;
  auto file = io::hdf5::open_read((dir_ / "particles.h5").string());
  ASSERT_TRUE(file);
  const auto t = io::hdf5::read_vector(file, "tracks/0/t");
  std::size_t rows = 0, cols = 0;
  const auto x0 = io::hdf5::read_matrix(file, "tracks/0/position", rows, cols);
  const auto x1 = io::hdf5::read_matrix(file, "tracks/1/position", rows, cols);
  const auto v0 = io::hdf5::read_matrix(file, "tracks/0/velocity", rows, cols);
  ASSERT_EQ(rows, t.size());
  double start = -1, end = -1, max_overlap = 0;
  for (std::size_t k = 1; k < rows; ++k) {
    const double ov = 4e-3 - (x1[3 * k] - x0[3 * k]), prev = 4e-3 - (x1[3 * k - 3] - x0[3 * k - 3]);
    max_overlap = std::max(max_overlap, ov);
    if (start < 0 && ov > 0) start = t[k - 1] + (t[k] - t[k - 1]) * (-prev) / (ov - prev);
    if (start >= 0 && end < 0 && ov <= 0) end = t[k - 1] + (t[k] - t[k - 1]) * prev / (prev - ov);
  }
  ASSERT_GT(end, start);
  const double m = 1520.0 * 4.0 / 3.0 * M_PI * 8e-9, meff = 0.5 * m, reff = 1e-3;
  const double estar = 6.47e10 / (2.0 * (1.0 - 0.09));
  EXPECT_NEAR((end - start) / dem::hertz_contact_time(meff, reff, estar, 1.0), 1.0, 0.01);
  EXPECT_NEAR(max_overlap / dem::hertz_max_overlap(meff, reff, estar, 1.0), 1.0, 0.01);
  EXPECT_NEAR(v0[3 * (rows - 1)], -0.5, 0.005);  // elastic: the velocities swap
}

TEST(ThreadsDemRunLibrary, AWholeImpactIsBitwiseIdenticalOnOneAndTwoThreads) {
  dem_run::Scene scene = dem_run::load_scene(
      "small", {"bed.grains=300", "run.min_particles_per_thread=1", "run.t_max=0.003"});
  const dem_run::Bed bed = dem_run::prepare_bed(scene, 1, {});
  const dem_run::ImpactResult one = dem_run::run_impact(scene, bed.grains, bed.springs, 2.0, 1, {});
  const dem_run::ImpactResult two = dem_run::run_impact(scene, bed.grains, bed.springs, 2.0, 2, {});
  ASSERT_EQ(one.t.size(), two.t.size());
  EXPECT_EQ(one.z, two.z);
  EXPECT_EQ(one.v, two.v);
  EXPECT_EQ(one.F, two.F);
  EXPECT_GT(one.z.back(), 1e-4);

  // The adaptive step: the same bits on both thread counts too, and samples on the trace grid.
  scene.run.adaptive_dt = true;
  const dem_run::ImpactResult a1 = dem_run::run_impact(scene, bed.grains, bed.springs, 2.0, 1, {});
  const dem_run::ImpactResult a2 = dem_run::run_impact(scene, bed.grains, bed.springs, 2.0, 2, {});
  EXPECT_EQ(a1.z, a2.z);
  EXPECT_EQ(a1.F, a2.F);
  EXPECT_EQ(a1.dt_mode, "adaptive");
  EXPECT_LE(a1.dt_min, a1.dt);
  EXPECT_LE(a1.dt, a1.dt_max);
  for (std::size_t k = 0; k < a1.t.size(); ++k)
    ASSERT_EQ(a1.t[k], static_cast<double>(k) * scene.output.trace_interval) << k;
  EXPECT_NEAR(a1.z.back() / one.z.back(), 1.0, 0.05);
}

// run.after_halt ends a ball that halted but is not at rest: it only cuts the trace (the same
// bits up to there as a run without it), t_stop and the depth are the halt's. On this 300-grain
// bed the 2 m/s ball halts (|v| < 1e-2 v0 while touching) near 18 ms and speeds up again.
TEST(ThreadsDemRunLibrary, AfterHaltCutsTheTraceOfAHaltedBallAtItsHalt) {
  dem_run::Scene scene =
      dem_run::load_scene("small", {"bed.grains=300", "run.t_max=0.03", "run.after_halt=2e-3"});
  const dem_run::Bed bed = dem_run::prepare_bed(scene, 2, {});
  const dem_run::ImpactResult cut = dem_run::run_impact(scene, bed.grains, bed.springs, 2.0, 2, {});
  scene.run.after_halt = 0.0;
  const dem_run::ImpactResult full =
      dem_run::run_impact(scene, bed.grains, bed.springs, 2.0, 2, {});
  ASSERT_EQ(cut.ended, "halted") << "t_halt " << cut.t_halt << ", t_stop " << cut.t_stop;
  EXPECT_NE(full.ended, "halted");
  EXPECT_GT(cut.t_halt, 0.0);
  EXPECT_EQ(cut.t_stop, cut.t_halt);
  EXPECT_EQ(cut.depth, cut.depth_halt);
  EXPECT_EQ(full.t_halt, cut.t_halt);  // the same halt with or without the rule
  const double after = cut.t.back() - cut.t_halt;
  EXPECT_GE(after, 2e-3);
  EXPECT_LT(after, 2e-3 + 1.5 * scene.output.trace_interval);
  ASSERT_LT(cut.t.size(), full.t.size());
  for (std::size_t k = 0; k < cut.t.size(); ++k) {
    ASSERT_EQ(cut.z[k], full.z[k]) << k;
    ASSERT_EQ(cut.v[k], full.v[k]) << k;
  }
}

}  // namespace
}  // namespace gi::testing

namespace gi::testing {
namespace {

class ThreadsDemRun : public DemRun {};

TEST_F(ThreadsDemRun, AnInterruptedAndResumedImpactEqualsAnUninterruptedOne) {
  for (const std::string step : {"", " --set 'run.dt=\"adaptive\"'"}) {
    SCOPED_TRACE("step:" + step);
    std::filesystem::remove_all(dir_ / "a");
    std::filesystem::remove_all(dir_ / "b");
    const std::string common =
        " small -q --set bed.grains=300 --set run.t_max=0.004 --set "
        "run.min_particles_per_thread=1" +
        step;
    const auto straight = run_tool(quoted(tool) + common + " -j 1 -o " + quoted(dir_ / "a"));
    ASSERT_EQ(straight.status, 0) << straight.err;
    // Same bed for the interrupted run on two threads; stop at 1.5 ms, then resume on one.
    std::filesystem::create_directories(dir_ / "b");
    std::filesystem::copy_file(dir_ / "a" / "bed.h5", dir_ / "b" / "bed.h5");
    const auto first =
        run_tool(quoted(tool) + common + " -j 2 --stop-at 0.0015 -o " + quoted(dir_ / "b"));
    ASSERT_EQ(first.status, 0) << first.err;
    EXPECT_NE(first.out.find("interrupted"), std::string::npos) << first.out;
    EXPECT_FALSE(std::filesystem::exists(dir_ / "b" / "impact-v2.h5"))
        << "no file that looks finished";
    ASSERT_TRUE(std::filesystem::exists(dir_ / "b" / "impact-v2.checkpoint"));
    const auto second = run_tool(quoted(tool) + common + " --resume -j 1 -o " + quoted(dir_ / "b"));
    ASSERT_EQ(second.status, 0) << second.err;
    // It resumed from a checkpoint and ended at t_max short of rest: the checkpoint is kept
    // for an extension (the next test), and the row says so.
    EXPECT_TRUE(std::filesystem::exists(dir_ / "b" / "impact-v2.checkpoint"));
    EXPECT_NE(second.out.find("not at rest"), std::string::npos) << second.out;
    EXPECT_FALSE(std::filesystem::exists(dir_ / "a" / "impact-v2.checkpoint"))
        << "a short run that never checkpointed leaves nothing behind";
    auto fa = io::hdf5::open_read((dir_ / "a" / "impact-v2.h5").string());
    auto fb = io::hdf5::open_read((dir_ / "b" / "impact-v2.h5").string());
    ASSERT_TRUE(fa && fb);
    for (const char* name : {"trace/t", "trace/z", "trace/v", "trace/F", "trace/contacts"})
      EXPECT_EQ(io::hdf5::read_vector(fa, name), io::hdf5::read_vector(fb, name)) << name;
    EXPECT_EQ(io::hdf5::read_double_attribute(fa, "depth"),
              io::hdf5::read_double_attribute(fb, "depth"));
    EXPECT_EQ(io::hdf5::read_double_attribute(fa, "steps"),
              io::hdf5::read_double_attribute(fb, "steps"));
  }
}

// A long run that ends at t_max short of rest keeps its checkpoint: --resume with a larger
// run.t_max extends it to the same bits as a run given that t_max from the start. A SIGTERM
// (a job limit, or Ctrl-C's SIGINT) checkpoints the running impact, writes no trace file and
// exits with 128 + the signal; --resume continues it to the same bits.
TEST_F(ThreadsDemRun, AnImpactEndedAtTMaxExtendsAndASignalledOneResumes) {
  const std::string common =
      " small -q --set bed.grains=300 --set run.min_particles_per_thread=1 -j 1";
  const auto straight =
      run_tool(quoted(tool) + common + " --set run.t_max=0.006 -o " + quoted(dir_ / "a"));
  ASSERT_EQ(straight.status, 0) << straight.err;
  ASSERT_NE(straight.out.find("t_max"), std::string::npos) << "still moving at 6 ms";
  std::filesystem::create_directories(dir_ / "b");
  std::filesystem::copy_file(dir_ / "a" / "bed.h5", dir_ / "b" / "bed.h5");
  const std::string b = " -o " + quoted(dir_ / "b");
  ASSERT_EQ(run_tool(quoted(tool) + common + " --set run.t_max=0.004 --stop-at 0.001" + b).status,
            0);
  const auto short_run = run_tool(quoted(tool) + common + " --set run.t_max=0.004 --resume" + b);
  ASSERT_EQ(short_run.status, 0) << short_run.err;
  ASSERT_TRUE(std::filesystem::exists(dir_ / "b" / "impact-v2.checkpoint"));
  const auto extended = run_tool(quoted(tool) + common + " --set run.t_max=0.006 --resume" + b);
  ASSERT_EQ(extended.status, 0) << extended.err;
  auto same_trace = [&](const std::filesystem::path& x, const std::filesystem::path& y) {
    auto fx = io::hdf5::open_read(x.string());
    auto fy = io::hdf5::open_read(y.string());
    ASSERT_TRUE(fx && fy);
    for (const char* name : {"trace/t", "trace/z", "trace/v", "trace/F", "trace/contacts"})
      EXPECT_EQ(io::hdf5::read_vector(fx, name), io::hdf5::read_vector(fy, name)) << name;
    EXPECT_EQ(io::hdf5::read_double_attribute(fx, "steps"),
              io::hdf5::read_double_attribute(fy, "steps"));
  };
  same_trace(dir_ / "a" / "impact-v2.h5", dir_ / "b" / "impact-v2.h5");

  // The signal: a run to 40 ms (several seconds) stopped after half a second of impact.
  std::filesystem::create_directories(dir_ / "c");
  std::filesystem::copy_file(dir_ / "a" / "bed.h5", dir_ / "c" / "bed.h5");
  const std::string c = common + " --set run.t_max=0.04 -o " + quoted(dir_ / "c");
  {
    std::ofstream script(dir_ / "signal.sh");
    script << quoted(tool) << c << " & p=$!\nsleep 0.5\nkill -TERM $p\nwait $p\n";
  }
  const auto signalled = run_tool("sh " + quoted(dir_ / "signal.sh"));
  ASSERT_EQ(signalled.status, 128 + 15) << signalled.out << signalled.err;
  EXPECT_NE(signalled.err.find("stopped by signal 15"), std::string::npos) << signalled.err;
  EXPECT_NE(signalled.out.find("interrupted"), std::string::npos) << signalled.out;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "c" / "impact-v2.h5"));
  ASSERT_TRUE(std::filesystem::exists(dir_ / "c" / "impact-v2.checkpoint"));
  ASSERT_EQ(run_tool(quoted(tool) + c + " --resume").status, 0);
  std::filesystem::create_directories(dir_ / "d");
  std::filesystem::copy_file(dir_ / "a" / "bed.h5", dir_ / "d" / "bed.h5");
  ASSERT_EQ(
      run_tool(quoted(tool) + common + " --set run.t_max=0.04 -o " + quoted(dir_ / "d")).status, 0);
  same_trace(dir_ / "c" / "impact-v2.h5", dir_ / "d" / "impact-v2.h5");
}

}  // namespace
}  // namespace gi::testing
