#pragma once
// The core of predict_depth: a calibrated model queried at many impact speeds, and the
// table it prints. Pure apart from the output stream.

#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "models/cvode_integrator.hpp"
#include "models/poncelet_model.hpp"
#include "models/uehara_law.hpp"

namespace gi::predict {

enum class Method { exact, cvode };

struct PredictOptions {
  Method method = Method::exact;
  models::CvodeOptions cvode;
  models::SolveLimits limits;
  std::optional<models::UeharaMaterial> uehara;  // adds Uehara's depth as a column
};

struct Prediction {
  double v0 = 0.0;
  models::ImpactResult result;
  std::optional<double> uehara_depth;
  std::string note;  // set when the exact path failed and CVODE answered instead
};

std::vector<Prediction> predict(const models::PonceletModel& model, std::span<const double> speeds,
                                const PredictOptions& options);

// CSV with a header line: v0,depth,t_stop,end[,t_switch,v_switch][,uehara_depth] (SI units).
// t_switch and v_switch are empty where the switch depth was not reached.
void write_csv(std::ostream& out, const models::PonceletModel& model,
               std::span<const Prediction> rows, int precision);
// {"model": "...", "units": {...}, "rows": [{...}, ...]}, numbers round-trip exact;
// absent values are null.
void write_json(std::ostream& out, const models::PonceletModel& model,
                std::span<const Prediction> rows);

// CSV t,z,v,F of one impact with '# key=value' metadata lines (mass, v0, g) that
// poncelet_fit reads as a trace.
void write_trajectory_csv(std::ostream& out, const models::PonceletModel& model, double v0,
                          const models::Trajectory& trajectory, int precision);

}  // namespace gi::predict
