#include "src/io/model_file.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "models/form_registry.hpp"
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

  models::PonceletModel model;
  if (!m.contains("mass"))
    throw InputError(source, path + "mass", "", "missing; the projectile mass in kg");
  model.mass = read_number(m, "mass", path, source);
  if (!(model.mass > 0.0))
    throw InputError(source, path + "mass", shown(m.at("mass")), "must be > 0 (kg)");
  if (m.contains("g")) {
    model.gravity = read_number(m, "g", path, source);
    if (model.gravity < 0.0)
      throw InputError(source, path + "g", shown(m.at("g")), "must be >= 0 (m/s^2)");
  }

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
    if (!(d1 > 0.0)) throw InputError(source, h_path + "d1", shown(h.at("d1")), "must be > 0 (m)");
    model.h->set_parameter("h", model.mass / d1);
  } else {
    read_parameters(*model.h, h, h_path, source);
  }

  const json& f = require_object(m, "f", path, source);
  const std::string f_path = path + "f.";
  const std::string f_form = read_form_name(f, f_path, models::depth_resistance_forms(), source);
  model.f = models::make_depth_resistance(f_form);
  read_parameters(*model.f, f, f_path, source);

  const auto errors = model.validate();
  if (!errors.empty()) throw InputError(source + ": " + errors.front());
  return model;
}

models::PonceletModel read_model_file(const std::filesystem::path& path) {
  const std::string source = path.string();
  std::ifstream in(path);
  if (!in) throw InputError(source, "", "", "cannot open the file (does it exist?)");
  json document;
  try {
    document = json::parse(in);
  } catch (const json::parse_error& e) {
    // e.what() is "[json.exception.parse_error.101] parse error at line 3, column 5: ..."
    std::string what = e.what();
    const auto pos = what.find("] ");
    throw InputError(source, "", "",
                     "not valid JSON: " + (pos == std::string::npos ? what : what.substr(pos + 2)));
  }
  return parse_model(document, source);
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

}  // namespace gi::io
