#include "src/model_io/trace_file.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "src/io/atomic_file.hpp"
#include "src/io/hdf5_handle.hpp"
#include "src/io/input_error.hpp"
#include "src/io/parse_number.hpp"

namespace gi::io {

namespace {

std::string trim(std::string s) {
  const auto a = s.find_first_not_of(" \t\r");
  const auto b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

std::string number_text(double x) {
  std::ostringstream o;
  o.precision(10);
  o << x;
  return o.str();
}

bool parse_double(const std::string& text, double& value) {
  return parse_number(trim(text), value);
}

// Fills v0 and checks the whole trace; `where(row)` names a row for the messages.
template <class Where>
void finish(fitting::Trace& trace, const std::string& path, const TraceReadOptions& options,
            bool have_v0, Where&& where) {
  if (options.mass) trace.mass = *options.mass;
  if (options.v0) {
    trace.v0 = *options.v0;
  } else if (!have_v0) {
    if (trace.has_speed() && !trace.v.empty())
      trace.v0 = trace.v.front();
    else if (trace.size() >= 2)
      trace.v0 = (trace.z[1] - trace.z[0]) / (trace.t[1] - trace.t[0]);
  }
  const auto problems = fitting::check_trace(trace, options.min_rows);
  if (problems.empty()) {
    if (!(trace.t.front() >= 0.0))
      throw InputError(path, where(1) + " t", number_text(trace.t.front()),
                       "t >= 0 (t = 0 at first contact)");
    return;
  }
  // Every problem check_trace found, one line each.
  std::vector<std::string> lines;
  for (const auto& p : problems) {
    if (p.column == "mass")
      lines.emplace_back(
          InputError(path, "mass",
                     std::isfinite(p.value) && p.value != 0 ? number_text(p.value) : "",
                     (p.value == 0 ? "missing or not positive; " : "") + p.expected +
                         " (give it in the file or with --mass)")
              .what());
    else if (p.column == "v0" || p.column == "g" || p.column == "diameter")
      lines.emplace_back(InputError(path, p.column, number_text(p.value), p.expected).what());
    else if (p.row == 0)
      lines.emplace_back(
          InputError(path, "column " + p.column, number_text(p.value), p.expected).what());
    else
      lines.emplace_back(
          InputError(path, where(p.row) + " " + p.column, number_text(p.value), p.expected).what());
  }
  throw InputError::all(lines);
}

}  // namespace

fitting::Trace read_trace_csv(const std::string& path, const TraceReadOptions& options) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "", "cannot open the file (does it exist?)");
  fitting::Trace trace;
  trace.source = path;
  bool have_v0 = false;
  std::vector<std::size_t> line_of_row;
  std::string line;
  std::size_t number = 0;
  std::vector<std::string> columns;
  std::map<std::string, std::vector<double>*> targets = {
      {"t", &trace.t}, {"z", &trace.z}, {"v", &trace.v}, {"F", &trace.F}};
  std::vector<std::vector<double>*> order;
  while (std::getline(in, line)) {
    ++number;
    const std::string t = trim(line);
    if (t.empty()) continue;
    if (t[0] == '#') {
      const auto eq = t.find('=');
      if (eq == std::string::npos) continue;  // a plain comment
      const std::string key = trim(t.substr(1, eq - 1)), value = trim(t.substr(eq + 1));
      double x = 0.0;
      if (key == "mass" || key == "v0" || key == "g" || key == "diameter") {
        if (!parse_double(value, x))
          throw InputError(path, "line " + std::to_string(number) + " " + key, value,
                           "a number in SI units");
        if (key == "mass") trace.mass = x;
        if (key == "v0") {
          trace.v0 = x;
          have_v0 = true;
        }
        if (key == "g") trace.gravity = x;
        if (key == "diameter") trace.diameter = x;
      }
      continue;
    }
    std::vector<std::string> cells;
    std::stringstream ss(t);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(trim(cell));
    if (columns.empty()) {
      columns = cells;
      for (const auto& c : columns) {
        auto it = targets.find(c);
        order.push_back(it == targets.end() ? nullptr : it->second);  // extra columns are ignored
      }
      for (const char* required : {"t", "z"})
        if (std::find(columns.begin(), columns.end(), std::string(required)) == columns.end())
          throw InputError(
              path, "line " + std::to_string(number) + " header", t,
              std::string("a header naming the columns, with at least t and z (missing ") +
                  required + ")");
      continue;
    }
    if (cells.size() != columns.size())
      throw InputError(path, "line " + std::to_string(number), t,
                       std::to_string(columns.size()) + " comma-separated values as in the header");
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (!order[c]) continue;
      double x = 0.0;
      if (!parse_double(cells[c], x) || !std::isfinite(x))
        throw InputError(path, "line " + std::to_string(number) + " " + columns[c], cells[c],
                         "a finite number");
      order[c]->push_back(x);
    }
    line_of_row.push_back(number);
  }
  if (columns.empty())
    throw InputError(path, "header", "", "a header line naming the columns (t,z[,v][,F])");
  finish(trace, path, options, have_v0, [&](std::size_t row) {
    return "line " + std::to_string(row <= line_of_row.size() ? line_of_row[row - 1] : 0);
  });
  return trace;
}

