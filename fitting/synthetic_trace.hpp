#pragma once
// Traces from a known model (CVODE at a tight tolerance): the ground truth of the fitting
// tests and benchmarks, optionally with Gaussian noise of given standard deviations.

#include <cstdint>

#include "fitting/trace.hpp"
#include "models/poncelet_model.hpp"

namespace gi::fitting {

struct SyntheticOptions {
  std::size_t samples = 1000;
  double duration = 0.0;                               // s; 0: 1.2 × the model's stopping time
  double noise_z = 0.0, noise_v = 0.0, noise_F = 0.0;  // standard deviations, SI
  std::uint64_t seed = 1;
};

Trace synthesize_trace(const models::PonceletModel& model, double v0,
                       const SyntheticOptions& options = {});

}  // namespace gi::fitting
