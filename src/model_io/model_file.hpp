#pragma once
// The model file shared by poncelet_fit (which writes it) and predict_depth (which reads it):
//
//   {"model": {"mass": 0.0509, "g": 9.81,
//              "h": {"form": "two-regime", "h1": 1.6, "h2": 0.55, "z_s": 0.012},
//              "f": {"form": "linear", "k": 60.0}}}
//
// Schema in docs/model-file.md. Keys beside "model" (fit metadata, candidates) are kept by
// the writer and ignored by the reader. Every error names the file, the key path and value.

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "models/parameter_covariance.hpp"
#include "models/poncelet_model.hpp"

namespace gi::io {

// Throws InputError (bad content) naming `source`; reads {"model": {...}} or a bare model.
models::PonceletModel parse_model(const nlohmann::json& document, const std::string& source);
models::PonceletModel read_model_file(const std::filesystem::path& path);

// The covariance of a model's fitted parameters, as poncelet_fit writes it beside "model":
//   "covariance": {"parameters": ["h.h1", "f.k", ...], "matrix": [[...], ...]}  (SI units)
using models::ParameterCovariance;

// The document's "covariance" checked against `model` (known names, a square, finite,
// symmetric matrix with a non-negative diagonal); nullopt when the key is absent. Throws
// InputError naming `source` and the key path.
// "form_error" beside "model" (poncelet_fit's leave-one-out): relative errors of depth and
// t_stop in [0, 100] and the count of left-out traces; nullopt when absent.
std::optional<models::FormError> parse_form_error(const nlohmann::json& document,
                                                  const std::string& source);
std::optional<ParameterCovariance> parse_covariance(const nlohmann::json& document,
                                                    const models::PonceletModel& model,
                                                    const std::string& source);

// "projectile" beside "model": the calibrated sphere's diameter (m), its density being the
// model's mass over its volume; nullopt when absent.
std::optional<double> parse_projectile_diameter(const nlohmann::json& document,
                                                const std::string& source);

struct ModelDocument {
  models::PonceletModel model;
  std::optional<ParameterCovariance> covariance;
  std::optional<models::FormError> form_error;  // "form_error" beside "model", when present
  std::optional<double> diameter;               // "projectile": {"diameter"}, when present
};
ModelDocument read_model_document(const std::filesystem::path& path);

// {"mass": ..., "g": ..., "h": {...}, "f": {...}}: the value of the "model" key.
nlohmann::json model_to_json(const models::PonceletModel& model);
// The values of the "covariance" and "form_error" keys, as parse_covariance and
// parse_form_error read them.
nlohmann::ordered_json covariance_to_json(const ParameterCovariance& covariance);
nlohmann::ordered_json form_error_to_json(const models::FormError& error);
nlohmann::ordered_json projectile_to_json(double diameter, double mass);
// The whole document: "model", and "covariance" and "form_error" when it has them.
nlohmann::ordered_json document_to_json(const ModelDocument& document);

}  // namespace gi::io
