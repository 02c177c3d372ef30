// Calibration against synthetic traces from known parameters: recovery when clean, honesty of
// the uncertainties when noisy, model selection by BIC, joint fits, identifiability warnings.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "fitting/calibration.hpp"
#include "fitting/synthetic_trace.hpp"
#include "models/depth_space_solver.hpp"
#include "tests/fitting/every_form.hpp"

using namespace gi;
using fitting::FitOptions;
using fitting::ModelFamily;
using fitting::Route;
using gi::testing::Combination;
using gi::testing::every_combination;
using gi::testing::name_of;

namespace {

constexpr double mass = 0.0509, g = 9.81;

std::vector<double> true_parameters(const std::string& h, const std::string& f) {
  std::vector<double> p =
      h == "constant" ? std::vector<double>{0.6} : std::vector<double>{1.6, 0.55, 0.012};
  if (f == "linear") p.push_back(60.0);
  if (f == "quadratic") p.push_back(4000.0);
  if (f == "exponential") p.insert(p.end(), {3.0, 0.02});
  return p;
}

models::PonceletModel model_of(const std::string& h, const std::string& f) {
  return ModelFamily(h, f).model(true_parameters(h, f), mass, g);
}

fitting::Trace trace_of(const std::string& h, const std::string& f, double v0,
                        fitting::SyntheticOptions o = {}) {
  if (f == "none" && o.duration == 0.0) o.duration = 0.06;  // it never stops
  return fitting::synthesize_trace(model_of(h, f), v0, o);
}

class EveryForm : public ::testing::TestWithParam<Combination> {};

TEST_P(EveryForm, TrajectoryRouteRecoversCleanParametersWithinHalfAPercent) {
  const auto [h, f] = GetParam();
  const auto trace = trace_of(h, f, 3.0, {.samples = 1500});
  const auto fit = fitting::fit_family({trace}, ModelFamily(h, f), FitOptions{});
  const auto truth = true_parameters(h, f);
  ASSERT_EQ(fit.theta.size(), truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i)
    EXPECT_NEAR(fit.theta[i], truth[i], 5e-3 * truth[i]) << fit.family.parameters()[i].name;
  if (f != "none") {
    EXPECT_TRUE(fit.per_trace[0].model_stopped);
    EXPECT_NEAR(fit.per_trace[0].model_depth, trace.max_depth(), 1e-3 * trace.max_depth());
  }
}

TEST_P(EveryForm, ForceRouteRecoversCleanParametersWithinHalfAPercent) {
  const auto [h, f] = GetParam();
  const auto trace = trace_of(h, f, 3.0, {.samples = 4000});
  FitOptions options;
  options.route = Route::force;
  options.force_points = 400;
  const auto fit = fitting::fit_family({trace}, ModelFamily(h, f), options);
  const auto truth = true_parameters(h, f);
  // The regression smooths the h step over a few averaged points to keep the misfit continuous
  // in z_s; with a saturating f the residual bias reaches ~1 % in h2 (the trajectory route has
  // no such bias and meets 0.5 % on every form).
  const double tolerance = (h == "two-regime" && f == "exponential") ? 1e-2 : 5e-3;
  for (std::size_t i = 0; i < truth.size(); ++i)
    EXPECT_NEAR(fit.theta[i], truth[i], tolerance * truth[i]) << fit.family.parameters()[i].name;
}

INSTANTIATE_TEST_SUITE_P(Registry, EveryForm, ::testing::ValuesIn(every_combination()), name_of);

TEST(Calibration, NoisyTraceParametersLieWithinTheirReportedUncertainty) {
  // Noise of 20 µm in z and 2 mm/s in v on a 5 cm, 3 m/s impact.
  const auto trace = trace_of("two-regime", "linear", 3.0,
                              {.samples = 2000, .noise_z = 2e-5, .noise_v = 2e-3, .seed = 11});
  const auto fit = fitting::fit_family({trace}, ModelFamily("two-regime", "linear"), FitOptions{});
  const auto truth = true_parameters("two-regime", "linear");
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const auto& p = fit.parameters[i];
    EXPECT_TRUE(p.identifiable) << p.spec.name;
    EXPECT_GT(p.sigma, 0.0) << p.spec.name;
    EXPECT_LT(p.sigma, 0.05 * truth[i]) << p.spec.name;  // informative, not vacuous
    EXPECT_NEAR(p.value, truth[i], 3.5 * p.sigma) << p.spec.name;
  }
}