fitting::Trace read_trace_hdf5(const std::string& path, const TraceReadOptions& options) {
  auto file = hdf5::open_read(path);
  if (!file) throw InputError(path, "", "", "cannot open as HDF5 (does it exist?)");
  fitting::Trace trace;
  trace.source = path;
  bool have_v0 = false;
  try {
    for (const char* name : {"/trace/t", "/trace/z"})
      if (!hdf5::exists(file, name))
        throw InputError(path, name, "", "missing; a trace file has /trace/t and /trace/z");
    trace.t = hdf5::read_vector(file, "/trace/t");
    trace.z = hdf5::read_vector(file, "/trace/z");
    if (hdf5::exists(file, "/trace/v")) trace.v = hdf5::read_vector(file, "/trace/v");
    if (hdf5::exists(file, "/trace/F")) trace.F = hdf5::read_vector(file, "/trace/F");
    if (hdf5::has_attribute(file, "mass")) trace.mass = hdf5::read_double_attribute(file, "mass");
    if (hdf5::has_attribute(file, "v0")) {
      trace.v0 = hdf5::read_double_attribute(file, "v0");
      have_v0 = true;
    }
    if (hdf5::has_attribute(file, "g")) trace.gravity = hdf5::read_double_attribute(file, "g");
    if (hdf5::has_attribute(file, "diameter"))
      trace.diameter = hdf5::read_double_attribute(file, "diameter");
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path, "", "", e.what());
  }
  finish(trace, path, options, have_v0,
         [](std::size_t row) { return "/trace row " + std::to_string(row); });
  return trace;
}

void check_trace_arrays(fitting::Trace& trace, const std::string& source, bool have_v0,
                        const TraceReadOptions& options) {
  if (trace.size() == 0) throw InputError(source, "t", "", "no samples");
  finish(trace, source, options, have_v0,
         [](std::size_t row) { return "row " + std::to_string(row); });
}

fitting::Trace read_trace(const std::string& path, const TraceReadOptions& options) {
  if (!std::filesystem::exists(path)) throw InputError(path, "", "", "no such file");
  std::ifstream in(path, std::ios::binary);
  char signature[8] = {};
  in.read(signature, 8);
  const bool is_hdf5 = in.gcount() == 8 && std::string(signature, 8) == "\x89HDF\r\n\x1a\n";
  return is_hdf5 ? read_trace_hdf5(path, options) : read_trace_csv(path, options);
}

void write_trace_hdf5(const std::string& path, const fitting::Trace& trace) {
  hdf5::write_file(path, [&](const hdf5::Handle& file) {
    hdf5::write_attribute(file, "mass", trace.mass);
    hdf5::write_attribute(file, "v0", trace.v0);
    hdf5::write_attribute(file, "g", trace.gravity);
    auto group = hdf5::create_group(file, "trace");
    hdf5::write_vector(group, "t", trace.t);
    hdf5::write_vector(group, "z", trace.z);
    if (trace.has_speed()) hdf5::write_vector(group, "v", trace.v);
    if (trace.has_force()) hdf5::write_vector(group, "F", trace.F);
  });
}

void write_trace_csv(const std::string& path, const fitting::Trace& trace) {
  AtomicFile file(path);
  auto& out = file.stream();
  out.precision(17);
  out << "# mass=" << trace.mass << "\n# v0=" << trace.v0 << "\n# g=" << trace.gravity << "\n";
  out << "t,z" << (trace.has_speed() ? ",v" : "") << (trace.has_force() ? ",F" : "") << "\n";
  for (std::size_t i = 0; i < trace.size(); ++i) {
    out << trace.t[i] << ',' << trace.z[i];
    if (trace.has_speed()) out << ',' << trace.v[i];
    if (trace.has_force()) out << ',' << trace.F[i];
    out << '\n';
  }
  file.commit();
}

}  // namespace gi::io
