// The reference results committed under data/reference/ (written by scripts/paper_report.py
// --reference): every downsampled DEM trace must obey Newton's law for the projectile,
// ∫ F dt = m g T - m (v(T) - v0) (F the bed's force, positive when it resists), must be
// readable by poncelet_fit's reader with the metadata it carries, and must end where the
// impact's recorded depth says.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "src/model_io/trace_file.hpp"

namespace {

const std::filesystem::path reference = std::filesystem::path(GI_DATA_DIR) / "reference";

struct Blocks {
  std::map<std::string, double> meta;
  std::vector<double> t, z, v, F, duration;
};

Blocks read_blocks(const std::filesystem::path& path) {
  Blocks b;
  std::ifstream in(path);
  std::string line;
  bool header = false;
  while (std::getline(in, line)) {
    if (line.rfind("#", 0) == 0) {
      const auto eq = line.find('=');
      if (eq != std::string::npos) {
        try {
          b.meta[line.substr(2, eq - 2)] = std::stod(line.substr(eq + 1));
        } catch (const std::exception&) {  // a text value (source=...)
        }
      }
      continue;
    }
    if (!header) {
      EXPECT_EQ(line, "t,z,v,F,F_avg,duration") << path;
      header = true;
      continue;
    }
    std::stringstream cells(line);
    std::string c;
    std::vector<double> row;
    while (std::getline(cells, c, ',')) row.push_back(std::stod(c));
    EXPECT_EQ(row.size(), 6u) << path;
    if (row.size() != 6) continue;
    b.t.push_back(row[0]), b.z.push_back(row[1]), b.v.push_back(row[2]), b.F.push_back(row[3]);
    b.duration.push_back(row[5]);
  }
  return b;
}

std::vector<std::filesystem::path> reference_traces() {
  std::vector<std::filesystem::path> out;
  if (!std::filesystem::exists(reference)) return out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(reference))
    if (e.path().extension() == ".csv" && e.path().parent_path().filename() == "traces" &&
        !e.path().stem().string().ends_with("-chains"))  // the force chains, not a trace
      out.push_back(e.path());
  return out;
}

TEST(ReferenceData, ThereAreTracesToCheck) { EXPECT_GE(reference_traces().size(), 7u); }

TEST(ReferenceData, EveryTraceObeysNewtonsLawForTheProjectile) {
  for (const auto& path : reference_traces()) {
    const Blocks b = read_blocks(path);
    ASSERT_GT(b.t.size(), 10u) << path;
    const double m = b.meta.at("mass"), v0 = b.meta.at("v0"), g = b.meta.at("g");
    double impulse = 0.0, T = 0.0;
    for (std::size_t k = 0; k < b.t.size(); ++k) impulse += b.F[k] * b.duration[k], T += b.duration[k];
    const double expected = m * g * T - m * (b.v.back() - v0);
    EXPECT_NEAR(impulse, expected, 0.01 * (m * v0 + m * g * T))
        << path.filename() << ": ∫F dt = " << impulse << " N s, m g T - m Δv = " << expected;
  }
}

TEST(ReferenceData, EveryTraceReadsAsAFitInputAndEndsAtItsDepth) {
  for (const auto& path : reference_traces()) {
    const auto trace = gi::io::read_trace_csv(path.string());
    const Blocks b = read_blocks(path);
    EXPECT_DOUBLE_EQ(trace.mass, b.meta.at("mass")) << path;
    EXPECT_DOUBLE_EQ(trace.v0, b.meta.at("v0")) << path;
    EXPECT_TRUE(trace.has_speed() && trace.has_force()) << path;
    // The recorded depth is z where the rest began (or the halt, for a run ended "halted"); the
    // trace ends at rest (or at t_max, or after_halt after the halt) there, a little deeper (the
    // last block's mean, after creep) or a little shallower (a halted ball the bed lifts).
    EXPECT_NEAR(trace.z.back(), b.meta.at("depth"), 0.05 * b.meta.at("depth")) << path;
  }
}

}  // namespace
