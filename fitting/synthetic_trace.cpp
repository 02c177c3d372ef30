#include "fitting/synthetic_trace.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "models/cvode_integrator.hpp"
#include "models/depth_space_solver.hpp"

namespace gi::fitting {

Trace synthesize_trace(const models::PonceletModel& model, double v0,
                       const SyntheticOptions& options) {
  double duration = options.duration;
  if (!(duration > 0.0)) {
    const auto r =
        models::DepthSpaceSolver().solve(model, v0, {.max_depth = 10.0, .max_time = 10.0});
    duration = 1.2 * r.time;
  }
  Trace trace;
  trace.source = "synthetic(v0=" + std::to_string(v0) + ")";
  trace.mass = model.mass;
  trace.v0 = v0;
  trace.gravity = model.gravity;
  trace.t.resize(options.samples);
  for (std::size_t i = 0; i < options.samples; ++i)
    trace.t[i] = duration * double(i) / double(options.samples - 1);
  models::CvodeIntegrator cvode(models::CvodeOptions{.rel_tol = 1e-12});
  models::Trajectory s;
  cvode.integrate(model, v0, {.max_depth = 1e3, .max_time = duration}, trace.t, &s);
  trace.z = s.depth;
  trace.v = s.speed;
  trace.F = s.force;
  // Box–Muller on a fixed 64-bit generator: the same noise on every platform and library
  // version (std::normal_distribution is not specified bit for bit).
  std::mt19937_64 rng(options.seed);
  auto gauss = [&] {
    const double u1 = (double(rng() >> 11) + 0.5) * 0x1p-53, u2 = double(rng() >> 11) * 0x1p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  };
  for (std::size_t i = 0; i < trace.size(); ++i) {
    if (options.noise_z > 0.0) trace.z[i] += options.noise_z * gauss();
    if (options.noise_v > 0.0) trace.v[i] += options.noise_v * gauss();
    if (options.noise_F > 0.0) trace.F[i] += options.noise_F * gauss();
  }
  return trace;
}

}  // namespace gi::fitting
