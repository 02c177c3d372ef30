#include "fitting/form_error.hpp"

#include <cmath>

#include "models/depth_space_solver.hpp"

namespace gi::fitting {

double trace_stop_time(const Trace& trace) {
  const std::size_t rest = rest_index(trace, 1e-2);
  return rest < trace.size() ? trace.t[rest] : trace.duration();
}

std::optional<models::FormError> leave_one_out(const std::vector<Trace>& traces,
                                               const ModelFamily& family,
                                               const FitOptions& options) {
  if (traces.size() < 3) return std::nullopt;
  const models::DepthSpaceSolver exact;
  double depth2 = 0.0, time2 = 0.0;
  for (std::size_t k = 0; k < traces.size(); ++k) {
    std::vector<Trace> others;
    for (std::size_t j = 0; j < traces.size(); ++j)
      if (j != k) others.push_back(traces[j]);
    const CandidateFit fit = fit_family(others, family, options);
    const Trace& out = traces[k];
    const models::SolveLimits far{.max_depth = 1e3 * out.max_depth(),
                                  .max_time = 1e3 * out.duration()};
    const auto r = exact.solve(fit.model(out), out.v0, far);
    if (!r.stopped()) return std::nullopt;
    const double dd = r.depth / out.max_depth() - 1.0;
    const double dt = r.time / trace_stop_time(out) - 1.0;
    depth2 += dd * dd;
    time2 += dt * dt;
  }
  const double n = double(traces.size());
  return models::FormError{std::sqrt(depth2 / n), std::sqrt(time2 / n), traces.size()};
}

}  // namespace gi::fitting
