// CVODE against the depth-space path over every combination of registered forms, at tight
// tolerances, and the dense output against the exact u(z).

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

// A physically sensible parameter set for each form (the paper's D = 10 d_g projectile).
PonceletModel model_for(std::string_view h_form, std::string_view f_form) {
  auto h = make_velocity_drag(h_form);
  if (h_form == "constant") h->set_parameter("h", 0.6);
  if (h_form == "two-regime") {
    h->set_parameter("h1", 1.6);
    h->set_parameter("h2", 0.55);
    h->set_parameter("z_s", 0.012);
  }
  auto f = make_depth_resistance(f_form);
  if (f_form == "linear") f->set_parameter("k", 60.0);
  if (f_form == "quadratic") f->set_parameter("k", 4000.0);
  if (f_form == "exponential") {
    f->set_parameter("f_inf", 3.0);
    f->set_parameter("lambda", 0.02);
  }
  return PonceletModel(mass, g, std::move(h), std::move(f));
}

struct Combination {
  std::string_view h, f;
};

class EveryCombination : public ::testing::TestWithParam<Combination> {};

TEST_P(EveryCombination, CvodeMatchesDepthSpaceTo1e8) {
  const auto model = model_for(GetParam().h, GetParam().f);
  const bool stops = model.f->limit_force() > mass * g;
  const SolveLimits limits{.max_depth = 0.5, .max_time = 2.0};
  DepthSpaceSolver exact;
  for (auto method : {CvodeMethod::adams, CvodeMethod::bdf}) {
    CvodeIntegrator cvode(CvodeOptions{.method = method, .rel_tol = 1e-11});
    for (double v0 : {0.5, 2.0, 5.0, 10.0}) {
      const auto a = exact.solve(model, v0, limits);
      const auto b = cvode.integrate(model, v0, limits);
      EXPECT_EQ(a.end, b.end) << v0;
      EXPECT_EQ(a.stopped(), stops);
      EXPECT_NEAR(b.depth, a.depth, 1e-8 * a.depth) << v0;
      EXPECT_NEAR(b.time, a.time, 1e-8 * a.time) << v0;
      ASSERT_EQ(a.switch_times.size(), b.switch_times.size());
      for (std::size_t i = 0; i < a.switch_times.size(); ++i) {
        EXPECT_NEAR(b.switch_times[i], a.switch_times[i], 1e-8 * a.switch_times[i]);
        EXPECT_NEAR(b.switch_speeds[i], a.switch_speeds[i], 1e-8 * v0);
      }
    }
  }
}

TEST_P(EveryCombination, DenseOutputFollowsTheExactSpeedDepthRelation) {
  const auto model = model_for(GetParam().h, GetParam().f);
  const double v0 = 4.0;
  const SolveLimits limits{.max_depth = 0.5, .max_time = 0.2};
  CvodeIntegrator cvode(CvodeOptions{.rel_tol = 1e-10});
  std::vector<double> times;
  for (int i = 0; i <= 400; ++i) times.push_back(i * 0.2 / 400);
  Trajectory trajectory;
  const auto r = cvode.integrate(model, v0, limits, times, &trajectory);
  ASSERT_FALSE(trajectory.time.empty());
  for (std::size_t i = 0; i < trajectory.time.size(); ++i) {
    const double z = trajectory.depth[i], v = trajectory.speed[i];
    EXPECT_TRUE(std::isfinite(z) && std::isfinite(v) && std::isfinite(trajectory.force[i]));
    if (trajectory.time[i] >= r.time && r.stopped()) {
      EXPECT_EQ(v, 0.0);
      EXPECT_EQ(z, r.depth);
      EXPECT_DOUBLE_EQ(trajectory.force[i], mass * g);  // at rest the bed carries the weight
      continue;
    }
    const double u = DepthSpaceSolver::squared_speed(model, v0, z);
    EXPECT_NEAR(v * v, u, 1e-7 * v0 * v0) << "t = " << trajectory.time[i];
  }
}

std::vector<Combination> all_combinations() {
  std::vector<Combination> out;
  for (auto h : velocity_drag_forms())
    for (auto f : depth_resistance_forms()) out.push_back({h, f});
  return out;
}

INSTANTIATE_TEST_SUITE_P(Registry, EveryCombination, ::testing::ValuesIn(all_combinations()),
                         [](const auto& info) {
                           std::string name =
                               std::string(info.param.h) + "_" + std::string(info.param.f);
                           for (char& c : name)
                             if (c == '-') c = '_';
                           return name;
                         });

// Without samples CVODE runs a whole regime in one call; its step limit must still end the run
// with our message (steps, time, remedy), not CVODE's bare flag.
TEST(CvodeIntegrator, AStepLimitEndsTheRunWithAMessageWithOrWithoutSamples) {
  const PonceletModel model = model_for("two-regime", "linear");
  CvodeIntegrator cvode(CvodeOptions{.rel_tol = 1e-10, .max_steps = 5});
  for (const bool sampled : {false, true}) {
    const std::vector<double> times = {0.0, 1e-3, 2e-3};
    Trajectory samples;
    try {
      if (sampled)
        cvode.integrate(model, 5.0, {}, times, &samples);
      else
        cvode.integrate(model, 5.0);
      ADD_FAILURE() << "5 steps cannot reach the stop (sampled: " << sampled << ")";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("more than 5 steps"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace gi::models
