// poncelet_fit end to end: synthetic traces written as CSV and HDF5, the model file it writes
// read back by predict_depth, and every bad-input case in data/traces/invalid/.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fitting/model_family.hpp"
#include "fitting/synthetic_trace.hpp"
#include "models/depth_space_solver.hpp"
#include "models/form_registry.hpp"
#include "src/model_io/trace_file.hpp"
#include "tests/tools/run_tool.hpp"
#include "tests/tools/temp_dir_test.hpp"

namespace gi::testing {
namespace {

const std::filesystem::path fit_tool = GI_PONCELET_FIT;
const std::filesystem::path predict_tool = GI_PREDICT_DEPTH;
const std::filesystem::path data = GI_DATA_DIR;

class PonceletFit : public TempDirTest {
 protected:
  PonceletFit() : TempDirTest("fit") {}
};

const std::vector<double> truth = {1.6, 0.55, 0.012, 60.0};  // two-regime h, linear f

fitting::Trace trace(double v0) {
  const auto model = fitting::ModelFamily("two-regime", "linear").model(truth, 0.0509, 9.81);
  return fitting::synthesize_trace(
      model, v0, {.samples = 800, .noise_z = 2e-5, .noise_v = 2e-3, .noise_F = 5e-3, .seed = 21});
}

TEST_F(PonceletFit, FitsHdf5AndCsvTracesAndPredictDepthReadsTheResult) {
  io::write_trace_hdf5((dir_ / "v2.h5").string(), trace(2.0));
  io::write_trace_csv((dir_ / "v4.csv").string(), trace(4.0));
  const auto model = dir_ / "model.json";
  const auto r =
      run_tool(quoted(fit_tool) + " " + quoted(dir_ / "v2.h5") + " " + quoted(dir_ / "v4.csv") +
               " -o " + quoted(model) + " --plot " + quoted(dir_ / "figures") + " -q");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("two-regime + linear"), std::string::npos);
  std::ifstream in(model);
  const auto doc = nlohmann::json::parse(in);
  EXPECT_EQ(doc["fit"]["best"], "two-regime + linear");
  EXPECT_EQ(doc["candidates"].size(), 8u);
  const auto& h = doc["model"]["h"];
  EXPECT_NEAR(h["h1"].get<double>(), 1.6, 0.016);
  EXPECT_NEAR(h["z_s"].get<double>(), 0.012, 1.2e-4);
  EXPECT_NEAR(doc["model"]["f"]["k"].get<double>(), 60.0, 0.6);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "figures" / "fit-v2-z-t.svg"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "figures" / "fit-v4-F-v.svg"));

  // The file is a model file: predict_depth reads it unchanged and agrees with the truth.
  const auto p = run_tool(quoted(predict_tool) + " " + quoted(model) + " --v0 3");
  ASSERT_EQ(p.status, 0) << p.err;
  const auto exact = models::DepthSpaceSolver().solve(
      fitting::ModelFamily("two-regime", "linear").model(truth, 0.0509, 9.81), 3.0);
  std::istringstream rows(p.out);
  std::string header, row;
  std::getline(rows, header);
  std::getline(rows, row);
  const double depth = std::stod(row.substr(row.find(',') + 1));
  EXPECT_NEAR(depth, exact.depth, 0.005 * exact.depth);
}

TEST_F(PonceletFit, EachGivesAPerSpeedSweep) {
  io::write_trace_csv((dir_ / "a.csv").string(), trace(2.0));
  io::write_trace_csv((dir_ / "b.csv").string(), trace(4.0));
  const auto r = run_tool(quoted(fit_tool) + " " + quoted(dir_ / "a.csv") + " " +
                          quoted(dir_ / "b.csv") + " --each --h two-regime --f linear -q");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("Per-speed fits of two-regime + linear"), std::string::npos);
}

// Scripts loop over the forms through --list-forms: every registered form must be listed once,
// with its kind, and only the f that is identically zero may be marked as unable to stop.
TEST(PonceletFitListForms, ListsEveryRegisteredFormAndWhetherItCanStop) {
  const auto r = run_tool(quoted(fit_tool) + " --list-forms");
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "kind\tform\tstops\tparameters\tequation");
  std::vector<std::vector<std::string>> rows;
  while (std::getline(lines, line)) {
    std::vector<std::string> cells;
    std::istringstream cell(line);
    for (std::string c; std::getline(cell, c, '\t');) cells.push_back(c);
    ASSERT_EQ(cells.size(), 5u) << line;
    rows.push_back(cells);
  }
  auto find = [&](const std::string& kind, std::string_view name) {
    return std::count_if(rows.begin(), rows.end(),
                         [&](const auto& c) { return c[0] == kind && c[1] == name; });
  };
  const auto h = models::velocity_drag_forms();
  const auto f = models::depth_resistance_forms();
  ASSERT_EQ(rows.size(), h.size() + f.size());
  for (auto name : h) EXPECT_EQ(find("h", name), 1) << name;
  for (auto name : f) EXPECT_EQ(find("f", name), 1) << name;
  for (const auto& c : rows) {
    if (c[0] == "h") {
      EXPECT_EQ(c[2], "-") << c[1];
    } else {
      EXPECT_EQ(c[2], c[1] == "none" ? "no" : "yes") << c[1];
    }
  }
}

