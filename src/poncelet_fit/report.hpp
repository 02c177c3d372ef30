#pragma once
// What poncelet_fit prints and writes: the comparison table, the JSON model file with the fit's
// metadata and candidates, and the SVG figures. Pure formatting over fitting results.

#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "fitting/calibration.hpp"
#include "fitting/trace.hpp"
#include "models/parameter_covariance.hpp"

namespace gi::fit_tool {

struct RunInfo {
  std::vector<std::string> command;  // argv
  fitting::FitOptions options;
  double seconds = 0.0;
  std::optional<models::FormError> form_error;  // of the first-ranked form, leave-one-out
};

// The regime comparison: one row per candidate, in their rank (fitting/model_selection.hpp).
void print_table(std::ostream& out, const std::vector<fitting::CandidateFit>& fits,
                 const std::vector<fitting::Trace>& traces);

// Per-speed fits of one family across a sweep: how the parameters vary with v0.
void print_sweep(std::ostream& out, const std::vector<fitting::CandidateFit>& per_trace,
                 const std::vector<fitting::Trace>& traces);

nlohmann::ordered_json candidate_json(const fitting::CandidateFit& fit,
                                      const std::vector<fitting::Trace>& traces);

// {"note", "model" (the best), "fit" (inputs, route, algorithms, ...), "candidates" [...]} —
// readable by predict_depth as a model file.
nlohmann::ordered_json fit_document(const std::vector<fitting::CandidateFit>& fits,
                                    const std::vector<fitting::Trace>& traces, const RunInfo& run);

// z(t), v(t), v(z) and F against v for each trace, data as dots and each candidate as a line.
// Returns the files written.
std::vector<std::string> write_plots(const std::string& directory,
                                     const std::vector<fitting::CandidateFit>& fits,
                                     const std::vector<fitting::Trace>& traces,
                                     std::size_t max_candidates = 4);

}  // namespace gi::fit_tool
