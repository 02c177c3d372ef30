// granimpact: the toolkit from Python (pybind11), numpy in and out (docs/python.md).
//
// Models from a dict or a model file, predictions over arrays of speeds, CVODE trajectories,
// fits of every regime to traces (files or arrays), and DEM impacts of a scene. The same cores
// as the three tools; their input errors raise ValueError with the tools' one-line messages
// (one line per violation), numerical failures RuntimeError. Long work releases the GIL; Ctrl-C
// stops a DEM impact at its next sample with its checkpoint kept, then raises KeyboardInterrupt.
#include <fmt/core.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "fitting/calibration.hpp"
#include "fitting/form_error.hpp"
#include "fitting/model_family.hpp"
#include "generated/version.hpp"
#include "models/cvode_integrator.hpp"
#include "models/form_registry.hpp"
#include "src/dem_run/bed.hpp"
#include "src/dem_run/impact.hpp"
#include "src/dem_run/output.hpp"
#include "src/dem_run/scene.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/input_error.hpp"
#include "src/model_io/model_file.hpp"
#include "src/io/tool_main.hpp"
#include "src/model_io/trace_file.hpp"
#include "src/poncelet_fit/report.hpp"
#include "src/predict_depth/prediction.hpp"

namespace py = pybind11;
using gi::io::InputError;

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

