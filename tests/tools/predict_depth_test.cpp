// predict_depth end to end, on the model files in data/models/.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "models/closed_forms.hpp"
#include "tests/tools/run_tool.hpp"

namespace gi::testing {
namespace {

const std::filesystem::path tool = GI_PREDICT_DEPTH;
const std::filesystem::path data = GI_DATA_DIR;

std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    rows.push_back(cells);
  }
  return rows;
}

TEST(PredictDepth, TableHasHeaderAndFiniteValuesForEveryExample) {
  for (const auto& name :
       {"example-two-regime.json", "example-katsuragi-durian.json", "example-exponential.json"}) {
    const auto r =
        run_tool(quoted(tool) + " " + quoted(data / "models" / name) + " --v0-range 1:10:10");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto rows = parse_csv(r.out);
    ASSERT_EQ(rows.size(), 11u);
    EXPECT_EQ(rows[0][0], "v0");
    EXPECT_EQ(rows[0][1], "depth");
    EXPECT_EQ(rows[0][2], "t_stop");
    double previous_depth = 0.0;
    for (std::size_t i = 1; i < rows.size(); ++i) {
      const double depth = std::stod(rows[i][1]), t = std::stod(rows[i][2]);
      EXPECT_TRUE(std::isfinite(depth) && std::isfinite(t) && depth > 0 && t > 0);
      EXPECT_GT(depth, previous_depth);  // faster impacts go deeper
      EXPECT_EQ(rows[i][3], "stopped");
      previous_depth = depth;
    }
    EXPECT_EQ(r.out.find("nan"), std::string::npos);
  }
}

TEST(PredictDepth, KatsuragiDurianFileGivesTheLambertWDepthBothWays) {
  // example-katsuragi-durian.json: m = 0.0509 kg, d1 = 0.06 m (h = m/d1), k = 60 N/m.
  const double m = 0.0509, h = m / 0.06, k = 60.0;
  for (const char* method : {"exact", "cvode"}) {
    const auto r =
        run_tool(quoted(tool) + " " + quoted(data / "models/example-katsuragi-durian.json") +
                 " --v0 0.5,4,12 --precision 17 --rtol 1e-11 --method " + method);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto rows = parse_csv(r.out);
    ASSERT_EQ(rows.size(), 4u);
    for (std::size_t i = 1; i < rows.size(); ++i) {
      const double v0 = std::stod(rows[i][0]);
      const double d = models::katsuragi_durian_depth(m, 9.81, h, k, v0);
      EXPECT_NEAR(std::stod(rows[i][1]), d, 1e-8 * d) << method << " v0 = " << v0;
    }
  }
}

TEST(PredictDepth, UeharaColumnAndDropHeights) {
  const auto r =
      run_tool(quoted(tool) + " " + quoted(data / "models/example-two-regime.json") +
               " --drop-height 0.05,0.2 --mu 0.45 --rho-p 1520 --rho-g 1520 --diameter 0.04");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = parse_csv(r.out);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].back(), "uehara_depth");
  EXPECT_NEAR(std::stod(rows[1][0]), std::sqrt(2 * 9.81 * 0.05), 1e-9);
  // The Uehara column satisfies its own law: d = A (v0^2/2g + d)^(1/3).
  const double A = 0.14 / 0.45 * std::cbrt(0.04 * 0.04);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const double v0 = std::stod(rows[i][0]), d = std::stod(rows[i].back());
    EXPECT_NEAR(d, A * std::cbrt(v0 * v0 / (2 * 9.81) + d), 1e-8);
  }
}

TEST(PredictDepth, JsonFormatAndTrajectoryFile) {
  const auto trajectory = std::filesystem::temp_directory_path() / "gi_predict_trajectory.csv";
  std::filesystem::remove(trajectory);
  const auto r =
      run_tool(quoted(tool) + " " + quoted(data / "models/example-exponential.json") +
               " --v0 5 --format json --trajectory " + quoted(trajectory) + " --samples 50");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"rows\""), std::string::npos);
  EXPECT_NE(r.out.find("\"t_stop\""), std::string::npos);
  std::ifstream in(trajectory);
  std::stringstream s;
  s << in.rdbuf();
  EXPECT_NE(s.str().find("# mass=0.0509"), std::string::npos);
  const auto rows = parse_csv(s.str());
  ASSERT_EQ(rows.size(), 51u);
  EXPECT_EQ(rows[0][0], "t");
  EXPECT_EQ(std::stod(rows[1][1]), 0.0);
  EXPECT_EQ(std::stod(rows.back()[2]), 0.0);  // at rest at the end
  std::filesystem::remove(trajectory);
}

