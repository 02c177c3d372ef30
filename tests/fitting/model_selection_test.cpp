// Which regime a trace supports: on traces of every h × f form, noise-free and with correlated
// (DEM-like) noise, the first-ranked candidate is the form that made the trace; a richer form
// that nests it ranks below it and says why; the rules themselves on hand-made fits.

#include "fitting/model_selection.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "fitting/form_error.hpp"
#include "fitting/synthetic_trace.hpp"
#include "tests/fitting/every_form.hpp"

using namespace gi;
using fitting::FitOptions;
using fitting::ModelFamily;
using gi::testing::Combination;
using gi::testing::every_combination;
using gi::testing::name_of;

namespace {

constexpr double mass = 0.0509, g = 9.81;

// Each form with parameters whose signature a 3 m/s trace shows (the two drags of the
// two-regime h differ by 3x; each f carries a good share of the stopping force).
std::vector<double> truth(const std::string& h, const std::string& f) {
  std::vector<double> p =
      h == "constant" ? std::vector<double>{0.6} : std::vector<double>{1.6, 0.55, 0.012};
  if (f == "linear") p.push_back(600.0);
  if (f == "quadratic") p.push_back(4000.0);
  if (f == "exponential") p.insert(p.end(), {8.0, 0.015});
  return p;
}

fitting::Trace trace_of(const std::string& h, const std::string& f, double rho, double noise,
                        std::uint64_t seed) {
  fitting::SyntheticOptions o{.samples = 800};
  if (f == "none") o.duration = 0.06;  // it never stops
  auto t = fitting::synthesize_trace(ModelFamily(h, f).model(truth(h, f), mass, g), 3.0, o);
  // AR(1) noise of lag-1 correlation rho: the residual a DEM trace leaves is smooth, not white.
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  double az = 0.0, av = 0.0;
  const double depth = t.max_depth(), kick = std::sqrt(1.0 - rho * rho);
  for (std::size_t i = 1; i < t.size(); ++i) {
    az = rho * az + kick * unit(rng);
    av = rho * av + kick * unit(rng);
    t.z[i] += noise * depth * az;
    t.v[i] += noise * t.v0 * av;
  }
  t.F.clear();
  return t;
}

std::string ranking(const std::vector<fitting::CandidateFit>& fits) {
  std::string out;
  for (const auto& c : fits) {
    out += "\n  " + c.family.label() + " BIC " + std::to_string(c.bic);
    for (const auto& u : c.unsupported) out += " [" + u + "]";
  }
  return out;
}

class EveryFormPicksItself : public ::testing::TestWithParam<Combination> {};

TEST_P(EveryFormPicksItself, NoiseFree) {
  const auto [h, f] = GetParam();
  const auto fits = fitting::fit_all({trace_of(h, f, 0.0, 0.0, 1)}, FitOptions{});
  EXPECT_EQ(fits.front().family.label(), h + " + " + f) << ranking(fits);
  EXPECT_TRUE(fits.front().unsupported.empty()) << ranking(fits);
}

TEST_P(EveryFormPicksItself, WithCorrelatedNoise) {
  const auto [h, f] = GetParam();
  // 0.1 % of the depth and of v0, lag-1 correlation 0.95.
  const auto fits = fitting::fit_all({trace_of(h, f, 0.95, 1e-3, 7)}, FitOptions{});
  EXPECT_EQ(fits.front().family.label(), h + " + " + f) << ranking(fits);
  EXPECT_TRUE(fits.front().unsupported.empty()) << ranking(fits);
}

INSTANTIATE_TEST_SUITE_P(Registry, EveryFormPicksItself, ::testing::ValuesIn(every_combination()),
                         name_of);

TEST(ModelSelection, TheNestedSimplerFormRanksAboveTheRicherAndTheTableSaysWhy) {
  // The case that BIC alone gets wrong: a noise-free constant h + quadratic f, where a
  // two-regime h with h1 = h2 fits to round-off just as well.
  fitting::SyntheticOptions o{.samples = 2000};
  const auto trace = fitting::synthesize_trace(
      ModelFamily("constant", "quadratic").model({0.6, 4000.0}, mass, g), 3.0, o);
  const auto fits = fitting::fit_all({trace}, FitOptions{}, {}, {"quadratic"});
  ASSERT_EQ(fits.size(), 2u);
  EXPECT_EQ(fits[0].family.label(), "constant + quadratic");
  EXPECT_EQ(fits[1].family.label(), "two-regime + quadratic");
  ASSERT_FALSE(fits[1].unsupported.empty());
  bool said = false;
  for (const auto& u : fits[1].unsupported)
    said = said || u.find("two-regime not supported: h1/h2 = 1.000") != std::string::npos;
  EXPECT_TRUE(said) << ranking(fits);
  // Both fit below the floor, so BIC differs by the penalty of the two extra parameters.
  EXPECT_NEAR(fits[1].bic - fits[0].bic, 2.0 * std::log(double(fits[0].residuals)), 1e-6);
}

fitting::CandidateFit two_regime_fit(double h1, double s1, double h2, double s2) {
  fitting::CandidateFit c(ModelFamily("two-regime", "linear"));
  const auto& specs = c.family.parameters();
  const double values[] = {h1, h2, 0.01, 100.0}, sigmas[] = {s1, s2, 1e-4, 1.0};
  for (std::size_t i = 0; i < 4; ++i) {
    fitting::ParameterEstimate e;
    e.spec = specs[i];
    e.value = values[i];
    e.sigma = sigmas[i];
    c.parameters.push_back(e);
  }
  c.bic = -100.0;
  c.local_status = "XTOL_REACHED";
  return c;
}

TEST(ModelSelection, TwoDragsWithinTwoSigmaAreAConstantH) {
  EXPECT_TRUE(fitting::unsupported_because(two_regime_fit(1.6, 0.1, 0.55, 0.1)).empty());
  const auto same = fitting::unsupported_because(two_regime_fit(1.0, 0.1, 0.8, 0.1));
  ASSERT_EQ(same.size(), 1u);
  EXPECT_EQ(same[0], "two-regime not supported: h1/h2 = 1.250 ± 0.2, h1 = h2 within 2 sigma");
  // A strong positive covariance makes the difference sharper than the sigmas alone say.
  auto correlated = two_regime_fit(1.0, 0.1, 0.8, 0.1);
  correlated.covariance.assign(16, 0.0);
  for (std::size_t i = 0; i < 4; ++i) correlated.covariance[5 * i] = 0.01;
  correlated.covariance[1] = correlated.covariance[4] = 0.0099;
  EXPECT_TRUE(fitting::unsupported_because(correlated).empty());
}

TEST(ModelSelection, BoundsIdentifiabilityConvergenceAndAnAbsentAmplitudeAreReasons) {
  auto c = two_regime_fit(1.6, 0.1, 0.55, 0.1);
  c.parameters[3].value = 1.0;  // k = 1 ± 1: f = none would do
  c.parameters[2].at_bound = true;
  c.local_status = "MAXEVAL_REACHED";
  const auto why = fitting::unsupported_because(c);
  ASSERT_EQ(why.size(), 3u);
  EXPECT_EQ(why[0], "h.z_s on its search bound");
  EXPECT_EQ(why[1], "polish not converged (it stopped on its evaluation budget)");
  EXPECT_EQ(why[2], "f.k = 1 ± 1: f = none within 2 sigma");
  c.parameters[2].at_bound = false;
  c.parameters[2].identifiable = false;
  c.local_status = "XTOL_REACHED";
  c.parameters[3].value = 100.0;
  const auto ni = fitting::unsupported_because(c);
  ASSERT_EQ(ni.size(), 2u);
  EXPECT_EQ(ni[0], "h.z_s not identifiable");
  EXPECT_EQ(ni[1].rfind("two-regime not supported: h1/h2 = 2.909", 0), 0u) << ni[1];
}

TEST(ModelSelection, SupportedFirstEachGroupByBicAndANanLast) {
  std::vector<fitting::CandidateFit> fits;
  auto add = [&](double bic, bool supported) {
    auto c = two_regime_fit(1.6, 0.1, supported ? 0.55 : 1.6, 0.1);
    c.bic = bic;
    fits.push_back(c);
  };
  add(std::nan(""), true);
  add(-50.0, false);
  add(-10.0, true);
  add(-90.0, false);
  add(-20.0, true);
  fitting::rank_candidates(fits);
  const double expected[] = {-20.0, -10.0, -90.0, -50.0};
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(fits[i].bic, expected[i]) << i;
  EXPECT_TRUE(std::isnan(fits[4].bic));
}

TEST(FormError, LeaveOneOutIsRoundOffForTheTrueFormAndLargeForAWrongOne) {
  const auto truth_model =
      ModelFamily("two-regime", "linear").model({1.6, 0.55, 0.012, 600.0}, mass, g);
  std::vector<fitting::Trace> traces;
  for (double v0 : {1.0, 2.0, 3.0, 4.0})
    traces.push_back(fitting::synthesize_trace(truth_model, v0, {.samples = 600}));
  const auto own = fitting::leave_one_out(traces, ModelFamily("two-regime", "linear"), {});
  ASSERT_TRUE(own);
  EXPECT_EQ(own->traces, 4u);
  EXPECT_LT(own->depth, 1e-4);
  // The trace's stop is its first sample at 1 % of v0, a little before the model's v = 0.
  EXPECT_LT(own->t_stop, 0.05);
  const auto wrong = fitting::leave_one_out(traces, ModelFamily("constant", "quadratic"), {});
  ASSERT_TRUE(wrong);
  EXPECT_GT(wrong->depth, 10.0 * own->depth + 1e-3);
  EXPECT_FALSE(
      fitting::leave_one_out({traces[0], traces[1]}, ModelFamily("constant", "linear"), {}));
}

}  // namespace