std::string fmt_number(double x) {
  return fmt::format("{}", x);
}
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A vector moved into a numpy array without a copy: the array owns it through a capsule.
// One-dimensional, or of `shape` (that of the speeds asked for: () for a single float).
py::array_t<double> to_numpy(std::vector<double>&& v,
                             const std::optional<std::vector<py::ssize_t>>& shape = std::nullopt) {
  auto* owned = new std::vector<double>(std::move(v));
  py::capsule free(owned, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  const std::vector<py::ssize_t> dims =
      shape ? *shape : std::vector<py::ssize_t>{static_cast<py::ssize_t>(owned->size())};
  return py::array_t<double>(dims, owned->data(), free);
}

// A message for Python: each line made printable as the tools print it, the lines kept.
std::string message(std::string_view what) {
  std::string out;
  for (std::size_t start = 0;;) {
    const std::size_t end = std::min(what.find('\n', start), what.size());
    out += gi::io::printable(what.substr(start, end - start));
    if (end == what.size()) return out;
    out += '\n';
    start = end + 1;
  }
}

// JSON between Python and nlohmann, through the json module's text (doubles round-trip).
nlohmann::json from_python(const py::handle& value, const std::string& what) {
  try {
    const auto text =
        py::module_::import("json").attr("dumps")(value, py::arg("allow_nan") = false);
    return nlohmann::json::parse(text.cast<std::string>());
  } catch (py::error_already_set& e) {
    throw InputError(what, "", "", std::string("not JSON-like data: ") + e.what());
  }
}
py::object to_python(const nlohmann::ordered_json& value) {
  return py::module_::import("json").attr("loads")(value.dump());
}

std::string path_text(const py::handle& p) {
  return py::str(py::module_::import("os").attr("fspath")(p)).cast<std::string>();
}

// A calibrated model with what its file holds beside it (covariance, form error).
struct Model {
  gi::io::ModelDocument document;
  std::string source;

  static Model from_json(const nlohmann::json& j, const std::string& source) {
    Model m{{gi::io::parse_model(j, source), std::nullopt, std::nullopt, std::nullopt}, source};
    m.document.covariance = gi::io::parse_covariance(j, m.document.model, source);
    m.document.form_error = gi::io::parse_form_error(j, source);
    m.document.diameter = gi::io::parse_projectile_diameter(j, source);
    return m;
  }
  nlohmann::ordered_json to_json() const { return gi::io::document_to_json(document); }
};

Model load_model(const py::object& path) {
  const std::string p = path_text(path);
  return {gi::io::read_model_document(p), p};
}

std::vector<double> checked_speeds(const Array& v0) {
  std::vector<double> speeds(v0.data(), v0.data() + v0.size());
  for (double v : speeds)
    if (!gi::models::kSpeedRange.contains(v))
      throw InputError("v0", "", fmt_number(v),
                       "expected speeds " + gi::models::describe(gi::models::kSpeedRange, "m/s"));
  return speeds;
}

gi::predict::PredictOptions predict_options(const std::string& method, double z_max, double t_max,
                                            double rtol) {
  gi::predict::PredictOptions o;
  if (method != "exact" && method != "cvode")
    throw InputError("method", "", method, "expected exact or cvode");
  o.method = method == "cvode" ? gi::predict::Method::cvode : gi::predict::Method::exact;
  o.cvode.rel_tol = rtol;
  o.limits = {z_max, t_max};
  std::vector<std::string> problems = o.limits.validate();
  for (auto& e : o.cvode.validate()) problems.push_back(std::move(e));
  if (!problems.empty()) throw InputError::all(problems);
  return o;
}

py::dict predict(const Model& m, const Array& v0, const std::string& method, bool uncertainty,
                 double z_max, double t_max, double rtol) {
  const std::vector<double> speeds = checked_speeds(v0);
  gi::predict::PredictOptions options = predict_options(method, z_max, t_max, rtol);
  if (uncertainty) {
    if (!m.document.covariance && !m.document.form_error)
      throw InputError(m.source, "covariance", "",
                       "missing, and so is form_error; uncertainty=True needs either");
    options.covariance = m.document.covariance;
    options.form_error = m.document.form_error;
  }
  std::vector<gi::predict::Prediction> rows;
  {
    py::gil_scoped_release release;
    rows = gi::predict::predict(m.document.model, speeds, options);
  }
  const std::size_t n = rows.size();
  std::vector<double> depth(n), t_stop(n), final_speed(n), t_switch(n, nan), v_switch(n, nan);
  std::vector<double> depth_sigma(n, nan), t_stop_sigma(n, nan), depth_form(n, nan),
      t_stop_form(n, nan);
  py::list end;
  bool switches = false;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& r = rows[i].result;
    depth[i] = r.depth, t_stop[i] = r.time, final_speed[i] = r.final_speed;
    end.append(gi::models::to_string(r.end));
    if (!r.switch_times.empty()) {
      t_switch[i] = r.switch_times.front(), v_switch[i] = r.switch_speeds.front();
      switches = true;
    }
    if (rows[i].spread)
      depth_sigma[i] = rows[i].spread->depth, t_stop_sigma[i] = rows[i].spread->time;
    if (rows[i].form_spread)
      depth_form[i] = rows[i].form_spread->depth, t_stop_form[i] = rows[i].form_spread->time;
  }
  std::vector<py::ssize_t> shape(v0.shape(), v0.shape() + v0.ndim());
  py::dict out;
  out["v0"] = to_numpy(std::vector<double>(speeds), shape);
  out["depth"] = to_numpy(std::move(depth), shape);
  out["t_stop"] = to_numpy(std::move(t_stop), shape);
  out["final_speed"] = to_numpy(std::move(final_speed), shape);
  out["end"] =
      py::module_::import("numpy").attr("array")(end).attr("reshape")(py::tuple(py::cast(shape)));
  if (switches || m.document.model.h->region_count() > 1) {
    out["t_switch"] = to_numpy(std::move(t_switch), shape);
    out["v_switch"] = to_numpy(std::move(v_switch), shape);
  }
  if (options.covariance) {
    out["depth_sigma"] = to_numpy(std::move(depth_sigma), shape);
    out["t_stop_sigma"] = to_numpy(std::move(t_stop_sigma), shape);
  }
  if (options.form_error) {
    out["depth_form_sigma"] = to_numpy(std::move(depth_form), shape);
    out["t_stop_form_sigma"] = to_numpy(std::move(t_stop_form), shape);
  }
  return out;
}

