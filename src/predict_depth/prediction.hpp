#pragma once
// The core of predict_depth: a calibrated model queried at many impact speeds, and the
// table it prints. Pure apart from the output stream.

#include <functional>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "models/cvode_integrator.hpp"
#include "models/parameter_covariance.hpp"
#include "models/poncelet_model.hpp"
#include "models/scaling_law.hpp"
#include "models/uehara_law.hpp"

namespace gi::predict {

enum class Method { exact, cvode };

struct PredictOptions {
  Method method = Method::exact;
  models::CvodeOptions cvode;
  models::SolveLimits limits;
  std::optional<models::UeharaMaterial> uehara;  // adds Uehara's depth as a column
  // The fit's parameter covariance: adds the 1-σ spread of depth and t_stop (propagated).
  std::optional<models::ParameterCovariance> covariance;
  // The form's out-of-sample error: adds depth_form_sigma and t_stop_form_sigma.
  std::optional<models::FormError> form_error;
};

// How depth and t_stop spread with the fitted parameters: σ² = gᵀ C g, the gradient g by
// central differences of the solver (one-sided at a parameter's range limit), each step a
// thousandth of the parameter's σ. Linear propagation: valid while the σ are small enough for
// depth and t_stop to be linear over ±σ; the σ measure the fit's statistical uncertainty, not
// the error of the model's form.
struct Spread {
  double depth = 0.0, time = 0.0;  // 1-σ, m and s
};

struct Prediction {
  double v0 = 0.0;
  models::ImpactResult result;
  std::optional<double> uehara_depth;
  std::string note;                   // set when the exact path failed and CVODE answered instead
  std::optional<Spread> spread;       // with a covariance, when the impact stopped
  std::optional<Spread> form_spread;  // with a form error, when the impact stopped
};

std::vector<Prediction> predict(const models::PonceletModel& model, std::span<const double> speeds,
                                const PredictOptions& options);

// The spread for one speed; `solve` answers one impact of a model. nullopt when a perturbed
// model does not stop where the base one does (the linearisation then means nothing).
using Solve = std::function<models::ImpactResult(const models::PonceletModel&, double)>;
std::optional<Spread> propagate(const models::PonceletModel& model,
                                const models::ParameterCovariance& covariance, double v0,
                                const models::ImpactResult& base, const Solve& solve);

// A calibrated model carried to another projectile by a scaling law (models/scaling_law.hpp).
// The fitted law takes the other calibrations of the same family at other diameters.
struct Calibration {
  models::PonceletModel model;
  std::optional<models::ParameterCovariance> covariance;
  double diameter = 0.0;  // m
};
struct TransferRequest {
  std::string law = "katsuragi-durian";           // or uehara, fitted
  double from_diameter = 0.0, to_diameter = 0.0;  // m
  double to_density = 0.0;  // kg/m^3; 0: the calibrated projectile's (from its mass)
  double friction_ratio = 1.0, grain_density_ratio = 1.0;  // mu'/mu, rho_g'/rho_g
  std::vector<Calibration> others;                         // fitted: the other sizes
};
struct TransferResult {
  models::PonceletModel model;
  std::optional<models::ParameterCovariance> covariance;
  std::string summary;  // which law, its formula, the factors or exponents, the new mass
};
// Throws std::invalid_argument naming what is wrong (unknown law, missing diameter, ...).
TransferResult transfer_model(const models::PonceletModel& model,
                              const models::ParameterCovariance* covariance,
                              const TransferRequest& request);

// CSV with a header line: v0,depth,t_stop,end[,t_switch,v_switch][,uehara_depth]
// [,depth_sigma,t_stop_sigma][,depth_form_sigma,t_stop_form_sigma] (SI units).
// t_switch and v_switch are empty where the switch depth was not reached.
void write_csv(std::ostream& out, const models::PonceletModel& model,
               std::span<const Prediction> rows, int precision);
// {"model": "...", "units": {...}, "rows": [{...}, ...]}, numbers round-trip exact;
// a value that does not apply to a row (no switch reached, no spread) is left out.
void write_json(std::ostream& out, const models::PonceletModel& model,
                std::span<const Prediction> rows);

// CSV t,z,v,F of one impact with '# key=value' metadata lines (mass, v0, g) that
// poncelet_fit reads as a trace.
void write_trajectory_csv(std::ostream& out, const models::PonceletModel& model, double v0,
                          const models::Trajectory& trajectory, int precision);

}  // namespace gi::predict
