// Stress: traces a real experiment or a DEM run can produce, each damaged in one way (outliers,
// a gap, a frozen stretch, cut before the stop, drawn from another model). Every fit must end
// with finite parameters, uncertainties that still cover the truth or a warning that says why
// they cannot, and the warnings a user needs to see.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "fitting/calibration.hpp"
#include "fitting/synthetic_trace.hpp"
#include "models/depth_space_solver.hpp"

using namespace gi;
using fitting::FitOptions;
using fitting::ModelFamily;

namespace {

constexpr double mass = 0.0509, g = 9.81;
const std::vector<double> truth = {1.6, 0.55, 0.012, 60.0};  // two-regime h, linear f

models::PonceletModel true_model() {
  return ModelFamily("two-regime", "linear").model(truth, mass, g);
}

fitting::Trace clean_trace(double v0 = 3.0, double duration = 0.0) {
  return fitting::synthesize_trace(
      true_model(), v0,
      {.samples = 1500, .duration = duration, .noise_z = 2e-5, .noise_v = 2e-3, .seed = 17});
}

bool any_warning(const fitting::CandidateFit& fit, const std::string& word) {
  return std::any_of(fit.warnings.begin(), fit.warnings.end(),
                     [&](const std::string& w) { return w.find(word) != std::string::npos; });
}

std::string all_warnings(const fitting::CandidateFit& fit) {
  std::string s;
  for (const auto& w : fit.warnings) s += "\n  " + w;
  return s;
}

// Finite everything; each parameter either covers the truth within 4 sigma or is flagged.
void expect_honest(const fitting::CandidateFit& fit, double sigmas = 4.0) {
  ASSERT_EQ(fit.parameters.size(), truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const auto& p = fit.parameters[i];
    EXPECT_TRUE(std::isfinite(p.value)) << p.spec.name;
    if (!p.identifiable) continue;
    EXPECT_TRUE(std::isfinite(p.sigma) && p.sigma > 0.0) << p.spec.name;
    EXPECT_NEAR(p.value, truth[i], sigmas * p.sigma)
        << p.spec.name << " = " << p.value << " ± " << p.sigma << all_warnings(fit);
  }
  for (const auto& m : fit.per_trace) {
    EXPECT_TRUE(std::isfinite(m.rms_z) && std::isfinite(m.model_depth));
  }
}

fitting::CandidateFit fit_two_regime(const fitting::Trace& trace) {
  return fitting::fit_family({trace}, ModelFamily("two-regime", "linear"), FitOptions{});
}

TEST(FitStress, OutliersAreReportedAndWidenTheUncertainties) {
  auto trace = clean_trace();
  // 1 % of the samples displaced by 3 mm in z and 0.3 m/s in v (a tracking glitch).
  for (std::size_t i = 7; i < trace.size(); i += 100) {
    trace.z[i] += 3e-3;
    trace.v[i] -= 0.3;
  }
  const auto fit = fit_two_regime(trace);
  expect_honest(fit);
  EXPECT_TRUE(any_warning(fit, "outlier")) << all_warnings(fit);
}

TEST(FitStress, AGapInTheTraceStillRecoversTheParameters) {
  const auto full = clean_trace();
  fitting::Trace trace = full;
  trace.t.clear(), trace.z.clear(), trace.v.clear(), trace.F.clear();
  const double t_end = full.t.back();
  for (std::size_t i = 0; i < full.size(); ++i) {
    if (full.t[i] > 0.3 * t_end && full.t[i] < 0.6 * t_end) continue;  // 30 % missing
    trace.t.push_back(full.t[i]);
    trace.z.push_back(full.z[i]);
    trace.v.push_back(full.v[i]);
    if (full.has_force()) trace.F.push_back(full.F[i]);
  }
  const auto fit = fit_two_regime(trace);
  expect_honest(fit);
  EXPECT_NEAR(fit.per_trace[0].model_depth,
              models::DepthSpaceSolver().solve(true_model(), 3.0).depth, 2e-3 * 0.05);
}

TEST(FitStress, AFrozenStretchIsReportedAsOutliers) {
  auto trace = clean_trace();
  // The tracker freezes for 5 % of the trace: z and v stay at their last good values.
  const std::size_t from = trace.size() / 5, to = from + trace.size() / 20;
  for (std::size_t i = from; i < to; ++i) {
    trace.z[i] = trace.z[from - 1];
    trace.v[i] = trace.v[from - 1];
  }
  const auto fit = fit_two_regime(trace);
  expect_honest(fit);
  EXPECT_TRUE(any_warning(fit, "outlier")) << all_warnings(fit);
}

TEST(FitStress, ALongRestAfterTheStopChangesNothing) {
  const auto stop = models::DepthSpaceSolver().solve(true_model(), 3.0);
  const auto fit = fit_two_regime(clean_trace(3.0, 5.0 * stop.time));
  expect_honest(fit);
  EXPECT_FALSE(any_warning(fit, "outlier")) << all_warnings(fit);
}

TEST(FitStress, ATraceCutBeforeTheStopIsHonestAboutWhatItCannotTell) {
  const auto stop = models::DepthSpaceSolver().solve(true_model(), 3.0);
  const auto fit = fit_two_regime(clean_trace(3.0, 0.3 * stop.time));
  expect_honest(fit);
  EXPECT_TRUE(any_warning(fit, "ends before the projectile stops")) << all_warnings(fit);
}

TEST(FitStress, TheWrongModelEndsWithAWarningAndLosesOnBic) {
  const auto trace = clean_trace();
  const auto wrong = fitting::fit_family({trace}, ModelFamily("constant", "none"), FitOptions{});
  ASSERT_EQ(wrong.parameters.size(), 1u);
  EXPECT_TRUE(std::isfinite(wrong.parameters[0].value));
  EXPECT_TRUE(any_warning(wrong, "does not stop")) << all_warnings(wrong);
  const auto right = fit_two_regime(trace);
  EXPECT_LT(right.bic, wrong.bic);
  EXPECT_GT(wrong.per_trace[0].rms_z, 10.0 * right.per_trace[0].rms_z);
}

}  // namespace