py::dict trajectory(const Model& m, double v0, const std::optional<Array>& times, int samples,
                    double rtol, double z_max, double t_max) {
  checked_speeds(Array(py::float_(v0)));
  const auto options = predict_options("cvode", z_max, t_max, rtol);
  if (!times && !(samples >= 2 && samples <= 10'000'000))
    throw InputError("samples", "", std::to_string(samples), "expected 2 to 10000000");
  std::vector<double> t;
  if (times) {
    t.assign(times->data(), times->data() + times->size());
    for (std::size_t i = 0; i < t.size(); ++i)
      if (!(std::isfinite(t[i]) && t[i] >= 0.0 && (i == 0 || t[i] >= t[i - 1])))
        throw InputError("t", "", fmt_number(t[i]),
                         "expected finite times >= 0 in non-decreasing order (s)");
  }
  gi::models::Trajectory out;
  {
    py::gil_scoped_release release;
    gi::models::CvodeIntegrator cvode(options.cvode);
    if (!times) {
      const double end = cvode.integrate(m.document.model, v0, options.limits).time;
      t.resize(static_cast<std::size_t>(samples));
      for (int i = 0; i < samples; ++i) t[std::size_t(i)] = end * 1.05 * i / (samples - 1);
    }
    cvode.integrate(m.document.model, v0, options.limits, t, &out);
  }
  py::dict d;
  d["t"] = to_numpy(std::move(out.time));
  d["z"] = to_numpy(std::move(out.depth));
  d["v"] = to_numpy(std::move(out.speed));
  d["F"] = to_numpy(std::move(out.force));
  return d;
}

// The model carried to another sphere by a scaling law (predict_depth --to-diameter).
Model transfer(const Model& m, double diameter, std::optional<double> density,
               const std::string& law, std::optional<double> from_diameter, double friction_ratio,
               double grain_density_ratio, const std::vector<Model>& others) {
  gi::predict::TransferRequest request;
  request.law = law;
  request.from_diameter = from_diameter.value_or(m.document.diameter.value_or(0.0));
  request.to_diameter = diameter;
  request.to_density = density.value_or(0.0);
  request.friction_ratio = friction_ratio;
  request.grain_density_ratio = grain_density_ratio;
  for (const auto& o : others) {
    if (!o.document.diameter)
      throw InputError(o.source, "projectile", "",
                       "missing; the fitted law needs each model's diameter");
    request.others.push_back({o.document.model, o.document.covariance, *o.document.diameter});
  }
  auto t = gi::predict::transfer_model(
      m.document.model, m.document.covariance ? &*m.document.covariance : nullptr, request);
  Model out{{std::move(t.model), std::move(t.covariance), m.document.form_error, diameter},
            m.source + " carried by " + law};
  return out;
}

// A trace from a path (HDF5 or CSV, as poncelet_fit reads them) or a dict of arrays
// {"t", "z", optional "v", "F", "v0", "g"; "mass" unless given to fit()}.
gi::fitting::Trace to_trace(const py::handle& item, std::size_t index, std::optional<double> mass,
                            std::size_t min_rows) {
  const gi::io::TraceReadOptions options{.mass = mass, .v0 = std::nullopt, .min_rows = min_rows};
  if (!py::isinstance<py::dict>(item)) return gi::io::read_trace(path_text(item), options);
  const auto d = py::reinterpret_borrow<py::dict>(item);
  const std::string source = "traces[" + std::to_string(index) + "]";
  gi::fitting::Trace t;
  t.source = source;
  auto column = [&](const char* key, bool required) {
    if (!d.contains(key)) {
      if (required) throw InputError(source, key, "", "missing; a trace needs t and z (arrays)");
      return std::vector<double>{};
    }
    const Array a = Array::ensure(d[key]);
    if (!a || a.ndim() != 1)
      throw InputError(source, key, "", "expected a one-dimensional array of numbers");
    return std::vector<double>(a.data(), a.data() + a.size());
  };
  auto number = [&](const char* key) -> std::optional<double> {
    if (!d.contains(key)) return std::nullopt;
    try {
      return d[key].cast<double>();
    } catch (const py::cast_error&) {
      throw InputError(source, key, "", "expected a number");
    }
  };
  t.t = column("t", true), t.z = column("z", true), t.v = column("v", false);
  t.F = column("F", false);
  t.mass = number("mass").value_or(0.0);
  t.gravity = number("g").value_or(9.81);
  const auto v0 = number("v0");
  if (v0) t.v0 = *v0;
  gi::io::check_trace_arrays(t, source, v0.has_value(), options);
  return t;
}

