// Stress: dem_run outside the comfortable range (impacts at 20 and 50 m/s, projectiles 0.3x
// and 8x the grains' density, μ = 0 and μ = 1, a bed of one layer). Each must either run to a
// physically sane end (automatic time step, the overlap and energy guards quiet) or stop with
// one clear line and exit status 3; none may explode silently. The checks are physical: the
// ball never passes the floor, gains no energy it was not given, and the depth orders with the
// projectile's density and the grains' friction as it must.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "src/io/hdf5_handle.hpp"
#include "src/model_io/trace_file.hpp"
#include "tests/tools/run_tool.hpp"
#include "tests/tools/temp_dir_test.hpp"

namespace gi::testing {
namespace {

const std::filesystem::path tool = GI_DEM_RUN;
constexpr double g = 9.81;

struct Impact {
  int status = -1;
  std::string err;
  double depth = 0.0, dt = 0.0, max_z = 0.0, max_energy_gain = 0.0;
  std::string ended;
};

class DemStress : public TempDirTest {
 protected:
  DemStress() : TempDirTest("dem-stress") {}

  // Prepares the small scene's bed (with extra settings) and returns its surface height.
  double prepare(const std::string& name, const std::string& settings = "") {
    const auto r = run_tool(quoted(tool) + " small --prepare-only -q -j 1 -o " +
                            quoted(dir_ / name) + " " + settings);
    EXPECT_EQ(r.status, 0) << r.err;
    auto bed = io::hdf5::open_read((dir_ / name / "bed.h5").string());
    return io::hdf5::read_double_attribute(bed, "height");
  }

  // One impact on a prepared bed, 20 ms at most; reads back what the physics checks need.
  Impact impact(const std::string& bed, const std::string& settings, double v0) {
    const auto out = dir_ / ("run-" + std::to_string(runs_++));
    const auto r = run_tool(quoted(tool) + " small -q -j 1 --bed " +
                            quoted(dir_ / bed / "bed.h5") + " -o " + quoted(out) +
                            " --set run.t_max=0.02 --speeds " + std::to_string(v0) + " " +
                            settings);
    Impact i;
    i.status = r.status;
    i.err = r.err;
    if (r.status != 0) return i;
    std::filesystem::path file;
    for (const auto& e : std::filesystem::directory_iterator(out))
      if (e.path().filename().string().rfind("impact-v", 0) == 0) file = e.path();
    EXPECT_FALSE(file.empty()) << r.out;
    if (file.empty()) return i;
    auto h5 = io::hdf5::open_read(file.string());
    i.depth = io::hdf5::read_double_attribute(h5, "depth");
    i.dt = io::hdf5::read_double_attribute(h5, "dt");
    i.ended = io::hdf5::read_string_attribute(h5, "ended");
    const auto trace = io::read_trace(file.string());
    for (std::size_t k = 0; k < trace.size(); ++k) {
      EXPECT_TRUE(std::isfinite(trace.z[k]) && std::isfinite(trace.v[k]) &&
                  std::isfinite(trace.F[k]))
          << "sample " << k;
      i.max_z = std::max(i.max_z, trace.z[k]);
      // Kinetic energy per unit mass may not exceed what the impact and the fall gave it.
      const double gain = 0.5 * trace.v[k] * trace.v[k] - 0.5 * v0 * v0 - g * trace.z[k];
      i.max_energy_gain = std::max(i.max_energy_gain, gain / (0.5 * v0 * v0));
    }
    return i;
  }

