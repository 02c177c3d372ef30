// predict_depth --uncertainty: the fit's parameter covariance propagated to depth and t_stop.
// Against sampling (the linear propagation with correlations), and end to end against truth
// (fits to noisy traces of a known model must miss it by about the σ they report).

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "fitting/calibration.hpp"
#include "fitting/synthetic_trace.hpp"
#include "models/depth_space_solver.hpp"
#include "models/form_registry.hpp"
#include "src/predict_depth/prediction.hpp"

namespace gi {
namespace {

models::PonceletModel two_regime_linear(double h1, double h2, double z_s, double k) {
  auto h = models::make_velocity_drag("two-regime");
  h->set_parameters(std::vector{h1, h2, z_s});
  auto f = models::make_depth_resistance("linear");
  f->set_parameter("k", k);
  return models::PonceletModel(0.0509, 9.81, std::move(h), std::move(f));
}

const models::DepthSpaceSolver exact;
models::ImpactResult solve(const models::PonceletModel& m, double v0) {
  return exact.solve(m, v0);
}

// Lower-triangular L with L Lᵀ = C (C positive definite, small).
std::vector<double> cholesky(const std::vector<double>& c, std::size_t n) {
  std::vector<double> l(n * n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j <= i; ++j) {
      double s = c[i * n + j];
      for (std::size_t k = 0; k < j; ++k) s -= l[i * n + k] * l[j * n + k];
      l[i * n + j] = i == j ? std::sqrt(s) : s / l[j * n + j];
    }
  return l;
}

// A correlated covariance (1 % on h1 and k, 0.5 % on h2 and z_s, h1 and k anticorrelated at
// -0.9, as a fit that trades drag against resistance gives): the propagated σ must match the
// spread of depths and stopping times over 4000 models drawn from it, and ignoring the
// correlations must not (so the test sees whether they are used).
TEST(Uncertainty, LinearPropagationMatchesSampling) {
  const double theta[] = {1.6, 0.55, 0.012, 60.0};
  const double rel[] = {0.01, 0.005, 0.005, 0.01};
  double corr[4][4] = {{1, 0, 0, -0.9}, {0, 1, 0, 0}, {0, 0, 1, 0}, {-0.9, 0, 0, 1}};
  models::ParameterCovariance c{{"h.h1", "h.h2", "h.z_s", "f.k"}, std::vector<double>(16)};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      c.matrix[std::size_t(4 * i + j)] = corr[i][j] * rel[i] * theta[i] * rel[j] * theta[j];
  const auto model = two_regime_linear(theta[0], theta[1], theta[2], theta[3]);
  const double v0 = 5.0;
  const auto base = solve(model, v0);
  const auto spread = predict::propagate(model, c, v0, base, solve);
  ASSERT_TRUE(spread.has_value());

  const auto l = cholesky(c.matrix, 4);
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> normal;
  const int draws = 4000;
  double sum_d = 0, sum_d2 = 0, sum_t = 0, sum_t2 = 0;
  for (int n = 0; n < draws; ++n) {
    double x[4], p[4];
    for (double& xi : x) xi = normal(rng);
    for (int i = 0; i < 4; ++i) {
      p[i] = theta[i];
      for (int k = 0; k <= i; ++k) p[i] += l[std::size_t(4 * i + k)] * x[k];
    }
    const auto r = solve(two_regime_linear(p[0], p[1], p[2], p[3]), v0);
    sum_d += r.depth, sum_d2 += r.depth * r.depth, sum_t += r.time, sum_t2 += r.time * r.time;
  }
  const double sd_d = std::sqrt(sum_d2 / draws - std::pow(sum_d / draws, 2));
  const double sd_t = std::sqrt(sum_t2 / draws - std::pow(sum_t / draws, 2));
  // 4000 draws: the sample σ is good to ~1.1 % (1σ); 5 % is 4.5 of those.
  EXPECT_NEAR(spread->depth / sd_d, 1.0, 0.05) << spread->depth << " vs " << sd_d;
  EXPECT_NEAR(spread->time / sd_t, 1.0, 0.05) << spread->time << " vs " << sd_t;

  auto diagonal = c;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (i != j) diagonal.matrix[std::size_t(4 * i + j)] = 0.0;
  const auto uncorrelated = predict::propagate(model, diagonal, v0, base, solve);
  ASSERT_TRUE(uncorrelated.has_value());
  EXPECT_GT(std::abs(uncorrelated->depth / sd_d - 1.0), 0.15)
      << "the correlations should matter here: " << uncorrelated->depth << " vs " << sd_d;
}

// A parameter at the limit of its range (z_s = 0) is differenced on one side only, and a
// parameter listed with zero variance adds nothing.
TEST(Uncertainty, OneSidedAtARangeLimitAndZeroVariance) {
  const auto model = two_regime_linear(1.6, 0.55, 0.0, 60.0);
  models::ParameterCovariance c{{"h.z_s", "f.k"}, {1e-8, 0.0, 0.0, 0.0}};
  const auto base = solve(model, 4.0);
  const auto spread = predict::propagate(model, c, 4.0, base, solve);
  ASSERT_TRUE(spread.has_value());
  // d depth / d z_s from a forward difference at z_s = 1e-4 m, ten times the step used.
  const auto ahead = solve(two_regime_linear(1.6, 0.55, 1e-4, 60.0), 4.0);
  const double slope = (ahead.depth - base.depth) / 1e-4;
  EXPECT_NEAR(spread->depth, std::abs(slope) * 1e-4, 0.02 * std::abs(slope) * 1e-4);
  models::ParameterCovariance none{{"f.k"}, {0.0}};
  const auto zero = predict::propagate(model, none, 4.0, base, solve);
  ASSERT_TRUE(zero.has_value());
  EXPECT_EQ(zero->depth, 0.0);
  EXPECT_EQ(zero->time, 0.0);
}

// A neighbour the solvers cannot answer (they throw std::runtime_error, as a quadrature that
// does not converge does) is treated like one outside the range: the other side's difference
// serves; with neither side there is no σ, never a made-up one.
TEST(Uncertainty, ASolverFailureAtANeighbourFallsBackToOneSideOrToNoSigma) {
  const auto model = two_regime_linear(1.6, 0.55, 0.012, 60.0);
  const double k = 60.0, sigma_k = 0.5, v0 = 4.0;
  models::ParameterCovariance c{{"f.k"}, {sigma_k * sigma_k}};
  const auto base = solve(model, v0);
  auto k_of = [](const models::PonceletModel& m) { return m.f->parameter("k"); };
  // Fails above k: the backward difference over one step must be used.
  const predict::Solve fails_above = [&](const models::PonceletModel& m, double v) {
    if (k_of(m) > k) throw std::runtime_error("cannot answer");
    return solve(m, v);
  };
  const auto one_sided = predict::propagate(model, c, v0, base, fails_above);
  ASSERT_TRUE(one_sided.has_value());
  const auto central = predict::propagate(model, c, v0, base, solve);
  ASSERT_TRUE(central.has_value());
  EXPECT_GT(central->depth, 0.0);
  EXPECT_NEAR(one_sided->depth, central->depth, 1e-3 * central->depth);
  EXPECT_NEAR(one_sided->time, central->time, 1e-3 * central->time);
  // Fails on both sides: no spread at all.
  const predict::Solve fails_off_base = [&](const models::PonceletModel& m, double v) {
    if (k_of(m) != k) throw std::runtime_error("cannot answer");
    return solve(m, v);
  };
  EXPECT_FALSE(predict::propagate(model, c, v0, base, fails_off_base).has_value());
}

// End to end: 16 noise realisations of three z(t) traces (1, 3, 6 m/s; 0.2 mm white noise) of a
// known model, each fitted with the right form; the fitted model then predicts 2 m/s (inside
// the range) and 9 m/s (beyond it). If the reported σ are honest the misses, in units of their
// σ, have an RMS near 1: 2 × 16 such ratios put it in [0.6, 1.5] unless σ is off by half or
// double. A fit that ends in a local minimum says so (its residuals are then far from white:
// sigma_inflation, the warning on correlated residuals); those are not the σ's fault and are
// left out, but at most 1 of the 16 may be (none is since the force-route start smooths z
// before differentiating it twice; 2 were before).
TEST(Uncertainty, FitsMissTheTruthByAboutTheirSigma) {
  const auto truth = two_regime_linear(1.6, 0.55, 0.012, 60.0);
  fitting::FitOptions options;
  options.weight_z = 0.01;  // one scale for every trace: the residuals share one variance
  double sum_sq = 0.0;
  int count = 0, stuck = 0;
  for (std::uint64_t seed = 1; seed <= 16; ++seed) {
    std::vector<fitting::Trace> traces;
    for (double v0 : {1.0, 3.0, 6.0}) {
      auto t = fitting::synthesize_trace(
          truth, v0, {.samples = 300, .noise_z = 2e-4, .seed = seed * 10 + std::uint64_t(v0)});
      t.v.clear();
      t.F.clear();
      traces.push_back(std::move(t));
    }
    const auto fit =
        fitting::fit_family(traces, fitting::ModelFamily("two-regime", "linear"), options);
    ASSERT_EQ(fit.covariance.size(), 16u) << "seed " << seed;
    if (fit.sigma_inflation > 1.5) {  // warned: the residuals are not noise, the fit is stuck
      ++stuck;
      continue;
    }
    for (std::size_t i = 0; i < 4; ++i)
      EXPECT_DOUBLE_EQ(std::sqrt(fit.covariance[i * 4 + i]), fit.parameters[i].sigma);
    models::ParameterCovariance c;
    for (const auto& p : fit.parameters) c.names.push_back(p.spec.name);
    c.matrix = fit.covariance;
    const auto model = fit.model(traces.front());
    for (double v0 : {2.0, 9.0}) {
      const auto base = solve(model, v0);
      const auto spread = predict::propagate(model, c, v0, base, solve);
      ASSERT_TRUE(spread.has_value());
      const double miss = (base.depth - solve(truth, v0).depth) / spread->depth;
      sum_sq += miss * miss;
      ++count;
    }
  }
  EXPECT_LE(stuck, 1) << "fits that ended in a local minimum";
  ASSERT_GT(count, 0);
  const double rms = std::sqrt(sum_sq / count);
  EXPECT_GT(rms, 0.6);
  EXPECT_LT(rms, 1.5);
  RecordProperty("rms_miss_in_sigma", std::to_string(rms));
  std::printf(
      "RMS miss of the predicted depth in units of its sigma: %.3f (%d predictions; %d "
      "of 16 fits stuck)\n",
      rms, count, stuck);
}

}  // namespace
}  // namespace gi