TEST(PredictDepth, ModelThatNeverStopsEndsAtTheBoundAndSaysSo) {
  const auto file = std::filesystem::temp_directory_path() / "gi_never_stops.json";
  std::ofstream(file) << R"({"model": {"mass": 0.05, "h": {"form": "constant", "h": 1.0},
                                     "f": {"form": "none"}}})";
  const auto r = run_tool(quoted(tool) + " " + quoted(file) + " --v0 1,2 --z-max 0.5");
  ASSERT_EQ(r.status, 0);
  const auto rows = parse_csv(r.out);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1][3], "z_max");
  EXPECT_EQ(std::stod(rows[1][1]), 0.5);
  EXPECT_NE(r.err.find("did not stop"), std::string::npos);
  std::filesystem::remove(file);
}

struct BadFile {
  const char* file;
  const char* must_mention;
};

class PredictDepthRejects : public ::testing::TestWithParam<BadFile> {};

TEST_P(PredictDepthRejects, WithOneLineNamingFileAndKey) {
  const auto path = data / "models/invalid" / GetParam().file;
  const auto r = run_tool(quoted(tool) + " " + quoted(path) + " --v0 1");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(GetParam().file), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(GetParam().must_mention), std::string::npos) << r.err;
}

INSTANTIATE_TEST_SUITE_P(
    Files, PredictDepthRejects,
    ::testing::Values(BadFile{"unknown-h-form.json", "expected one of: constant, two-regime"},
                      BadFile{"unknown-f-form.json", "none, linear, quadratic, exponential"},
                      BadFile{"negative-mass.json", "model.mass = -0.0509"},
                      BadFile{"negative-h2.json", "model.h.h2 = -0.55: must be in [0, 1000000]"},
                      BadFile{"unknown-key.json", "model.f.K"},
                      BadFile{"missing-z_s.json", "model.h.z_s: missing"},
                      BadFile{"zero-lambda.json", "model.f.lambda = 0: must be in (0, 1000]"},
                      BadFile{"string-number.json", "model.h.h = \"1.0\": expected a number"},
                      BadFile{"both-h-and-d1.json", "either h or d1"},
                      BadFile{"not-json.json", "not valid JSON"},
                      BadFile{"missing-f.json", "f: missing"},
                      BadFile{"does-not-exist.json", "cannot open"}),
    [](const auto& info) {
      std::string n = info.param.file;
      for (char& c : n)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      return n;
    });

TEST(PredictDepth, BadOptionsExitTwoWithAMessage) {
  const auto model = quoted(data / "models/example-two-regime.json");
  for (const std::string args :
       {" --v0 -1", " --v0 abc", " --v0-range 1:2", " ", " --v0 1 --method rk4", " --v0 1 --mu 0.4",
        " --v0 1 --z-max -2"}) {
    const auto r = run_tool(quoted(tool) + " " + model + args);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_FALSE(r.err.empty()) << args;
    EXPECT_TRUE(r.out.empty()) << args;
  }
  const auto help = run_tool(quoted(tool) + " --help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("--v0-range"), std::string::npos);
}

// --to-diameter: a model file without its projectile needs --from-diameter; the fitted law needs
// other calibrations; a transfer to the same ball changes no digit; one to another ball says how.
TEST(PredictDepth, TransferToAnotherProjectile) {
  const auto model = quoted(data / "models/example-two-regime.json");
  const auto same = run_tool(quoted(tool) + " " + model + " --v0 2 --to-diameter 0.04");
  EXPECT_EQ(same.status, 2);
  EXPECT_NE(same.err.find("--from-diameter"), std::string::npos) << same.err;
  const auto fitted = run_tool(quoted(tool) + " " + model +
                               " --v0 2 --to-diameter 0.02 --from-diameter 0.04 --law fitted");
  EXPECT_EQ(fitted.status, 2);
  EXPECT_NE(fitted.err.find("--law-model"), std::string::npos) << fitted.err;
  const auto plain = run_tool(quoted(tool) + " " + model + " --v0 2,5 --precision 17");
  for (const char* law : {"katsuragi-durian", "uehara"}) {
    const auto r = run_tool(quoted(tool) + " " + model + " --v0 2,5 --precision 17 --law " + law +
                            " --to-diameter 0.04 --from-diameter 0.04");
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.out, plain.out) << law;
    const auto other = run_tool(quoted(tool) + " " + model + " --v0 2 --law " + law +
                                " --to-diameter 0.02 --from-diameter 0.04");
    EXPECT_EQ(other.status, 0);
    EXPECT_NE(other.err.find(std::string("transferred by ") + law), std::string::npos) << other.err;
  }
}