  int runs_ = 0;
};

void expect_sane(const Impact& i, double surface_height, const std::string& label) {
  if (i.status == 3) {  // a numerical guard fired: one clear line that says what and where
    EXPECT_NE(i.err.find("numerical failure at t = "), std::string::npos) << label << ": " << i.err;
    // ... and a diagnosis: a step to try, or why no step would help.
    EXPECT_TRUE(i.err.find("try dt <=") != std::string::npos ||
                i.err.find("is not the cause") != std::string::npos)
        << label << ": " << i.err;
    std::printf("%s: stopped: %s", label.c_str(), i.err.c_str());
    EXPECT_LE(std::count(i.err.begin(), i.err.end(), '\n'), 2) << label << ": " << i.err;
    return;
  }
  ASSERT_EQ(i.status, 0) << label << ": " << i.err;
  EXPECT_TRUE(i.ended == "rest" || i.ended == "t_max") << label << ": " << i.ended;
  EXPECT_TRUE(std::isfinite(i.depth)) << label;
  // The ball's lowest point starts at the surface: it cannot pass the floor below it (with a
  // grain's margin: the bed's height is a mean, and the grains under the ball may stand higher).
  EXPECT_LT(i.max_z, surface_height + 5e-3) << label;
  EXPECT_LT(i.max_energy_gain, 1e-3) << label;
}

TEST_F(DemStress, FastLightHeavySlipperyAndRoughImpactsRunSanely) {
  const double height = prepare("bed");
  const Impact base = impact("bed", "", 2.0);
  expect_sane(base, height, "2 m/s");

  // Faster: the automatic step shrinks as the Hertz contact time, v^(-1/5).
  const Impact v20 = impact("bed", "", 20.0), v50 = impact("bed", "", 50.0);
  expect_sane(v20, height, "20 m/s");
  expect_sane(v50, height, "50 m/s");
  if (v20.status == 0 && v50.status == 0) {
    EXPECT_NEAR(v50.dt / v20.dt, std::pow(50.0 / 20.0, -0.2), 0.03);
    EXPECT_LT(v20.dt, base.dt);
  }

  // The projectile's density, 0.3x and 8x the grains' (1520 kg/m^3): deeper when heavier.
  const Impact light = impact("bed", "--set materials.steel.density=456", 2.0);
  const Impact heavy = impact("bed", "--set materials.steel.density=12160", 2.0);
  expect_sane(light, height, "0.3x density");
  expect_sane(heavy, height, "8x density");
  EXPECT_LT(light.depth, base.depth);
  EXPECT_LT(base.depth, heavy.depth);

  // Friction between all surfaces, μ = 0 and μ = 1 (the bed settled at 0.45): friction
  // resists, so the ball goes less deep the rougher the grains.
  const Impact smooth =
      impact("bed", "--set materials.glass.friction=0 --set materials.steel.friction=0", 2.0);
  const Impact rough =
      impact("bed", "--set materials.glass.friction=1 --set materials.steel.friction=1", 2.0);
  expect_sane(smooth, height, "mu = 0");
  expect_sane(rough, height, "mu = 1");
  EXPECT_GT(smooth.depth, base.depth);
  EXPECT_LT(rough.depth, base.depth);
  std::printf("depth (mm): 2 m/s %.2f; 20, 50 m/s %.2f, %.2f; density 0.3x, 8x %.2f, %.2f; "
              "mu 0, 1 %.2f, %.2f; bed surface %.2f\n",
              1e3 * base.depth, 1e3 * v20.depth, 1e3 * v50.depth, 1e3 * light.depth,
              1e3 * heavy.depth, 1e3 * smooth.depth, 1e3 * rough.depth, 1e3 * height);
}

TEST_F(DemStress, ABedOfOneLayer) {
  // 100 grains cover the 4 cm floor about once: the ball meets the floor through one layer.
  // Spheres rolling on a flat floor have nothing to stop them (there is no rolling resistance),
  // so the layer is brought to rest by the background drag the paper presets use.
  const double height = prepare("layer", "--set bed.grains=100 --set bed.relax_damping=100");
  EXPECT_LT(height, 6e-3);  // one 3.2-4.8 mm grain high, not a pile
  for (double v0 : {2.0, 20.0}) {
    const Impact i = impact("layer", "", v0);
    expect_sane(i, height, "one layer, v0 = " + std::to_string(v0));
  }
}

}  // namespace
}  // namespace gi::testing