TEST(Calibration, TrueFormWinsTheBicComparison) {
  for (auto [h, f] : {Combination{"two-regime", "linear"}, Combination{"constant", "quadratic"}}) {
    const auto trace =
        trace_of(h, f, 3.0, {.samples = 1500, .noise_z = 2e-5, .noise_v = 2e-3, .seed = 3});
    const auto fits = fitting::fit_all({trace}, FitOptions{});
    ASSERT_EQ(fits.size(), 8u);
    EXPECT_EQ(fits.front().family.label(), h + " + " + f);
    // By BIC within each group: the supported candidates, then the rest.
    for (std::size_t i = 1; i < fits.size(); ++i) {
      if (fits[i - 1].unsupported.empty() == fits[i].unsupported.empty()) {
        EXPECT_LE(fits[i - 1].bic, fits[i].bic);
      }
    }
  }
}

TEST(Calibration, SwitchDepthIsRecoveredAndReported) {
  const auto trace = trace_of("two-regime", "linear", 4.0, {.samples = 1500});
  const auto fit = fitting::fit_family({trace}, ModelFamily("two-regime", "linear"), FitOptions{});
  EXPECT_NEAR(fit.value("h.z_s"), 0.012, 1e-5);
  ASSERT_TRUE(fit.per_trace[0].switch_speed.has_value());
  const auto exact = models::DepthSpaceSolver().solve(model_of("two-regime", "linear"), 4.0);
  EXPECT_NEAR(*fit.per_trace[0].switch_speed, exact.switch_speeds.at(0), 1e-4);
}

TEST(Calibration, ASwitchBelowTheShallowestStopIsSearchedAgainFromInside) {
  // The paper's D10 traces once led the search to z_s = 54 mm with h2 = 0: a switch below the
  // 23 mm stop of the slowest impact, h2 acting on the last millimetres of the deeper ones only,
  // no better than a constant h. The extreme of that: a switch below every stop, where neither
  // z_s nor h2 changes any residual and a local polish cannot move them. Started there (no
  // global stage to escape it), the fit must find the true switch inside every trace.
  std::vector<fitting::Trace> traces;
  for (double v0 : {1.0, 3.0, 5.0}) traces.push_back(trace_of("two-regime", "linear", v0));
  double shallowest = 1.0, deepest = 0.0;
  for (const auto& t : traces)
    shallowest = std::min(shallowest, t.max_depth()), deepest = std::max(deepest, t.max_depth());
  ASSERT_LT(1.5 * shallowest, deepest);
  FitOptions o;
  o.global.algorithm = "none";
  o.start = {1.2, 0.0, 1.5 * deepest, 80.0};  // h1, h2, z_s, k
  const auto fit = fitting::fit_family(traces, ModelFamily("two-regime", "linear"), o);
  const auto truth = true_parameters("two-regime", "linear");
  for (std::size_t i = 0; i < truth.size(); ++i)
    EXPECT_NEAR(fit.theta[i], truth[i], 1e-4 * truth[i]) << fit.family.parameters()[i].name;
  // A start of the wrong size is refused.
  o.start = {1.0};
  EXPECT_THROW(fitting::fit_family(traces, ModelFamily("two-regime", "linear"), o),
               std::invalid_argument);
}

