// Both solvers against the closed-form solutions, and against each other.

#include "models/closed_forms.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <thread>
#include <vector>

#include "models/cvode_integrator.hpp"
#include "models/depth_space_solver.hpp"
#include "models/quadrature.hpp"
#include "tests/models/test_models.hpp"

namespace gi::models {
namespace {

using namespace gi::models::testing;

TEST(LambertW, InvertsWExpW) {
  for (double w : {-0.999, -0.9, -0.5, -1e-3, 1e-8, 0.3, 1.0, 5.0, 40.0}) {
    const double x = w * std::exp(w);
    EXPECT_NEAR(lambert_w0(x), w, 1e-12 * (1 + std::abs(w)) + (w < -0.99 ? 1e-7 : 0.0)) << w;
  }
  EXPECT_NEAR(lambert_w0(-1.0 / std::numbers::e), -1.0, 1e-7);
}

struct Speeds : ::testing::TestWithParam<double> {};

TEST_P(Speeds, KatsuragiDurianLambertW) {
  const double v0 = GetParam(), h = 0.35, k = 60.0;
  const auto model = make_model(ConstantDrag(h), LinearResistance(k));
  const double d = katsuragi_durian_depth(mass, g, h, k, v0);
  const auto exact = DepthSpaceSolver().solve(model, v0);
  ASSERT_TRUE(exact.stopped());
  EXPECT_NEAR(exact.depth, d, 1e-12 * d);
  CvodeIntegrator cvode(CvodeOptions{.rel_tol = 1e-11});
  const auto numeric = cvode.integrate(model, v0);
  ASSERT_TRUE(numeric.stopped());
  EXPECT_NEAR(numeric.depth, d, 1e-8 * d);
  EXPECT_NEAR(numeric.time, exact.time, 1e-8 * exact.time);
}

TEST_P(Speeds, ConstantResistancePoncelet) {
  const double v0 = GetParam(), h = 0.2, f0 = 3.0;
  const auto model = make_model(ConstantDrag(h), ConstantResistance(f0));
  const double d = constant_resistance_depth(mass, g, h, f0, v0);
  const double t = constant_resistance_time(mass, g, h, f0, v0);
  const auto exact = DepthSpaceSolver().solve(model, v0);
  ASSERT_TRUE(exact.stopped());
  // v0 = 0 stops at once (d = t = 0): there the bounds are absolute.
  EXPECT_NEAR(exact.depth, d, 1e-12 * d + 1e-15);
  EXPECT_NEAR(exact.time, t, 1e-11 * t + 1e-12);
  CvodeIntegrator cvode(CvodeOptions{.rel_tol = 1e-11});
  const auto numeric = cvode.integrate(model, v0);
  // As above stops at once (d = t = 0): there the bound is absolute.
  EXPECT_NEAR(numeric.depth, d, 1e-8 * d + 1e-15);
  EXPECT_NEAR(numeric.time, t, 1e-8 * t + 1e-12);
}

TEST_P(Speeds, NoInertialDragWithLinearResistanceIsAnOscillatorHalfSwing) {
  const double v0 = GetParam(), k = 250.0;
  const auto model = make_model(ConstantDrag(0.0), LinearResistance(k));
  const double d = oscillator_depth(mass, g, k, v0);
  const double t = oscillator_time(mass, g, k, v0);
  const auto exact = DepthSpaceSolver().solve(model, v0);
  EXPECT_NEAR(exact.depth, d, 1e-12 * d);
  EXPECT_NEAR(exact.time, t, 1e-11 * t);
  for (auto method : {CvodeMethod::adams, CvodeMethod::bdf}) {
    CvodeIntegrator cvode(CvodeOptions{.method = method, .rel_tol = 1e-11});
    const auto numeric = cvode.integrate(model, v0);
    EXPECT_NEAR(numeric.depth, d, 1e-8 * d);
    EXPECT_NEAR(numeric.time, t, 1e-8 * t);
  }
}

TEST_P(Speeds, NoResistanceSinksAtTerminalSpeedUntilTheLimit) {
  const double v0 = GetParam(), h = 0.5;
  const auto model = make_model(ConstantDrag(h), NoResistance());
  SolveLimits depth_bound{.max_depth = 0.4, .max_time = 100.0};
  const auto exact = DepthSpaceSolver().solve(model, v0, depth_bound);
  EXPECT_EQ(exact.end, ImpactEnd::depth_limit);
  EXPECT_DOUBLE_EQ(exact.depth, 0.4);
  // The closed form at the solver's time gives the bound's depth and speed back.
  EXPECT_NEAR(terminal_sink_depth(mass, g, h, v0, exact.time), 0.4, 1e-11);
  EXPECT_NEAR(terminal_sink_speed(mass, g, h, v0, exact.time), exact.final_speed,
              1e-11 * exact.final_speed);

  SolveLimits time_bound{.max_depth = 10.0, .max_time = 0.3};
  const auto by_time = DepthSpaceSolver().solve(model, v0, time_bound);
  EXPECT_EQ(by_time.end, ImpactEnd::time_limit);
  const double z = terminal_sink_depth(mass, g, h, v0, 0.3);
  EXPECT_NEAR(by_time.depth, z, 1e-11 * z);

  CvodeIntegrator cvode(CvodeOptions{.rel_tol = 1e-11});
  const auto numeric = cvode.integrate(model, v0, time_bound);
  EXPECT_EQ(numeric.end, ImpactEnd::time_limit);
  EXPECT_DOUBLE_EQ(numeric.time, 0.3);
  EXPECT_NEAR(numeric.depth, z, 1e-8 * z);
  EXPECT_NEAR(numeric.final_speed, terminal_sink_speed(mass, g, h, v0, 0.3), 1e-8);
  const auto numeric_depth = cvode.integrate(model, v0, depth_bound);
  EXPECT_EQ(numeric_depth.end, ImpactEnd::depth_limit);
  EXPECT_NEAR(numeric_depth.depth, 0.4, 1e-9);
  EXPECT_NEAR(numeric_depth.time, exact.time, 1e-8 * exact.time);
}

INSTANTIATE_TEST_SUITE_P(Impacts, Speeds, ::testing::Values(0.0, 0.3, 1.0, 5.0, 15.0, 60.0));

// Two-regime h with linear f: region by region the linear ODE for u = v^2 has the particular
// solution u_p = -(c/a) z + beta; u(z_s) from region 1 starts region 2, whose root is the
// Lambert-W depth of a shifted Katsuragi–Durian problem. The time is an independent
// quadrature of this closed-form u.
struct TwoRegimeCase {
  double h1, h2, z_s, k, v0;
};

class TwoRegime : public ::testing::TestWithParam<TwoRegimeCase> {};

// u' + a u = q0 - c (z - z0), u(z0) = u0.
double closed_u(double a, double c, double q0, double z0, double u0, double z) {
  const double beta = (q0 + c / a) / a;  // u_p(z0)
  // u(z) = u_p(z) + (u0 - u_p(z0)) e^{-a (z - z0)}, u_p(z) = beta - (c/a)(z - z0)
  return beta - c / a * (z - z0) + (u0 - beta) * std::exp(-a * (z - z0));
}

TEST_P(TwoRegime, MatchesRegionwiseClosedForm) {
  const auto p = GetParam();
  const auto model = make_model(TwoRegimeDrag(p.h1, p.h2, p.z_s), LinearResistance(p.k));
  const double a1 = 2 * p.h1 / mass, a2 = 2 * p.h2 / mass, c = 2 * p.k / mass;
  // Region 1 (f = k z): u' + a1 u = 2g - c z  =>  shifted problem at z0 = 0.
  const double u_s = closed_u(a1, c, 2 * g, 0.0, p.v0 * p.v0, p.z_s);
  ASSERT_GT(u_s, 0.0);
  // Region 2: u' + a2 u = (2g - c z_s) - c (z - z_s). Depth by Lambert W in the shifted
  // frame: an effective gravity g' = g - k z_s / m and entry speed sqrt(u_s).
  const double g_eff = g - p.k * p.z_s / mass;
  const double d = p.z_s + katsuragi_durian_depth(mass, g_eff, p.h2, p.k, std::sqrt(u_s));
  // Time: quadrature of the closed-form u (z = smoothstep substitution on each region).
  auto time_over = [&](double z0, double z1, auto&& u) {
    const double L = z1 - z0;
    return integrate_adaptive(
               [&](double s) {
                 const double z = z0 + L * s * s * (3 - 2 * s);
                 const double uz = u(z);
                 return uz > 0 ? 6 * L * s * (1 - s) / std::sqrt(uz) : 0.0;
               },
               0.0, 1.0, 1e-12)
        .value;
  };
  const double t_s =
      time_over(0.0, p.z_s, [&](double z) { return closed_u(a1, c, 2 * g, 0.0, p.v0 * p.v0, z); });
  const double t = t_s + time_over(p.z_s, d, [&](double z) {
                     return closed_u(a2, c, 2 * g - c * p.z_s, p.z_s, u_s, z);
                   });

  const auto exact = DepthSpaceSolver().solve(model, p.v0);
  ASSERT_TRUE(exact.stopped());
  EXPECT_NEAR(exact.depth, d, 1e-11 * d);
  EXPECT_NEAR(exact.time, t, 1e-9 * t);
  ASSERT_EQ(exact.switch_times.size(), 1u);
  EXPECT_NEAR(exact.switch_times[0], t_s, 1e-9 * t_s);
  EXPECT_NEAR(exact.switch_speeds[0], std::sqrt(u_s), 1e-11 * std::sqrt(u_s));

  for (auto method : {CvodeMethod::adams, CvodeMethod::bdf}) {
    CvodeIntegrator cvode(CvodeOptions{.method = method, .rel_tol = 1e-11});
    const auto numeric = cvode.integrate(model, p.v0);
    ASSERT_TRUE(numeric.stopped());
    EXPECT_NEAR(numeric.depth, exact.depth, 1e-8 * exact.depth);
    EXPECT_NEAR(numeric.time, exact.time, 1e-8 * exact.time);
    ASSERT_EQ(numeric.switch_times.size(), 1u);
    EXPECT_NEAR(numeric.switch_times[0], t_s, 1e-8 * t_s);
  }
}

// The solver keeps nothing between queries: a query must give the bits of the same query made
// first on a fresh thread whatever came before it: the same model at other speeds,
// models that differ in one parameter by one ulp, and forms of another type with the same
// parameter values (linear and quadratic f, both one k).
TEST(TwoRegime, QueriesGiveTheSameBitsWhateverCameBefore) {
  std::vector<PonceletModel> models;
  for (double k : {60.0, std::nextafter(60.0, 100.0)}) {
    models.push_back(make_model(TwoRegimeDrag(1.6, 0.55, 0.012), LinearResistance(k)));
    models.push_back(make_model(TwoRegimeDrag(1.6, 0.55, 0.012), QuadraticResistance(k)));
  }
  for (double lambda : {0.02, std::nextafter(0.02, 1.0)})
    models.push_back(
        make_model(TwoRegimeDrag(1.6, 0.55, 0.012), ExponentialResistance(3.0, lambda)));
  const std::vector<double> speeds{1.0, 4.0, 9.5, 2.0, 7.0};
  // Fresh: each query on a thread of its own.
  std::vector<ImpactResult> fresh;
  for (const auto& model : models)
    for (double v0 : speeds) {
      std::thread([&] { fresh.push_back(DepthSpaceSolver().solve(model, v0)); }).join();
      ASSERT_TRUE(fresh.back().stopped());
      ASSERT_GT(fresh.back().depth, 0.012);  // passes region 1 whole
    }
  // The same queries on this thread in three orders: by model, by speed, and backwards.
  const DepthSpaceSolver solver;
  auto check = [&](std::size_t mi, std::size_t vi, const char* order) {
    const auto r = solver.solve(models[mi], speeds[vi]);
    const auto& f = fresh[mi * speeds.size() + vi];
    EXPECT_EQ(r.depth, f.depth) << order << " model " << mi << " v0 " << speeds[vi];
    EXPECT_EQ(r.time, f.time) << order << " model " << mi << " v0 " << speeds[vi];
    ASSERT_EQ(r.switch_times.size(), 1u);
    EXPECT_EQ(r.switch_times[0], f.switch_times[0]) << order << " model " << mi;
  };
  for (std::size_t mi = 0; mi < models.size(); ++mi)
    for (std::size_t vi = 0; vi < speeds.size(); ++vi) check(mi, vi, "by model");
  for (std::size_t vi = 0; vi < speeds.size(); ++vi)
    for (std::size_t mi = 0; mi < models.size(); ++mi) check(mi, vi, "by speed");
  for (std::size_t i = models.size() * speeds.size(); i-- > 0;)
    check(i / speeds.size(), i % speeds.size(), "backwards");
  // One ulp of k or lambda changes the answer: the memo did not hand one model's terms to another.
  EXPECT_NE(fresh[0].time, fresh[2 * speeds.size()].time);
  EXPECT_NE(fresh[4 * speeds.size()].time, fresh[5 * speeds.size()].time);
}

INSTANTIATE_TEST_SUITE_P(Cases, TwoRegime,
                         ::testing::Values(TwoRegimeCase{1.6, 0.55, 0.012, 60.0, 5.0},
                                           TwoRegimeCase{0.9, 0.3, 0.004, 150.0, 2.0},
                                           TwoRegimeCase{2.5, 0.1, 0.02, 20.0, 10.0},
                                           TwoRegimeCase{0.2, 1.5, 0.01, 80.0, 3.0}),
                         [](const auto& info) { return "case" + std::to_string(info.index); });

}  // namespace
}  // namespace gi::models
