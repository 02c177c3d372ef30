#include "src/model_io/model_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "models/form_registry.hpp"
#include "models/scaling_law.hpp"
#include "src/io/input_error.hpp"

namespace gi::io {

using nlohmann::json;

namespace {

std::string shown(const json& value) {
  std::string text = value.dump();
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

double read_number(const json& object, const std::string& key, const std::string& path,
                   const std::string& source) {
  const json& value = object.at(key);
  if (!value.is_number()) throw InputError(source, path + key, shown(value), "expected a number");
  const double x = value.get<double>();
  if (!std::isfinite(x)) throw InputError(source, path + key, shown(value), "must be finite");
  return x;
}

void reject_unknown_keys(const json& object, const std::set<std::string>& allowed,
                         const std::string& path, const std::string& source) {
  for (const auto& [key, value] : object.items()) {
    if (allowed.count(key)) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    throw InputError(source, path + key, shown(value), "unknown key; expected one of: " + list);
  }
}

const json& require_object(const json& parent, const std::string& key, const std::string& path,
                           const std::string& source) {
  if (!parent.contains(key))
    throw InputError(source, path + key, "", "missing; expected an object");
  const json& value = parent.at(key);
  if (!value.is_object()) throw InputError(source, path + key, shown(value), "expected an object");
  return value;
}

std::string read_form_name(const json& object, const std::string& path,
                           std::span<const std::string_view> forms, const std::string& source) {
  const std::string valid = "expected one of: " + models::join_names(forms);
  if (!object.contains("form")) throw InputError(source, path + "form", "", "missing; " + valid);
  const json& form = object.at("form");
  if (!form.is_string()) throw InputError(source, path + "form", shown(form), valid);
  const std::string name = form.get<std::string>();
  for (auto f : forms)
    if (f == name) return name;
  throw InputError(source, path + "form", shown(form), "unknown form; " + valid);
}

// Fills the form's parameters from the object; `aliases` maps extra accepted keys.
void read_parameters(models::ParametricForm& form, const json& object, const std::string& path,
                     const std::string& source) {
  std::set<std::string> allowed{"form"};
  for (const auto& spec : form.parameter_specs()) allowed.insert(std::string(spec.name));
  reject_unknown_keys(object, allowed, path, source);
  for (const auto& spec : form.parameter_specs()) {
    const std::string key(spec.name);
    if (!object.contains(key))
      throw InputError(source, path + key, "",
                       "missing; form '" + std::string(form.form()) + "' needs it (" +
                           std::string(spec.unit) + ", " + models::describe_range(spec) + ")");
    const double x = read_number(object, key, path, source);
    if (!models::in_range(spec, x))
      throw InputError(source, path + key, shown(object.at(key)),
                       models::describe_range(spec) + " (" + std::string(spec.unit) + ")");
    form.set_parameter(key, x);
  }
}

}  // namespace

models::PonceletModel parse_model(const json& document, const std::string& source) {
  if (!document.is_object())
    throw InputError(source, "", "", "expected a JSON object with a \"model\" key");
  const bool wrapped = document.contains("model");
  const json& m = wrapped ? require_object(document, "model", "", source) : document;
  const std::string path = wrapped ? "model." : "";
  reject_unknown_keys(m, {"mass", "g", "h", "f", "note"}, path, source);

  // Every violation at once, one line each: the mass and g, the h form, the f form, then the
  // ranges (PonceletModel::validate, the one check of them) of whatever was read.
  Violations violations;
  auto& problems = violations.lines;
  auto section = [&](auto&& read) { violations.section(read); };
  models::PonceletModel model;
  section([&] {
    if (!m.contains("mass"))
      throw InputError(source, path + "mass", "", "missing; the projectile mass in kg");
    model.mass = read_number(m, "mass", path, source);
  });
  section([&] {
    if (m.contains("g")) model.gravity = read_number(m, "g", path, source);
  });
  section([&] {
    const json& h = require_object(m, "h", path, source);
    const std::string h_path = path + "h.";
    const std::string h_form = read_form_name(h, h_path, models::velocity_drag_forms(), source);
    model.h = models::make_velocity_drag(h_form);
    if (h_form == "constant" && h.contains("d1")) {
      // Katsuragi–Durian length d1 = m / h (m), an alternative to h.
      if (h.contains("h"))
        throw InputError(source, h_path + "d1", shown(h.at("d1")), "give either h or d1, not both");
      reject_unknown_keys(h, {"form", "d1"}, h_path, source);
      const double d1 = read_number(h, "d1", h_path, source);
      if (!(d1 > 0.0))
        throw InputError(source, h_path + "d1", shown(h.at("d1")), "must be > 0 (m)");
      model.h->set_parameter("h", model.mass / d1);
    } else {
      read_parameters(*model.h, h, h_path, source);
    }
  });
  section([&] {
    const json& f = require_object(m, "f", path, source);
    const std::string f_path = path + "f.";
    const std::string f_form = read_form_name(f, f_path, models::depth_resistance_forms(), source);
    model.f = models::make_depth_resistance(f_form);
    read_parameters(*model.f, f, f_path, source);
  });
  if (problems.empty() || (model.h && model.f))
    for (const auto& e : model.validate()) {
      // validate() names the key without the wrapper ("mass = ..."), the file's path has it.
      const std::string line = source + ": " + path + e;
      if (std::find(problems.begin(), problems.end(), line) == problems.end())
        problems.push_back(line);
    }
  violations.throw_if_any();
  return model;
}

namespace {
// "covariance.parameters": names of this model's parameters, each once.
std::vector<std::string> read_covariance_names(const json& c, const models::PonceletModel& model,
                                               const std::string& source) {
  const std::string key = "covariance.parameters";
  if (!c.contains("parameters") || !c.at("parameters").is_array() || c.at("parameters").empty())
    throw InputError(source, key, c.contains("parameters") ? shown(c.at("parameters")) : "",
                     "expected a non-empty list of parameter names such as \"h.h1\"");
  std::vector<std::string> names;
  for (const json& name : c.at("parameters")) {
    if (!name.is_string())
      throw InputError(source, key, shown(name), "expected a name such as \"h.h1\"");
    const std::string n = name.get<std::string>();
    if (!model.form_of(n))
      throw InputError(source, key, shown(name),
                       "not a parameter of this model (\"h.\" or \"f.\" and a key of its form)");
    if (std::find(names.begin(), names.end(), n) != names.end())
      throw InputError(source, key, shown(name), "listed twice");
    names.push_back(n);
  }
  return names;
}

// "covariance.matrix": p rows of p finite numbers, row-major.
std::vector<double> read_covariance_matrix(const json& c, std::size_t p,
                                           const std::string& source) {
  const std::string key = "covariance.matrix";
  if (!c.contains("matrix") || !c.at("matrix").is_array() || c.at("matrix").size() != p)
    throw InputError(source, key, c.contains("matrix") ? shown(c.at("matrix")) : "",
                     "expected " + std::to_string(p) + " rows of " + std::to_string(p) +
                         " numbers, one per parameter");
  std::vector<double> matrix;
  for (std::size_t i = 0; i < p; ++i) {
    const json& row = c.at("matrix").at(i);
    const std::string row_key = key + "[" + std::to_string(i) + "]";
    if (!row.is_array() || row.size() != p)
      throw InputError(source, row_key, shown(row), "expected " + std::to_string(p) + " numbers");
    for (std::size_t j = 0; j < p; ++j) {
      if (!row.at(j).is_number() || !std::isfinite(row.at(j).get<double>()))
        throw InputError(source, row_key + "[" + std::to_string(j) + "]", shown(row.at(j)),
                         "expected a finite number");
      matrix.push_back(row.at(j).get<double>());
    }
  }
  return matrix;
}

// What makes it a covariance: variances >= 0, symmetric, |c_ij| <= σ_i σ_j.
void check_covariance(const ParameterCovariance& out, const json& c, const std::string& source) {
  const std::size_t p = out.names.size();
  auto entry = [](std::size_t i, std::size_t j) {
    return "covariance.matrix[" + std::to_string(i) + "][" + std::to_string(j) + "]";
  };
  for (std::size_t i = 0; i < p; ++i) {
    if (out.at(i, i) < 0.0)
      throw InputError(source, entry(i, i), shown(c.at("matrix").at(i).at(i)),
                       "a variance must be >= 0");
    for (std::size_t j = 0; j < i; ++j) {
      const double a = out.at(i, j), b = out.at(j, i);
      const double scale = std::sqrt(out.at(i, i) * out.at(j, j));
      if (std::abs(a - b) > 1e-9 * scale + 1e-300 || std::abs(a) > (1.0 + 1e-9) * scale)
        throw InputError(source, entry(i, j), shown(c.at("matrix").at(i).at(j)),
                         "must equal its mirror [" + std::to_string(j) + "][" + std::to_string(i) +
                             "] and be at most the product of the two sigmas (a covariance)");
    }
  }
}
}  // namespace

std::optional<ParameterCovariance> parse_covariance(const json& document,
                                                    const models::PonceletModel& model,
                                                    const std::string& source) {
  if (!document.is_object() || !document.contains("covariance")) return std::nullopt;
  const json& c = require_object(document, "covariance", "", source);
  reject_unknown_keys(c, {"note", "parameters", "matrix"}, "covariance.", source);
  ParameterCovariance out;
  out.names = read_covariance_names(c, model, source);
  out.matrix = read_covariance_matrix(c, out.names.size(), source);
  check_covariance(out, c, source);
  return out;
}

std::optional<models::FormError> parse_form_error(const json& document, const std::string& source) {
  if (!document.is_object() || !document.contains("form_error")) return std::nullopt;
  const json& e = require_object(document, "form_error", "", source);
  reject_unknown_keys(e, {"note", "depth_relative", "t_stop_relative", "traces"}, "form_error.",
                      source);
  models::FormError out;
  for (const char* key : {"depth_relative", "t_stop_relative"}) {
    if (!e.contains(key))
      throw InputError(source, std::string("form_error.") + key, "",
                       "missing; a relative error >= 0");
    const double x = read_number(e, key, "form_error.", source);
    if (!(x >= 0.0 && x <= 100.0))
      throw InputError(source, std::string("form_error.") + key, shown(e.at(key)),
                       "expected a relative error in [0, 100]");
    (std::string(key) == "depth_relative" ? out.depth : out.t_stop) = x;
  }
  if (!e.contains("traces") || !e.at("traces").is_number_unsigned() ||
      e.at("traces").get<std::uint64_t>() < 3 || e.at("traces").get<std::uint64_t>() > 1000000)
    throw InputError(source, "form_error.traces", e.contains("traces") ? shown(e.at("traces")) : "",
                     "expected the number of left-out traces, at least 3");
  out.traces = e.at("traces").get<std::size_t>();
  return out;
}

std::optional<double> parse_projectile_diameter(const json& document, const std::string& source) {
  if (!document.is_object() || !document.contains("projectile")) return std::nullopt;
  const json& p = require_object(document, "projectile", "", source);
  reject_unknown_keys(p, {"note", "diameter", "density"}, "projectile.", source);
  if (!p.contains("diameter"))
    throw InputError(source, "projectile.diameter", "", "missing; the projectile diameter (m)");
  const double d = read_number(p, "diameter", "projectile.", source);
  if (!(d > 0.0 && d <= 1e3))
    throw InputError(source, "projectile.diameter", shown(p.at("diameter")),
                     "expected a diameter in (0, 1e3] m");
  return d;
}

namespace {
// Deeper than any model file needs; a deeper document is rejected while it is parsed, before
// it is built.
constexpr int kMaxDepth = 16;

json parse_file(const std::filesystem::path& path) {
  const std::string source = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(source, "", "", "is a directory; expected a model file (JSON)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(source, "", "", "cannot open the file (does it exist?)");
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw InputError(source, "", "", "cannot read the file");
  const json::parser_callback_t limit_depth = [&](int depth, json::parse_event_t, json&) {
    if (depth > kMaxDepth)
      throw InputError(source, "", "",
                       "nested more than " + std::to_string(kMaxDepth) +
                           " levels deep; expected a model file (docs/model-file.md)");
    return true;
  };
  try {
    return json::parse(text.str(), limit_depth);  // strict: nothing may follow the document
  } catch (const json::exception& e) {
    // e.what() is "[json.exception.parse_error.101] parse error at line 3, column 5: ..."
    std::string what = e.what();
    const auto pos = what.find("] ");
    throw InputError(source, "", "",
                     "not valid JSON: " + (pos == std::string::npos ? what : what.substr(pos + 2)));
  }
}
}  // namespace

models::PonceletModel read_model_file(const std::filesystem::path& path) {
  return parse_model(parse_file(path), path.string());
}

ModelDocument read_model_document(const std::filesystem::path& path) {
  const json document = parse_file(path);
  ModelDocument out{parse_model(document, path.string()), std::nullopt, std::nullopt, std::nullopt};
  out.covariance = parse_covariance(document, out.model, path.string());
  out.form_error = parse_form_error(document, path.string());
  out.diameter = parse_projectile_diameter(document, path.string());
  return out;
}

json model_to_json(const models::PonceletModel& model) {
  auto form_json = [](const models::ParametricForm& form) {
    json out = {{"form", std::string(form.form())}};
    const auto specs = form.parameter_specs();
    for (std::size_t i = 0; i < specs.size(); ++i)
      out[std::string(specs[i].name)] = form.parameters()[i];
    return out;
  };
  return {{"mass", model.mass},
          {"g", model.gravity},
          {"h", form_json(*model.h)},
          {"f", form_json(*model.f)}};
}

nlohmann::ordered_json covariance_to_json(const ParameterCovariance& covariance) {
  const std::size_t p = covariance.names.size();
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < p; ++i) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (std::size_t j = 0; j < p; ++j) row.push_back(covariance.at(i, j));
    rows.push_back(std::move(row));
  }
  return {{"note",
           "covariance of the fitted parameters (SI units; its diagonal is sigma squared, "
           "widened like sigma for correlated residuals): predict_depth --uncertainty "
           "propagates it"},
          {"parameters", covariance.names},
          {"matrix", rows}};
}

nlohmann::ordered_json form_error_to_json(const models::FormError& error) {
  return {{"note",
           "the out-of-sample error of the model's form: each of the traces left out of the fit "
           "in turn and predicted; rms of |predicted / measured - 1| (relative). predict_depth "
           "--uncertainty gives it as depth_form_sigma and t_stop_form_sigma"},
          {"depth_relative", error.depth},
          {"t_stop_relative", error.t_stop},
          {"traces", error.traces}};
}

nlohmann::ordered_json projectile_to_json(double diameter, double mass) {
  return {{"note",
           "the calibrated projectile (a sphere): what predict_depth --to-diameter scales from"},
          {"diameter", diameter},
          {"density", mass / models::sphere_volume(diameter)}};
}

nlohmann::ordered_json document_to_json(const ModelDocument& document) {
  nlohmann::ordered_json out;
  out["model"] = model_to_json(document.model);
  if (document.covariance) out["covariance"] = covariance_to_json(*document.covariance);
  if (document.form_error) out["form_error"] = form_error_to_json(*document.form_error);
  if (document.diameter)
    out["projectile"] = projectile_to_json(*document.diameter, document.model.mass);
  return out;
}

}  // namespace gi::io