struct FitResult {
  nlohmann::ordered_json document;
  std::string best;
};

FitResult fit(const py::list& items, std::vector<std::string> h, std::vector<std::string> f,
              const std::string& route, bool form_error, std::optional<double> mass,
              int global_evals, int local_evals, unsigned seed, double rtol) {
  gi::fitting::FitOptions options;
  if (route != "trajectory" && route != "force")
    throw InputError("route", "", route, "expected trajectory or force");
  options.route = route == "force" ? gi::fitting::Route::force : gi::fitting::Route::trajectory;
  options.global.max_evaluations = global_evals;
  options.local.max_evaluations = local_evals;
  options.global.seed = seed;
  options.rtol = rtol;
  if (const auto problems = options.validate(); !problems.empty()) throw InputError::all(problems);
  gi::io::check_names(h, gi::models::velocity_drag_forms(), "h", "form");
  gi::io::check_names(f, gi::models::depth_resistance_forms(), "f", "form");
  if (mass && !gi::models::kMassRange.contains(*mass))
    throw InputError("mass", "", fmt_number(*mass),
                     "expected " + gi::models::describe(gi::models::kMassRange, "kg"));
  if (items.empty()) throw InputError("traces", "", "", "empty; give one or more traces");
  std::vector<gi::fitting::Trace> traces;
  const std::size_t min_rows = gi::fitting::largest_family_size() + 1;
  for (std::size_t i = 0; i < items.size(); ++i)
    traces.push_back(to_trace(items[i], i, mass, min_rows));
  if (options.route == gi::fitting::Route::force)
    for (const auto& t : traces)
      if (!t.has_force()) throw InputError(t.source, "F", "", "missing; the force route needs F");
  FitResult out;
  {
    py::gil_scoped_release release;
    const auto start = std::chrono::steady_clock::now();
    const auto fits = gi::fitting::fit_all(traces, options, h, f);
    std::optional<gi::models::FormError> error;
    if (form_error && traces.size() >= 3)
      error = gi::fitting::leave_one_out(traces, fits.front().family, options);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.document =
        gi::fit_tool::fit_document(fits, traces, {{"granimpact.fit"}, options, seconds, error});
    out.best = fits.front().family.label();
  }
  return out;
}

// A DEM run's overrides: {"key": value} (numbers, booleans, strings, lists as TOML) or
// ["key=value", ...] as dem_run --set takes them.
std::vector<std::string> overrides_of(const py::object& set) {
  std::vector<std::string> out;
  if (set.is_none()) return out;
  if (py::isinstance<py::dict>(set)) {
    for (auto [key, value] : py::reinterpret_borrow<py::dict>(set)) {
      const auto j = from_python(value, "set[" + py::str(key).cast<std::string>() + "]");
      out.push_back(py::str(key).cast<std::string>() + "=" + j.dump());
    }
    return out;
  }
  for (auto item : set) out.push_back(py::str(item).cast<std::string>());
  return out;
}

