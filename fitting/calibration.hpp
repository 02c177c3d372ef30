#pragma once
// Calibration of a Poncelet family (h × f) to impact traces, by two routes:
//
//  * trajectory: integrate the model with CVODE from (0, v0) and minimise the weighted misfit
//    to z(t) and v(t); the h switch is an event of the integrator, so the misfit is continuous
//    in z_s and a derivative-free search over it is well posed;
//  * force: regress the trace's (time-averaged) force on F = f(z) + h(z) v|v|, with the
//    amplitudes (h1, h2, k, f_inf, ...) solved exactly by non-negative least squares (Eigen)
//    and only the shape parameters (z_s, lambda) searched.
//
// Both search with NLopt: a global stage over the data-derived bounds, then a local polish.
// Uncertainties come from the Jacobian of the residuals at the optimum (s² (JᵀJ)⁻¹).

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "fitting/model_family.hpp"
#include "fitting/nlopt_search.hpp"
#include "fitting/trace.hpp"

namespace gi::fitting {

enum class Route { trajectory, force };
// "LM" followed by NLopt's local algorithms.
std::span<const std::string> local_search_algorithms();
const char* to_string(Route route);

struct FitOptions {
  Route route = Route::trajectory;
  SearchOptions global{"GN_CRS2_LM", 200, 1e-6, 0.0, 1};
  // Local polish: "LM" (Levenberg–Marquardt on the residual vector; the force route, whose
  // search is over shape parameters only, uses LN_BOBYQA in its place) or an NLopt LN_ name.
  SearchOptions local{"LM", 200, 1e-9, 0.0, 1};
  std::size_t search_samples = 100;  // per trace in the global stage (trajectory route)
  double search_rtol = 1e-6;         // CVODE relative tolerance in the global stage
  double rtol = 1e-9;                // CVODE relative tolerance in the polish and final misfit
  double weight_z = 0.0;             // residual scales (m, m/s); 0: the trace's depth and v0
  double weight_v = 0.0;
  std::size_t force_points = 200;  // force route: average into about this many points per trace
  // Trajectory route: start from the force-route estimate (on F, or on m (g - dv/dt) when a
  // trace has no F column).
  bool start_from_force = true;
  // Trajectory route: start from these parameter values instead (θ in the family's order and
  // units, e.g. an earlier calibration; clamped to the search bounds). Empty: as above.
  std::vector<double> start;
  std::vector<std::string> validate() const;
};

struct ParameterEstimate {
  FittedParameter spec;
  double value = 0.0;
  double sigma = 0.0;        // 1-σ from the Jacobian; +inf when not identifiable
  bool identifiable = true;  // false when the data do not constrain it
  bool at_bound = false;     // the optimum sits on a search bound
};

struct TraceMisfit {
  double rms_z = 0.0, rms_v = 0.0, rms_F = 0.0;  // NaN for a column the trace lacks
  double trace_depth = 0.0;                      // deepest z in the trace
  double model_depth = 0.0, model_time = 0.0;    // the fitted model's stop (exact path)
  bool model_stopped = true;
  std::optional<double> switch_time, switch_speed;  // the model's regime switch (two-regime h)
};

struct CandidateFit {
  explicit CandidateFit(ModelFamily f) : family(std::move(f)) {}
  ModelFamily family;
  Route route = Route::trajectory;
  std::vector<double> theta;
  std::vector<ParameterEstimate> parameters;
  std::vector<TraceMisfit> per_trace;
  double rss = 0.0;           // weighted sum of squared residuals of the route's objective
  std::size_t residuals = 0;  // their number
  double aic = 0.0, bic = 0.0;
  double sigma_inflation = 1.0;  // factor on every σ for correlated residuals (1: white)
  // The parameters' covariance, p × p row-major in θ's order (SI units), of which the σ are the
  // square roots of the diagonal: s² (JᵀJ)⁻¹ widened as the σ are. Empty when a parameter is
  // not identifiable (it has no finite variance) or the Jacobian could not be formed.
  std::vector<double> covariance;
  // The smallest rms residual the fit can honestly claim (the route's resolution: CVODE's
  // tolerance on the trajectory route, whose residuals are relative to the trace's depth and v0;
  // a relative 1e-8 of the force on the force route). AIC and BIC count a misfit below it as
  // the floor, so that a needless parameter does not win on round-off.
  double misfit_floor = 0.0;
  // Why the data do not support this candidate (fitting/model_selection.hpp); empty when they
  // do. Supported candidates rank first.
  std::vector<std::string> unsupported;
  int evaluations = 0;  // objective evaluations, both stages
  double seconds = 0.0;
  std::string global_status, local_status;
  std::vector<std::string> warnings;

  models::PonceletModel model(const Trace& like) const {
    return family.model(theta, like.mass, like.gravity);
  }
  double value(const std::string& name) const;  // θ by parameter name ("h.h1"); NaN if absent
};

// Fits one family jointly to every trace (one parameter set for all). Throws
// std::invalid_argument when the traces cannot support it (no F for the force route, ...).
CandidateFit fit_family(const std::vector<Trace>& traces, ModelFamily family,
                        const FitOptions& options);

// Called before each candidate: (1-based index, total, "h + f"). The library never prints.
using FitProgress = std::function<void(std::size_t, std::size_t, const std::string&)>;

// Every h × f combination of the registry (or the lists given), ranked by rank_candidates
// (fitting/model_selection.hpp): the supported candidates first, each tier by BIC.
std::vector<CandidateFit> fit_all(const std::vector<Trace>& traces, const FitOptions& options,
                                  std::vector<std::string> h_forms = {},
                                  std::vector<std::string> f_forms = {},
                                  const FitProgress& progress = {});

}  // namespace gi::fitting