TEST(PredictDepth, FailedOutputLeavesNoFile) {
  const auto dir = std::filesystem::temp_directory_path() / "gi_no_such_dir";
  std::filesystem::remove_all(dir);
  const auto r = run_tool(quoted(tool) + " " + quoted(data / "models/example-two-regime.json") +
                          " --v0 1 -o " + quoted(dir / "table.csv"));
  EXPECT_EQ(r.status, 2);
  EXPECT_FALSE(std::filesystem::exists(dir));
}

// --uncertainty: the columns come from the file's covariance; a file without one is refused
// with a message that says where the covariance comes from.
TEST(PredictDepth, UncertaintyColumnsFromTheFilesCovariance) {
  const auto refused =
      run_tool(quoted(tool) + " " + quoted(data / "models" / "example-two-regime.json") +
               " --v0 3 --uncertainty");
  EXPECT_EQ(refused.status, 2);
  EXPECT_NE(refused.err.find("covariance: missing, and so is form_error; --uncertainty needs "
                             "the fit's parameter covariance"),
            std::string::npos)
      << refused.err;
  // k alone uncertain: σ_d = |∂d/∂k| σ_k, here against a difference quotient of two runs.
  const auto dir = std::filesystem::temp_directory_path();
  auto write = [&](const std::string& name, double k, const char* covariance) {
    std::ofstream(dir / name) << R"({"model": {"mass": 0.0509, "h": {"form": "constant", "h": 0.6},
                                   "f": {"form": "linear", "k": )"
                              << k << "}}" << covariance << "}";
    return dir / name;
  };
  const auto with =
      write("gi_cov.json", 60.0, R"(, "covariance": {"parameters": ["f.k"], "matrix": [[4.0]]})");
  const auto r =
      run_tool(quoted(tool) + " " + quoted(with) + " --v0 2,5 --uncertainty --precision 12");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = parse_csv(r.out);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0][4], "depth_sigma");
  EXPECT_EQ(rows[0][5], "t_stop_sigma");
  const auto lo = run_tool(quoted(tool) + " " + quoted(write("gi_lo.json", 59.99, "")) +
                           " --v0 2,5 --precision 15");
  const auto hi = run_tool(quoted(tool) + " " + quoted(write("gi_hi.json", 60.01, "")) +
                           " --v0 2,5 --precision 15");
  const auto rl = parse_csv(lo.out), rh = parse_csv(hi.out);
  for (std::size_t i = 1; i < 3; ++i) {
    const double slope = (std::stod(rh[i][1]) - std::stod(rl[i][1])) / 0.02;
    EXPECT_NEAR(std::stod(rows[i][4]), std::abs(slope) * 2.0, 1e-4 * std::abs(slope) * 2.0);
    EXPECT_GT(std::stod(rows[i][5]), 0.0);
  }
  // The same numbers in JSON.
  const auto j =
      run_tool(quoted(tool) + " " + quoted(with) + " --v0 2,5 --uncertainty --format json");
  ASSERT_EQ(j.status, 0) << j.err;
  const auto at = j.out.find("\"depth_sigma\": ", j.out.find("\"rows\""));  // not the units
  ASSERT_NE(at, std::string::npos) << j.out;
  EXPECT_NEAR(std::stod(j.out.substr(at + 15)), std::stod(rows[1][4]),
              1e-9 * std::stod(rows[1][4]));
  // The form's error alone: its relative misses times each prediction, in columns of their own.
  const auto form = write("gi_form.json", 60.0,
                          R"(, "form_error": {"depth_relative": 0.1, "t_stop_relative": 0.2,
                              "traces": 3})");
  const auto fr = run_tool(quoted(tool) + " " + quoted(form) + " --v0 2,5 --uncertainty");
  ASSERT_EQ(fr.status, 0) << fr.err;
  const auto frows = parse_csv(fr.out);
  ASSERT_EQ(frows.size(), 3u);
  EXPECT_EQ(frows[0][4], "depth_form_sigma");
  EXPECT_EQ(frows[0][5], "t_stop_form_sigma");
  for (std::size_t i = 1; i < 3; ++i) {
    EXPECT_NEAR(std::stod(frows[i][4]), 0.1 * std::stod(frows[i][1]), 1e-9);
    EXPECT_NEAR(std::stod(frows[i][5]), 0.2 * std::stod(frows[i][2]), 1e-9);
  }
  for (const char* f : {"gi_cov.json", "gi_lo.json", "gi_hi.json", "gi_form.json"})
    std::filesystem::remove(dir / f);
}

}  // namespace
}  // namespace gi::testing
