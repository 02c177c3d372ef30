#pragma once
// The honest error bar of a prediction: how far a form's predictions miss impacts its
// calibration did not see. Each trace is left out in turn, the family is fitted jointly to the
// others, and the left-out impact is predicted (exact path) and compared with the trace: its
// deepest z, and the time it first comes to rest (speed at or below 1 % of v0, the stop rule of
// the small DEM scenes; the model's own stop is v = 0). The form error is the rms of the relative
// misses. A fit's σ measures how well the data pin its parameters; this measures how well the
// law describes impacts at other speeds, which σ does not contain.

#include <optional>
#include <vector>

#include "fitting/calibration.hpp"
#include "models/parameter_covariance.hpp"

namespace gi::fitting {

// The time the trace first comes to rest (speed <= 1 % of v0), or its last time.
double trace_stop_time(const Trace& trace);

// Leave-one-out over the traces (at least 3); nullopt with fewer, or when a left-out
// prediction does not stop.
std::optional<models::FormError> leave_one_out(const std::vector<Trace>& traces,
                                               const ModelFamily& family,
                                               const FitOptions& options);

}  // namespace gi::fitting
