// The scaling laws (models/scaling_law.hpp): Uehara's similarity exact where gravity is
// negligible, Katsuragi–Durian's factors as the paper states them, the fitted law exact on power
// laws, and the covariance carried with each.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "models/depth_space_solver.hpp"
#include "models/form_registry.hpp"
#include "models/scaling_law.hpp"

namespace gi::models {
namespace {

PonceletModel two_regime_exponential(double mass, double gravity) {
  auto h = make_velocity_drag("two-regime");
  h->set_parameters(std::vector{1.2, 0.5, 0.01});
  auto f = make_depth_resistance("exponential");
  f->set_parameters(std::vector{3.0, 0.02});
  return PonceletModel(mass, gravity, std::move(h), std::move(f));
}

double sphere_mass(double diameter, double density) {
  return density * std::numbers::pi * diameter * diameter * diameter / 6.0;
}

// Without gravity, z -> lambda z, t -> lambda t at the same v0 maps the Poncelet law onto itself
// when h/m and f/m scale by 1/lambda and lengths by lambda: the depth and the stopping time scale
// by lambda exactly, lambda = (mu/mu')(rho_p'/rho_p)^{1/2} (D'/D)^{2/3} as Uehara's law.
TEST(ScalingLaw, UeharaIsAnExactSimilarityWithoutGravity) {
  const ImpactSetup from{0.04, 1520.0, 1520.0, 0.45};
  const ImpactSetup to{0.02, 3040.0, 1520.0, 0.3};
  const PonceletModel model = two_regime_exponential(sphere_mass(0.04, 1520.0), 0.0);
  const auto* law = find_scaling_law("uehara");
  ASSERT_NE(law, nullptr);
  const ScaleFactors s = law->factors(from, to);
  const double lambda = (0.45 / 0.3) * std::sqrt(2.0) * std::cbrt(0.25);
  EXPECT_NEAR(s.length, lambda, 1e-14 * lambda);
  const auto t = transfer(model, nullptr, from, to, s);
  EXPECT_NEAR(t.model.mass, sphere_mass(0.02, 3040.0), 1e-15);
  const DepthSpaceSolver solver;
  for (double v0 : {1.0, 5.0, 20.0}) {
    const auto a = solver.solve(model, v0), b = solver.solve(t.model, v0);
    ASSERT_TRUE(a.stopped() && b.stopped());
    EXPECT_NEAR(b.depth / a.depth, lambda, 1e-9 * lambda) << v0;
    EXPECT_NEAR(b.time / a.time, lambda, 1e-8 * lambda) << v0;
  }
}

// h ∝ (m mu / D)(rho_g / rho_p), k ∝ (1/mu)(rho_p/rho_g)^{1/2} m g / D, lengths ∝ D: for the
// linear f, k itself; for the exponential f, f_inf = k lambda.
TEST(ScalingLaw, KatsuragiDurianScalesAsThePaperStatesIt) {
  const ImpactSetup from{0.04, 1520.0, 1520.0, 0.45};
  const ImpactSetup to{0.02, 7800.0, 2500.0, 0.6};
  const double m = sphere_mass(0.04, 1520.0), m1 = sphere_mass(0.02, 7800.0);
  const double h_ratio = (m1 * 0.6 / 0.02 * 2500.0 / 7800.0) / (m * 0.45 / 0.04 * 1520.0 / 1520.0);
  const double k_ratio = (std::sqrt(7800.0 / 2500.0) * m1 / (0.6 * 0.02)) /
                         (std::sqrt(1520.0 / 1520.0) * m / (0.45 * 0.04));
  const auto* law = find_scaling_law("katsuragi-durian");
  ASSERT_NE(law, nullptr);
  auto h = make_velocity_drag("constant");
  h->set_parameters(std::vector{0.8});
  auto f = make_depth_resistance("linear");
  f->set_parameters(std::vector{60.0});
  const PonceletModel linear(m, 9.81, std::move(h), std::move(f));
  const auto t = transfer(linear, nullptr, from, to, law->factors(from, to));
  EXPECT_NEAR(t.model.h->parameters()[0], 0.8 * h_ratio, 1e-13);
  EXPECT_NEAR(t.model.f->parameters()[0], 60.0 * k_ratio, 1e-10);
  const auto e =
      transfer(two_regime_exponential(m, 9.81), nullptr, from, to, law->factors(from, to));
  EXPECT_NEAR(e.model.f->parameter("lambda"), 0.02 * 0.5, 1e-15);
  EXPECT_NEAR(e.model.f->parameter("f_inf"), 3.0 * k_ratio * 0.5, 1e-12);
  EXPECT_NEAR(e.model.h->parameter("z_s"), 0.01 * 0.5, 1e-15);
}

// The same projectile is the identity, covariance included; another one scales the covariance
// by the factors of its two parameters.
TEST(ScalingLaw, TheCovarianceScalesWithItsParameters) {
  const ImpactSetup from{0.04, 1520.0, 1520.0, 0.45};
  const PonceletModel model = two_regime_exponential(sphere_mass(0.04, 1520.0), 9.81);
  const ParameterCovariance c{{"h.h1", "f.lambda"}, {4e-4, 1e-6, 1e-6, 9e-8}};
  for (const auto& law : scaling_laws()) {
    const auto same = transfer(model, &c, from, from, law.factors(from, from));
    EXPECT_EQ(same.model.describe(), model.describe()) << law.name;
    EXPECT_EQ(same.covariance->matrix, c.matrix) << law.name;
    const ImpactSetup to{0.02, 1520.0, 1520.0, 0.45};
    const ScaleFactors s = law.factors(from, to);
    const auto t = transfer(model, &c, from, to, s);
    EXPECT_NEAR(t.covariance->at(0, 0), 4e-4 * s.h * s.h, 1e-18) << law.name;
    EXPECT_NEAR(t.covariance->at(0, 1), 1e-6 * s.h * s.length, 1e-20) << law.name;
    EXPECT_NEAR(t.covariance->at(1, 1), 9e-8 * s.length * s.length, 1e-22) << law.name;
  }
}

// Models whose parameters are exact power laws of D: the fitted law recovers the exponents and
// the model at a third diameter; a parameter's relative variance there is (1-s)² r1² + s² r2²
// for two calibrations, s = log(D/D1) / log(D2/D1).
TEST(ScalingLaw, TheFittedLawIsExactOnPowerLawsAndPropagatesTheCalibrations) {
  const std::vector<double> exponents{0.3, 1.8, 1.0, 3.4, 1.7};  // h1, h2, z_s, f_inf, lambda
  const std::vector<double> base{1.2, 0.5, 0.01, 3.0, 0.02};
  auto at = [&](double d) {
    PonceletModel m = two_regime_exponential(sphere_mass(d, 1520.0), 9.81);
    std::vector<double> h, f;
    for (int i = 0; i < 5; ++i)
      (i < 3 ? h : f).push_back(base[i] * std::pow(d / 0.04, exponents[i]));
    m.h->set_parameters(h);
    m.f->set_parameters(f);
    return m;
  };
  const std::vector<PonceletModel> models{at(0.04), at(0.02)};
  const ParameterCovariance c1{{"h.h1"}, {1e-4 * 1.2 * 1.2}};  // 1 %
  const double h1_small = 1.2 * std::pow(0.5, 0.3);
  const ParameterCovariance c2{{"h.h1"}, {4e-4 * h1_small * h1_small}};  // 2 %
  const std::vector<const ParameterCovariance*> covariances{&c1, &c2};
  const std::vector<double> diameters{0.04, 0.02};
  const auto fit = fit_size_law(models, covariances, diameters, 0.03);
  for (std::size_t i = 0; i < exponents.size(); ++i)
    EXPECT_NEAR(fit.exponents[i], exponents[i], 1e-12) << fit.names[i];
  const PonceletModel expected = at(0.03);
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_NEAR(fit.result.model.h->parameters()[i], expected.h->parameters()[i],
                1e-13 * expected.h->parameters()[i]);
  EXPECT_NEAR(fit.result.model.mass, expected.mass, 1e-15);
  const double s = std::log(0.03 / 0.04) / std::log(0.02 / 0.04);
  const double rel = std::sqrt((1 - s) * (1 - s) * 1e-4 + s * s * 4e-4);
  const double h1 = fit.result.model.h->parameters()[0];
  EXPECT_NEAR(std::sqrt(fit.result.covariance->at(0, 0)) / h1, rel, 1e-12);
  // One diameter twice is not a law.
  const std::vector<double> same{0.04, 0.04};
  EXPECT_THROW(fit_size_law(models, covariances, same, 0.03), std::invalid_argument);
}

}  // namespace
}  // namespace gi::models
