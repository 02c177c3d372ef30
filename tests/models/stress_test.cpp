// Stress: extreme but legal parameters (h/m up to 1e4 per metre, k/m up to 1e8, v0 from 1e-6
// to 1e3 m/s, z_s at 0 and beyond the depth). Every case must end, in bounded work, with a
// finite answer on which CVODE and the depth-space path agree, or with a clear exception
// (a message that names the problem); never a hang, never a NaN.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "models/cvode_integrator.hpp"
#include "models/depth_space_solver.hpp"
#include "models/form_registry.hpp"
#include "tests/models/test_models.hpp"

namespace gi::models {
namespace {

using testing::g;
using testing::mass;

struct Case {
  std::string h_form;  // "constant" or "two-regime"
  double h1_per_m = 0.0, h2_per_m = 0.0;  // h / m, 1/m
  double z_s = 0.0;                       // m (two-regime)
  std::string f_form;
  double f1 = 0.0, f2 = 0.0;  // k / m (1/s^2 or 1/(m s^2)), or f_inf / m (m/s^2) and lambda (m)
  double v0 = 0.0;
  std::string label() const {
    char buf[200];
    std::snprintf(buf, sizeof buf, "h=%s(%g,%g,z_s=%g)/m f=%s(%g,%g) v0=%g", h_form.c_str(),
                  h1_per_m, h2_per_m, z_s, f_form.c_str(), f1, f2, v0);
    return buf;
  }
};

PonceletModel build(const Case& c) {
  auto h = make_velocity_drag(c.h_form);
  if (c.h_form == "constant") {
    h->set_parameter("h", c.h1_per_m * mass);
  } else {
    h->set_parameter("h1", c.h1_per_m * mass);
    h->set_parameter("h2", c.h2_per_m * mass);
    h->set_parameter("z_s", c.z_s);
  }
  auto f = make_depth_resistance(c.f_form);
  if (c.f_form == "linear" || c.f_form == "quadratic") f->set_parameter("k", c.f1 * mass);
  if (c.f_form == "exponential") {
    f->set_parameter("f_inf", c.f1 * mass);
    f->set_parameter("lambda", c.f2);
  }
  return PonceletModel(mass, g, std::move(h), std::move(f));
}

std::vector<Case> constant_h_cases() {
  std::vector<Case> out;
  const double h_per_m[] = {0.0, 1e-3, 1.0, 1e2, 1e4};
  const double speeds[] = {1e-6, 1e-3, 1.0, 30.0, 1e3};
  struct F {
    const char* form;
    double a, b;
  };
  const F fs[] = {{"none", 0, 0},           {"linear", 1e-2, 0},       {"linear", 1.0, 0},
                  {"linear", 1e4, 0},       {"linear", 1e8, 0},        {"quadratic", 1.0, 0},
                  {"quadratic", 1e4, 0},    {"quadratic", 1e8, 0},     {"exponential", 2 * g, 1e-4},
                  {"exponential", 1e3, 1e-2}, {"exponential", 1e6, 1.0}};
  for (double h : h_per_m)
    for (const auto& f : fs)
      for (double v0 : speeds) out.push_back({"constant", h, 0.0, 0.0, f.form, f.a, f.b, v0});
  return out;
}

// Two-regime h with the switch at the surface, inside the path, and far beyond the depth.
std::vector<Case> two_regime_cases() {
  std::vector<Case> out;
  const double pairs[][2] = {{1e4, 1e-3}, {1e-3, 1e4}, {1.0, 1e2}, {0.0, 1e4}};
  const double switches[] = {0.0, 1e-6, 1e-3, 0.1, 1e3};
  const double speeds[] = {1e-6, 1.0, 1e3};
  for (const auto& p : pairs)
    for (double z_s : switches)
      for (double v0 : speeds) {
        out.push_back({"two-regime", p[0], p[1], z_s, "linear", 1e4, 0, v0});
        out.push_back({"two-regime", p[0], p[1], z_s, "none", 0, 0, v0});
        out.push_back({"two-regime", p[0], p[1], z_s, "exponential", 1e3, 1e-2, v0});
      }
  return out;
}

// The agreement expected of CVODE at rtol 1e-10 against the exact path: relative, with an
// absolute floor for depths and times that are themselves near zero.
void expect_close(double cvode, double exact, double scale, const std::string& what,
                  const std::string& label) {
  EXPECT_NEAR(cvode, exact, 1e-6 * std::abs(exact) + 1e-9 * scale) << what << ": " << label;
}

void run(const Case& c) {
  const auto model = build(c);
  ASSERT_TRUE(model.validate().empty()) << c.label();
  const SolveLimits limits{.max_depth = 10.0, .max_time = 100.0};
  const DepthSpaceSolver exact;
  ImpactResult a;
  try {
    a = exact.solve(model, c.v0, limits);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "exact path threw on legal input: " << e.what() << " (" << c.label() << ")";
    return;
  }
  ASSERT_TRUE(std::isfinite(a.depth) && std::isfinite(a.time) && std::isfinite(a.final_speed))
      << c.label();
  EXPECT_GE(a.depth, 0.0) << c.label();
  EXPECT_GE(a.time, 0.0) << c.label();
  EXPECT_LE(a.depth, limits.max_depth) << c.label();
  EXPECT_LE(a.time, limits.max_time) << c.label();

  // Tolerances scaled to the impact: depth to the larger of the exact depth and the free-fall
  // distance v0^2/2g, so that micro-depths get a matching absolute tolerance.
  const double depth_scale = std::max({a.depth, c.v0 * c.v0 / (2 * g), 1e-12});
  CvodeIntegrator cvode(CvodeOptions{.rel_tol = 1e-10,
                                     .depth_abs_tol = 1e-14 * depth_scale,
                                     .speed_abs_tol = 1e-14 * std::max(c.v0, 1e-6),
                                     .max_steps = 200000});
  ImpactResult b;
  try {
    b = cvode.integrate(model, c.v0, limits);
  } catch (const std::runtime_error& e) {
    // Adams may give up on a stiff stretch (a long fall at terminal speed) with a message that
    // says so and names the remedy; BDF must then get the answer.
    const std::string what = e.what();
    ASSERT_NE(what.find("use the BDF method"), std::string::npos) << what << " (" << c.label() << ")";
    CvodeOptions bdf = cvode.options();
    bdf.method = CvodeMethod::bdf;
    b = CvodeIntegrator(bdf).integrate(model, c.v0, limits);
  }
  ASSERT_TRUE(std::isfinite(b.depth) && std::isfinite(b.time)) << c.label();
  EXPECT_EQ(a.end, b.end) << c.label();
  expect_close(b.depth, a.depth, depth_scale, "depth", c.label());
  expect_close(b.time, a.time, std::max(a.time, 1e-12), "t_stop", c.label());
  EXPECT_EQ(a.switch_times.size(), b.switch_times.size()) << c.label();
}

TEST(ModelStress, ConstantDragAtExtremeParametersAndSpeeds) {
  for (const auto& c : constant_h_cases()) run(c);
}

TEST(ModelStress, TwoRegimeWithSwitchAtSurfaceInsideAndBeyondTheDepth) {
  for (const auto& c : two_regime_cases()) run(c);
}

// The switch at z_s = 0 is the same as a constant h2; beyond the depth, a constant h1.
TEST(ModelStress, SwitchAtTheEndsReducesToConstantDrag) {
  const DepthSpaceSolver exact;
  for (double v0 : {1e-3, 1.0, 1e3}) {
    Case at_surface{"two-regime", 1e2, 1.0, 0.0, "linear", 1e4, 0, v0};
    Case constant2{"constant", 1.0, 0.0, 0.0, "linear", 1e4, 0, v0};
    Case beyond{"two-regime", 1e2, 1.0, 1e3, "linear", 1e4, 0, v0};
    Case constant1{"constant", 1e2, 0.0, 0.0, "linear", 1e4, 0, v0};
    const auto a = exact.solve(build(at_surface), v0), b = exact.solve(build(constant2), v0);
    EXPECT_DOUBLE_EQ(a.depth, b.depth) << v0;
    EXPECT_NEAR(a.time, b.time, 1e-12 * b.time) << v0;
    const auto c = exact.solve(build(beyond), v0), d = exact.solve(build(constant1), v0);
    EXPECT_DOUBLE_EQ(c.depth, d.depth) << v0;
    EXPECT_NEAR(c.time, d.time, 1e-12 * d.time) << v0;
    EXPECT_TRUE(c.switch_times.empty());
  }
}

// Illegal values are refused with a message naming the parameter, never solved into a NaN.
TEST(ModelStress, IllegalValuesAreRefusedByName) {
  const DepthSpaceSolver exact;
  CvodeIntegrator cvode;
  Case c{"constant", 1.0, 0.0, 0.0, "linear", 1.0, 0, 1.0};
  const auto model = build(c);
  for (double v0 : {-1.0, std::nan(""), HUGE_VAL}) {
    EXPECT_THROW(exact.solve(model, v0), std::invalid_argument);
    EXPECT_THROW(cvode.integrate(model, v0), std::invalid_argument);
  }
  for (double bad : {-1.0, std::nan(""), HUGE_VAL}) {
    Case b = c;
    b.h1_per_m = bad;
    const auto m = build(b);
    const auto errors = m.validate();
    ASSERT_FALSE(errors.empty()) << bad;
    EXPECT_NE(errors.front().find("h = "), std::string::npos) << errors.front();
    EXPECT_THROW(exact.solve(m, 1.0), std::invalid_argument);
    EXPECT_THROW(cvode.integrate(m, 1.0), std::invalid_argument);
  }
}

}  // namespace
}  // namespace gi::models
