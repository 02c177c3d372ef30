#pragma once
// Bounded derivative-free minimisation with NLopt, behind a plain interface (NLopt's headers
// stay in nlopt_search.cpp). The search runs in the unit box [0, 1]^n: callers map to physical
// bounds, which puts every parameter on the same scale for the algorithms.

#include <functional>
#include <span>
#include <string>
#include <vector>

namespace gi::fitting {

// Names accepted by --global / --local (NLopt's own, without the NLOPT_ prefix).
std::span<const std::string> global_algorithms();  // "none", "GN_DIRECT_L", "GN_CRS2_LM", ...
std::span<const std::string> local_algorithms();   // "none", "LN_BOBYQA", "LN_NELDERMEAD", ...

struct SearchOptions {
  std::string algorithm;  // one of the names above; "none" returns x0 unchanged
  int max_evaluations = 1000;
  double x_rel_tol = 1e-10;  // in unit-box coordinates
  double f_rel_tol = 0.0;    // 0: off
  unsigned long seed = 1;    // for the stochastic algorithms (CRS2, ISRES, ESCH)
};

struct SearchResult {
  std::vector<double> x;
  double value = 0.0;
  int evaluations = 0;
  std::string status;  // NLopt's result name, e.g. "XTOL_REACHED"
};

// Minimises objective(x) over [0, 1]^n starting from x0. An exception thrown by the objective
// stops the search and is rethrown here (it never crosses NLopt's C frames). Throws
// std::invalid_argument for an unknown algorithm name.
SearchResult minimise_in_unit_box(const std::function<double(std::span<const double>)>& objective,
                                  std::vector<double> x0, const SearchOptions& options);

}  // namespace gi::fitting
