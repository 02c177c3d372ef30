#pragma once
// The exact, fast path: the Poncelet law solved in depth space.
//
// With u(z) = v^2 the equation of motion m v dv/dz = m g - f(z) - h(z) v^2 becomes linear,
//
//     du/dz + a u = 2 g - 2 f(z)/m,     a = 2 h / m (constant in each h region),
//
// so that in a region starting at z_b with u(z_b) = U
//
//     u(z) = e^{-a (z - z_b)} U + 2 g ∫_0^{z-z_b} e^{-a r} dr - (2/m) ∫_{z_b}^{z} e^{-a (z-s)} f(s)
//     ds.
//
// The depth d is the first root of u (safeguarded Newton, u' = 2g - 2f/m - a u is free), and
// the time t(z) = ∫ dz / sqrt(u) is integrated by adaptive Gauss–Kronrod after the
// substitution z = z_b + L σ²(3 - 2σ), which removes the 1/sqrt singularities at a stop or at
// a start from rest. Regions are never integrated across. f's weighted integral has a closed
// form for every registered form (the exponential's through erf/erfc, with series where that
// form cancels; docs/architecture.md); a new form without one falls back to quadrature.
//
// Assumes f non-decreasing in z (every registered form is): then u rises then falls in each
// region, and a region whose ends have u > 0 holds no root.

#include "models/poncelet_model.hpp"

namespace gi::models {

struct DepthSpaceOptions {
  double time_rel_tol = 1e-11;  // relative tolerance of the t(z) quadrature
};

class DepthSpaceSolver {
 public:
  explicit DepthSpaceSolver(DepthSpaceOptions options = {}) : options_(options) {}

  // Final depth, stopping time, regime switches for an impact at speed v0 >= 0 (m/s).
  // Throws std::invalid_argument for an invalid model, speed or limits.
  ImpactResult solve(const PonceletModel& model, double v0, const SolveLimits& limits = {}) const;

  // u(z) = v^2 (m^2/s^2) at depth z, for a projectile that has not stopped above z.
  static double squared_speed(const PonceletModel& model, double v0, double z);

 private:
  DepthSpaceOptions options_;
};

}  // namespace gi::models