py::list run_dem(const std::string& scene_name,
                 const std::optional<std::vector<double>>& speeds_given, int threads_given,
                 const py::object& set, const std::optional<py::object>& bed_given,
                 const std::optional<py::object>& output, const py::object& progress, bool resume,
                 double checkpoint_every, const std::string& profile) {
  using namespace gi::dem_run;
  const Scene scene = load_scene(scene_name, overrides_of(set), profile);
  if (scene.explicit_particles())
    throw InputError(scene_name, "particles", "",
                     "expected a scene with a bed (this one lists its particles explicitly)");
  if (!(threads_given >= 0 && threads_given <= 4096))
    throw InputError("threads", "", std::to_string(threads_given),
                     "expected 0 (all cores) to 4096");
  if (!(checkpoint_every >= 0.0 && std::isfinite(checkpoint_every)))
    throw InputError("checkpoint_every", "", fmt_number(checkpoint_every),
                     "expected seconds >= 0 (0: never)");
  const std::vector<double> speeds = speeds_given ? *speeds_given : scene.projectile.speeds;
  check_speeds(speeds, "speeds");
  const int threads = scene.thread_count(threads_given);
  const std::filesystem::path dir = output ? path_text(*output) : scene.output.directory;
  gi::io::make_output_directory(dir, output ? "output" : "output.directory");

  // Progress and Ctrl-C: the callbacks run with the GIL taken back; a pending signal (or an
  // exception from the user's callback) is kept and re-raised once the engine has stopped.
  std::atomic<bool> stop{false};
  std::optional<py::error_already_set> pending;
  // `info` builds the dict the callback is given (with the GIL held).
  auto report = [&](auto&& info) {
    py::gil_scoped_acquire acquire;
    if (pending) return;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (!progress.is_none()) progress(info());
    } catch (py::error_already_set& e) {
      pending = std::move(e);
      stop = true;
    }
  };
  FoundBed found = find_bed(scene, bed_given ? path_text(*bed_given) : std::string(), dir);
  Bed bed;
  struct Interrupted {};
  bool interrupted = false;
  {
    py::gil_scoped_release release;
    if (found.bed) {
      bed = std::move(*found.bed);
    } else {
      // Bed preparation has no checkpoint: an interrupt ends it at its next progress line.
      try {
        bed = prepare_bed(scene, threads, [&](const std::string& line) {
          report([&] { return py::dict(py::arg("stage") = "bed", py::arg("message") = line); });
          if (stop) throw Interrupted{};
        });
        write_bed(found.path, bed, scene);
      } catch (const Interrupted&) {
        interrupted = true;
      }
    }
  }
  if (interrupted) throw std::move(*pending);
  const std::vector<gi::dem::SpringRecord> springs =
      scene.run.restore_springs ? bed.springs : std::vector<gi::dem::SpringRecord>{};
  py::list results;
  for (double v0 : speeds) {
    const std::string stem = (dir / impact_name(v0)).string();
    const CheckpointOptions cp{stem + ".checkpoint", checkpoint_every, 0.0, resume, &stop};
    ImpactResult r;
    {
      py::gil_scoped_release release;
      auto on_progress = [&](const ImpactProgress& p) {
        report([&] {
          return py::dict(py::arg("stage") = "impact", py::arg("v0") = v0, py::arg("t") = p.time,
                          py::arg("t_max") = p.t_max, py::arg("z") = p.depth,
                          py::arg("v") = p.speed, py::arg("eta_seconds") = p.eta_seconds);
        });
      };
      r = run_impact(scene, bed.grains, springs, v0, threads, on_progress, cp);
      if (r.ended != "interrupted") {
        write_impact(stem + ".h5", r, scene,
                     {found.path, bed.stats.height, bed.stats.packing_fraction});
        write_snapshot_vtk(stem, r);
      }
    }
    if (r.ended == "interrupted") {
      if (pending) throw std::move(*pending);
      throw std::runtime_error("DEM impact interrupted; its checkpoint is " + cp.path);
    }
    py::dict d;
    d["v0"] = v0, d["depth"] = r.depth, d["t_stop"] = r.t_stop, d["ended"] = r.ended;
    d["mass"] = r.mass, d["steps"] = r.steps, d["wall_seconds"] = r.wall_seconds;
    d["path"] = stem + ".h5", d["bed"] = found.path;
    d["t"] = to_numpy(std::move(r.t)), d["z"] = to_numpy(std::move(r.z));
    d["v"] = to_numpy(std::move(r.v)), d["F"] = to_numpy(std::move(r.F));
    d["F_avg"] = to_numpy(std::move(r.F_avg));
    results.append(d);
  }
  if (pending) throw std::move(*pending);
  return results;
}

}  // namespace