TEST(Calibration, JointFitOverSeveralSpeedsRecoversTheSharedParameters) {
  std::vector<fitting::Trace> traces;
  std::uint64_t seed = 5;
  for (double v0 : {1.5, 3.0, 5.0})
    traces.push_back(trace_of("two-regime", "linear", v0,
                              {.samples = 800, .noise_z = 2e-5, .noise_v = 2e-3, .seed = seed++}));
  const auto fit = fitting::fit_family(traces, ModelFamily("two-regime", "linear"), FitOptions{});
  const auto truth = true_parameters("two-regime", "linear");
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_NEAR(fit.theta[i], truth[i], 0.01 * truth[i]) << fit.family.parameters()[i].name;
    EXPECT_NEAR(fit.theta[i], truth[i], 4.0 * fit.parameters[i].sigma)
        << fit.family.parameters()[i].name;
  }
  EXPECT_EQ(fit.per_trace.size(), 3u);
}

TEST(Calibration, WarnsWhenAParameterIsNotIdentifiable) {
  auto flagged = [](const fitting::CandidateFit& fit, const std::string& name) {
    bool parameter = false, warned = false;
    for (const auto& p : fit.parameters)
      if (p.spec.name == name) parameter = !p.identifiable;
    for (const auto& w : fit.warnings) warned |= w.find(name) != std::string::npos;
    return parameter && warned;
  };
  const fitting::SyntheticOptions noisy{
      .samples = 400, .noise_z = 2e-5, .noise_v = 2e-3, .seed = 4};
  // The first half millisecond: the projectile has hardly slowed, k leaves no mark.
  auto o = noisy;
  o.duration = 5e-4;
  const auto early = trace_of("constant", "linear", 3.0, o);
  const auto fit = fitting::fit_family({early}, ModelFamily("constant", "linear"), FitOptions{});
  EXPECT_TRUE(flagged(fit, "f.k"));
  // A well-resolved trace raises no such warning.
  const auto full =
      trace_of("two-regime", "linear", 3.0, {.samples = 800, .noise_z = 2e-5, .seed = 4});
  const auto good = fitting::fit_family({full}, ModelFamily("two-regime", "linear"), FitOptions{});
  for (const auto& p : good.parameters) EXPECT_TRUE(p.identifiable) << p.spec.name;
}

TEST(Calibration, SameInputSameBits) {
  const auto trace =
      trace_of("two-regime", "linear", 3.0, {.samples = 600, .noise_z = 2e-5, .seed = 9});
  const auto a = fitting::fit_family({trace}, ModelFamily("two-regime", "linear"), FitOptions{});
  const auto b = fitting::fit_family({trace}, ModelFamily("two-regime", "linear"), FitOptions{});
  EXPECT_EQ(a.theta, b.theta);
}

TEST(Calibration, EveryLocalAlgorithmConverges) {
  const auto trace = trace_of("constant", "linear", 3.0, {.samples = 400});
  for (const auto& local : fitting::local_search_algorithms()) {
    if (local == "none") continue;
    FitOptions o;
    o.local.algorithm = local;
    o.global.algorithm = "GN_DIRECT_L";
    o.local.max_evaluations = 2000;
    const auto fit = fitting::fit_family({trace}, ModelFamily("constant", "linear"), o);
    EXPECT_NEAR(fit.value("h.h"), 0.6, 0.006) << local;
    EXPECT_NEAR(fit.value("f.k"), 60.0, 0.6) << local;
  }
}

TEST(Calibration, OptionsValidateNamesTheBadAlgorithm) {
  FitOptions o;
  o.global.algorithm = "GN_NOPE";
  const auto errors = o.validate();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("GN_NOPE"), std::string::npos);
  EXPECT_NE(errors[0].find("GN_CRS2_LM"), std::string::npos);
}

}  // namespace

namespace {
TEST(Calibration, TrajectoryRouteWorksWithoutAForceColumn) {
  auto trace = trace_of("two-regime", "linear", 3.0, {.samples = 1500});
  trace.F.clear();
  const auto fit = fitting::fit_family({trace}, ModelFamily("two-regime", "linear"), FitOptions{});
  const auto truth = true_parameters("two-regime", "linear");
  for (std::size_t i = 0; i < truth.size(); ++i)
    EXPECT_NEAR(fit.theta[i], truth[i], 5e-3 * truth[i]) << fit.family.parameters()[i].name;
}
}  // namespace
