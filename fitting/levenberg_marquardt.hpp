#pragma once
// Levenberg–Marquardt for bounded least squares in the unit box [0, 1]^n: the default local
// polish of the trajectory route, where the misfit is a sum of squares and a Gauss–Newton
// step converges in a handful of iterations where a general derivative-free method needs
// hundreds of evaluations. The Jacobian is by forward differences; steps are projected onto
// the box.

#include <functional>
#include <span>
#include <vector>

#include "fitting/nlopt_search.hpp"

namespace gi::fitting {

// residuals(x, out) fills out and returns false when the point cannot be evaluated.
using ResidualFunction = std::function<bool(std::span<const double>, std::vector<double>&)>;

struct LevenbergMarquardtOptions {
  int max_evaluations = 200;
  double difference_step = 1e-6;  // forward-difference step in unit-box coordinates
  double rss_rel_tol = 1e-12;     // stop when an accepted step improves the RSS by less
  double step_tol = 1e-12;        // or when the step is shorter than this
};

// Minimises Σ r² from x0; value is Σ r² / (number of residuals).
SearchResult levenberg_marquardt(const ResidualFunction& residuals, std::vector<double> x0,
                                 const LevenbergMarquardtOptions& options = {});

}  // namespace gi::fitting
