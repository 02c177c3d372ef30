// Properties that every registered form must have, checked over the whole registry.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "models/form_registry.hpp"

namespace gi::models {
namespace {

// Representative valid parameters: each spec's lower bound plus a positive offset.
std::vector<double> sample_parameters(const ParametricForm& form, double scale) {
  std::vector<double> values;
  for (const auto& spec : form.parameter_specs()) values.push_back(spec.lower + scale);
  return values;
}

class DepthForms : public ::testing::TestWithParam<std::string_view> {};

TEST_P(DepthForms, ZeroAtSurfaceNonNegativeAndNonDecreasing) {
  auto f = make_depth_resistance(GetParam());
  ASSERT_TRUE(f);
  for (double scale : {0.01, 1.0, 250.0}) {
    f->set_parameters(sample_parameters(*f, scale));
    ASSERT_TRUE(f->validate().empty());
    EXPECT_EQ(f->force(0.0), 0.0);
    double previous = 0.0;
    for (double z = 0.0; z <= 1.0; z += 1e-3) {
      const double value = f->force(z);
      EXPECT_GE(value, 0.0);
      EXPECT_GE(value, previous - 1e-15 * std::abs(previous));
      EXPECT_LE(value, f->limit_force() * (1 + 1e-15));
      previous = value;
    }
  }
}

TEST_P(DepthForms, SlopeMatchesFiniteDifference) {
  auto f = make_depth_resistance(GetParam());
  f->set_parameters(sample_parameters(*f, 0.05));
  for (double z : {0.003, 0.02, 0.07}) {
    const double step = 1e-6;
    const double fd = (f->force(z + step) - f->force(z - step)) / (2 * step);
    EXPECT_NEAR(f->force_slope(z), fd, 1e-6 * (1.0 + std::abs(fd))) << z;
  }
}

TEST_P(DepthForms, DecayedIntegralAgreesWithQuadrature) {
  auto f = make_depth_resistance(GetParam());
  f->set_parameters(sample_parameters(*f, 0.03));
  for (double a : {0.0, 0.5, 40.0, 3e3}) {
    // Deep, across, and far above the scale of the forms' parameters (relative accuracy must
    // hold where f is a tiny fraction of its scale, too).
    for (auto [z0, z1] : {std::pair{0.0, 0.05}, std::pair{0.012, 0.013}, std::pair{0.02, 0.3},
                          std::pair{0.0, 1e-6}, std::pair{1e-7, 1e-4}, std::pair{1e-3, 1.4e-3},
                          std::pair{1.4e-3, 1.6e-3}, std::pair{0.05, 0.0500001}}) {
      const double closed = f->decayed_integral(a, z0, z1);
      const double numeric = f->decayed_integral_by_quadrature(a, z0, z1);
      EXPECT_NEAR(closed, numeric, 1e-12 * std::abs(numeric) + 1e-300)
          << GetParam() << " a=" << a << " [" << z0 << "," << z1 << "]";
    }
  }
}

// The exponential form's closed form takes the erf difference one of four ways, by where the
// completed square's centre c = aλ/2 lies against z0/λ and z1/λ (and the fourth, c > z1/λ + 25,
// with each term scaled apart). Every way, and both sides of each switch, against quadrature.
TEST(ExponentialForm, DecayedIntegralOnEveryBranchAgreesWithQuadrature) {
  auto f = make_depth_resistance("exponential");
  const double lambda = 0.01;
  f->set_parameters(std::vector{2.0, lambda});
  for (double c : {0.0, 0.3, 3.0, 24.0, 24.99, 25.01, 27.0, 60.0}) {
    const double a = 2.0 * c / lambda;
    for (auto [y0, y1] : {std::pair{0.0, 0.5}, std::pair{0.0, 3.0}, std::pair{0.5, 2.5},
                          std::pair{2.0, 5.0}, std::pair{0.0, 30.0}, std::pair{1.0, 26.0},
                          std::pair{c - 1.0, c + 1.0}, std::pair{c + 0.5, c + 4.0},
                          std::pair{c - 26.0, c - 25.02}, std::pair{c - 30.0, c - 24.98}}) {
      if (y0 < 0.0 || !(y1 > y0)) continue;
      const double z0 = y0 * lambda, z1 = y1 * lambda;
      const double numeric = f->decayed_integral_by_quadrature(a, z0, z1);
      const double closed = f->decayed_integral(a, z0, z1);
      ASSERT_TRUE(std::isfinite(closed)) << "c=" << c << " [" << y0 << "," << y1 << "]";
      EXPECT_NEAR(closed, numeric, 1e-12 * std::abs(numeric) + 1e-300)
          << "c=" << c << " [" << y0 << "," << y1 << "] (z / lambda)";
    }
  }
}

// From the surface (z0 = 0) a thin interval takes a double power series in (z1/λ)² and a z1
// instead of the Hermite expansion about z1: both agree with quadrature, and with each other to
// a few ulps (z0 = 1e-300 takes the general thin path and changes the integral by ~1e-300 f').
TEST(ExponentialForm, SurfaceSeriesAgreesWithQuadratureAndTheGeneralThinPath) {
  auto f = make_depth_resistance("exponential");
  const double lambda = 0.02;
  f->set_parameters(std::vector{3.0, lambda});
  for (double q : {1e-7, 1e-4, 0.01, 0.05, 0.099}) {
    for (double x : {0.0, 1e-6, 0.01, 0.1, 0.25, 0.3}) {
      const double length = q * lambda, a = x / length;
      const double surface = f->decayed_integral(a, 0.0, length);
      const double general = f->decayed_integral(a, 1e-300, length);
      const double numeric = f->decayed_integral_by_quadrature(a, 0.0, length);
      EXPECT_NEAR(surface, numeric, 5e-14 * numeric) << "q=" << q << " x=" << x;
      EXPECT_NEAR(surface, general, 2e-14 * general) << "q=" << q << " x=" << x;
    }
  }
}

TEST_P(DepthForms, ValidateRejectsOutOfRangeAndNonFinite) {
  auto f = make_depth_resistance(GetParam());
  const auto specs = f->parameter_specs();
  for (std::size_t i = 0; i < specs.size(); ++i) {
    for (double bad : {specs[i].lower - 1.0, std::numeric_limits<double>::quiet_NaN(),
                       std::numeric_limits<double>::infinity()}) {
      auto values = sample_parameters(*f, 1.0);
      values[i] = bad;
      f->set_parameters(values);
      const auto errors = f->validate("f.");
      ASSERT_EQ(errors.size(), 1u) << GetParam() << " " << specs[i].name << " = " << bad;
      EXPECT_NE(errors[0].find(std::string("f.") + std::string(specs[i].name)), std::string::npos);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Registry, DepthForms, ::testing::ValuesIn(depth_resistance_forms()),
                         [](const auto& info) { return std::string(info.param); });

class DragForms : public ::testing::TestWithParam<std::string_view> {};

TEST_P(DragForms, RegionsStartAtSurfaceAndIncrease) {
  auto h = make_velocity_drag(GetParam());
  ASSERT_TRUE(h);
  h->set_parameters(sample_parameters(*h, 0.02));
  ASSERT_TRUE(h->validate().empty());
  EXPECT_EQ(h->region_start(0), 0.0);
  for (int i = 1; i < h->region_count(); ++i) EXPECT_GT(h->region_start(i), h->region_start(i - 1));
  for (int i = 0; i < h->region_count(); ++i) EXPECT_GE(h->coefficient(i), 0.0);
}

TEST_P(DragForms, ValidateRejectsNegative) {
  auto h = make_velocity_drag(GetParam());
  const auto specs = h->parameter_specs();
  for (std::size_t i = 0; i < specs.size(); ++i) {
    auto values = sample_parameters(*h, 1.0);
    values[i] = -1.0;
    h->set_parameters(values);
    EXPECT_EQ(h->validate().size(), 1u);
  }
}

INSTANTIATE_TEST_SUITE_P(Registry, DragForms, ::testing::ValuesIn(velocity_drag_forms()),
                         [](const auto& info) {
                           std::string name(info.param);
                           for (char& c : name)
                             if (c == '-') c = '_';
                           return name;
                         });

TEST(Registry, UnknownNamesGiveNullAndTheListNamesAll) {
  EXPECT_EQ(make_depth_resistance("cubic"), nullptr);
  EXPECT_EQ(make_velocity_drag("three-regime"), nullptr);
  EXPECT_EQ(join_names(depth_resistance_forms()), "none, linear, quadratic, exponential");
  EXPECT_EQ(join_names(velocity_drag_forms()), "constant, two-regime");
}

}  // namespace
}  // namespace gi::models