TEST_F(PonceletFit, ForceRouteNeedsTheForceColumn) {
  auto t = trace(3.0);
  t.F.clear();
  io::write_trace_csv((dir_ / "noF.csv").string(), t);
  const auto r = run_tool(quoted(fit_tool) + " " + quoted(dir_ / "noF.csv") + " --route force");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("noF.csv"), std::string::npos);
  EXPECT_NE(r.err.find("column F"), std::string::npos);
}

struct BadCase {
  const char* file;
  const char* says;  // a fragment the one-line message must hold
};

TEST(PonceletFitBadInput, EveryMalformedTraceGetsOneClearLine) {
  const BadCase cases[] = {
      {"missing-z-column.csv", "missing z"},
      {"too-few-rows.csv", "at least"},
      {"time-not-increasing.csv", "line 7 t"},
      {"non-finite-value.csv", "line 6 z"},
      {"negative-mass.csv", "mass = -0.05"},
      {"missing-mass.csv", "--mass"},
      {"ragged-row.csv", "line 6"},
  };
  for (const auto& c : cases) {
    const auto path = data / "traces" / "invalid" / c.file;
    const auto r = run_tool(quoted(fit_tool) + " " + quoted(path));
    EXPECT_EQ(r.status, 2) << c.file << ": " << r.err;
    EXPECT_NE(r.err.find(c.file), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.file << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  const auto missing = run_tool(quoted(fit_tool) + " /nonexistent/trace.csv");
  EXPECT_EQ(missing.status, 2);
  const auto bad_algorithm =
      run_tool(quoted(fit_tool) + " " + quoted(data / "traces" / "invalid" / "missing-mass.csv") +
               " --mass 0.05 --global GN_NOPE");
  EXPECT_EQ(bad_algorithm.status, 2);
  EXPECT_NE(bad_algorithm.err.find("GN_NOPE"), std::string::npos);
}

// The main job's question on the small scene's committed DEM traces (block means of its
// impacts at 1, 2 and 3 m/s): the first-ranked model is one the data support, and its prediction
// for the committed 4 m/s impact, which the fit never saw, lies within 2 sigma of the DEM when
// sigma includes the form's own error (its leave-one-out misses).
TEST_F(PonceletFit, TheSmallScenesFirstRankedModelIsSupportedAndPredictsAnUnseenSpeed) {
  const auto traces = data / "reference" / "small" / "traces";
  const auto model = dir_ / "model.json";
  const auto r = run_tool(quoted(fit_tool) + " " + quoted(traces / "D10-v1.csv") + " " +
                          quoted(traces / "D10-v2.csv") + " " + quoted(traces / "D10-v3.csv") +
                          " -q -o " + quoted(model));
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(model);
  const auto doc = nlohmann::json::parse(in);
  const auto& best = doc["candidates"][0];
  EXPECT_TRUE(best["supported"].get<bool>()) << best["unsupported_because"];
  for (const auto& [name, p] : best["parameters"].items()) {
    EXPECT_TRUE(p["identifiable"].get<bool>()) << name;
    EXPECT_FALSE(p["at_bound"].get<bool>()) << name;
  }
  ASSERT_TRUE(doc.contains("form_error")) << r.out;
  EXPECT_EQ(doc["form_error"]["traces"], 3);

  const auto p = run_tool(quoted(predict_tool) + " " + quoted(model) + " --v0 4 --uncertainty");
  ASSERT_EQ(p.status, 0) << p.err;
  std::istringstream rows(p.out);
  std::string header, row;
  std::getline(rows, header);
  std::getline(rows, row);
  auto column = [&](const std::string& name) {
    std::istringstream h(header), v(row);
    std::string key, value;
    while (std::getline(h, key, ',') && std::getline(v, value, ','))
      if (key == name) return std::stod(value);
    ADD_FAILURE() << "no column " << name << " in " << header;
    return 0.0;
  };
  double dem_depth = 0.0, dem_time = 0.0;
  {
    std::ifstream csv(traces / "D10-v4.csv");
    for (std::string line; std::getline(csv, line) && line.rfind("#", 0) == 0;) {
      if (line.rfind("# depth=", 0) == 0) dem_depth = std::stod(line.substr(8));
      if (line.rfind("# t_stop=", 0) == 0) dem_time = std::stod(line.substr(9));
    }
  }
  ASSERT_GT(dem_depth, 0.0);
  ASSERT_GT(dem_time, 0.0);
  const double sd = std::hypot(column("depth_sigma"), column("depth_form_sigma"));
  const double st = std::hypot(column("t_stop_sigma"), column("t_stop_form_sigma"));
  EXPECT_LT(std::abs(column("depth") - dem_depth), 2.0 * sd)
      << column("depth") << " against " << dem_depth << " (sigma " << sd << ")";
  EXPECT_LT(std::abs(column("t_stop") - dem_time), 2.0 * st)
      << column("t_stop") << " against " << dem_time << " (sigma " << st << ")";
  // The fit's sigma alone would not cover the miss: the form's error is what makes it honest.
  EXPECT_GT(std::abs(column("depth") - dem_depth), 2.0 * column("depth_sigma"));
}

}  // namespace
}  // namespace gi::testing