PYBIND11_MODULE(granimpact, m) {
  m.doc() =
      "granimpact: granular impact from Python. Poncelet models (load_model, Model, predict, "
      "trajectory), their calibration to traces (fit), and DEM impacts (run_dem). docs/python.md";
  m.attr("__version__") = std::string(gi::version);

  // The tools' two kinds of error: bad input (exit 2) is ValueError, a numerical failure
  // (exit 3) RuntimeError; messages made printable as the tools print them.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, message(e.what()).c_str());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, message(e.what()).c_str());
    }
  });

  py::class_<Model>(m, "Model",
                    "A calibrated Poncelet model, m z'' = m g - f(z) - h(z) z'|z'|, with its fit's "
                    "covariance and form error when it has them (docs/model-file.md).")
      .def(py::init([](const py::dict& d) {
             return Model::from_json(from_python(d, "model"), "model");
           }),
           py::arg("document"),
           "From a dict: {\"model\": {...}} as in a model file, or the bare model "
           "{\"mass\", \"g\", \"h\": {\"form\", ...}, \"f\": {\"form\", ...}}.")
      .def(
          "to_dict", [](const Model& self) { return to_python(self.to_json()); },
          "The model file's content: {\"model\": ...} and, when known, covariance and form_error.")
      .def(
          "write",
          [](const Model& self, const py::object& path) {
            gi::io::AtomicFile file(path_text(path));
            file.stream() << self.to_json().dump(2) << '\n';
            file.commit();
          },
          py::arg("path"), "Write it as a model file (predict_depth reads it).")
      .def_property_readonly("mass", [](const Model& s) { return s.document.model.mass; })
      .def_property_readonly("g", [](const Model& s) { return s.document.model.gravity; })
      .def_property_readonly("label",
                             [](const Model& s) {
                               return std::string(s.document.model.h->form()) + " + " +
                                      std::string(s.document.model.f->form());
                             })
      .def("__repr__", [](const Model& s) {
        return "<granimpact.Model " + gi::io::model_to_json(s.document.model).dump() + ">";
      });

  m.def("load_model", &load_model, py::arg("path"),
        "A model file as poncelet_fit writes it (or any {\"model\": ...} JSON).");
  m.def("predict", &predict, py::arg("model"), py::arg("v0"), py::arg("method") = "exact",
        py::arg("uncertainty") = false, py::arg("z_max") = 10.0, py::arg("t_max") = 100.0,
        py::arg("rtol") = 1e-10,
        "Depth (m), stopping time (s) and how each impact ended, for a speed or an array of "
        "speeds (m/s); arrays of v0's shape in a dict. t_switch and v_switch for a two-regime h "
        "(NaN where the switch depth is not reached); with uncertainty=True depth_sigma, "
        "t_stop_sigma (the fit's covariance) and depth_form_sigma, t_stop_form_sigma (the "
        "form's leave-one-out error), each where the model has it (NaN where it does not apply).");
  m.def("trajectory", &trajectory, py::arg("model"), py::arg("v0"), py::arg("t") = py::none(),
        py::arg("samples") = 1000, py::arg("rtol") = 1e-10, py::arg("z_max") = 10.0,
        py::arg("t_max") = 100.0,
        "z(t), v(t) and the force F(t) of one impact by CVODE, at the times t (s) or at `samples` "
        "times up to 1.05 t_stop; a dict of arrays t, z, v, F.");

  m.def("transfer", &transfer, py::arg("model"), py::arg("diameter"),
        py::arg("density") = py::none(), py::arg("law") = "katsuragi-durian",
        py::arg("from_diameter") = py::none(), py::arg("friction_ratio") = 1.0,
        py::arg("grain_density_ratio") = 1.0, py::arg("others") = std::vector<Model>{},
        "The model carried to a sphere of this diameter (m) and density (kg/m^3; default the "
        "calibrated one's) by a scaling law: katsuragi-durian, uehara, or fitted (with `others`, "
        "calibrations of the same family at other diameters); its covariance scaled alike "
        "(docs/poncelet-fit.md, \"Another projectile\").");

  py::class_<FitResult>(m, "FitResult",
                        "The regime comparison of a fit and its first-ranked model.")
      .def_property_readonly("best", [](const FitResult& r) { return r.best; })
      .def_property_readonly("model",
                             [](const FitResult& r) {
                               return Model::from_json(nlohmann::json::parse(r.document.dump()),
                                                       "fit");
                             })
      .def_property_readonly(
          "candidates", [](const FitResult& r) { return to_python(r.document["candidates"]); },
          "One dict per candidate, in rank order: form, parameters (value, "
          "sigma, identifiable, at_bound), misfits, AIC, BIC, supported and why not.")
      .def(
          "to_dict", [](const FitResult& r) { return to_python(r.document); },
          "The whole model file poncelet_fit -o writes.")
      .def(
          "write",
          [](const FitResult& r, const py::object& path) {
            gi::io::AtomicFile file(path_text(path));
            file.stream() << r.document.dump(2) << '\n';
            file.commit();
          },
          py::arg("path"), "Write the model file (predict_depth reads it).");

  m.def("fit", &fit, py::arg("traces"), py::arg("h") = std::vector<std::string>{},
        py::arg("f") = std::vector<std::string>{}, py::arg("route") = "trajectory",
        py::arg("form_error") = true, py::arg("mass") = py::none(), py::arg("global_evals") = 200,
        py::arg("local_evals") = 200, py::arg("seed") = 1u, py::arg("rtol") = 1e-9,
        "Calibrate every h x f form (or those named) jointly to the traces, as poncelet_fit "
        "does. A trace is a file path (HDF5 from dem_run, or CSV) or a dict of arrays t, z "
        "(and v, F) with mass (and v0, g). Returns a FitResult.");
  m.def(
      "forms",
      [] {
        py::dict d;
        py::list h, f;
        for (auto n : gi::models::velocity_drag_forms()) h.append(std::string(n));
        for (auto n : gi::models::depth_resistance_forms()) f.append(std::string(n));
        d["h"] = h, d["f"] = f;
        return d;
      },
      "The registered h and f forms, by name.");

  m.def("run_dem", &run_dem, py::arg("scene") = "small", py::arg("speeds") = py::none(),
        py::arg("threads") = 0, py::arg("set") = py::none(), py::arg("bed") = py::none(),
        py::arg("output") = py::none(), py::arg("progress") = py::none(), py::arg("resume") = false,
        py::arg("checkpoint_every") = 600.0, py::arg("profile") = "",
        "Run a scene's impacts with the DEM engine, as dem_run does: scene is a TOML file or a "
        "preset name; set a dict of scene overrides ({\"run.t_max\": 0.02}) or a list of "
        "\"key=value\"; profile a named shortcut (dem_run --profile); the bed is reused from the "
        "output directory, given, or prepared. Writes "
        "each impact's HDF5 file and returns one dict per speed (v0, depth, t_stop, ended, path, "
        "and the arrays t, z, v, F, F_avg). progress(dict) is called about twice a second. "
        "Ctrl-C stops the running impact with its checkpoint kept (resume=True continues it) and "
        "raises KeyboardInterrupt.");
}
