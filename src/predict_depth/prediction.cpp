#include "src/predict_depth/prediction.hpp"

#include <fmt/format.h>

#include <iterator>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "models/depth_space_solver.hpp"

namespace gi::predict {

std::vector<Prediction> predict(const models::PonceletModel& model, std::span<const double> speeds,
                                const PredictOptions& options) {
  std::vector<Prediction> rows;
  rows.reserve(speeds.size());
  const models::DepthSpaceSolver exact;
  std::optional<models::CvodeIntegrator> cvode;
  if (options.method == Method::cvode) cvode.emplace(options.cvode);
  for (double v0 : speeds) {
    Prediction row;
    row.v0 = v0;
    if (options.method == Method::exact) {
      try {
        row.result = exact.solve(model, v0, options.limits);
      } catch (const std::runtime_error& e) {  // the exact path gave up: integrate in time
        if (!cvode) cvode.emplace(options.cvode);
        row.result = cvode->integrate(model, v0, options.limits);
        row.note = std::string(e.what()) + "; this row from CVODE";
      }
    } else {
      row.result = cvode->integrate(model, v0, options.limits);
    }
    if (options.uehara) row.uehara_depth = models::uehara_depth(*options.uehara, v0, model.gravity);
    rows.push_back(std::move(row));
  }
  return rows;
}

namespace {
bool has_switch(const models::PonceletModel& model) {
  return model.h->region_count() > 1;
}

void append_number(std::string& line, double x, int precision) {
  fmt::format_to(std::back_inserter(line), "{:.{}g}", x, precision);
}
}  // namespace

void write_csv(std::ostream& out, const models::PonceletModel& model,
               std::span<const Prediction> rows, int precision) {
  const bool switches = has_switch(model);
  const bool uehara = !rows.empty() && rows.front().uehara_depth.has_value();
  std::string buffer = "v0,depth,t_stop,end";
  if (switches) buffer += ",t_switch,v_switch";
  if (uehara) buffer += ",uehara_depth";
  buffer += '\n';
  for (const auto& row : rows) {
    append_number(buffer, row.v0, precision);
    buffer += ',';
    append_number(buffer, row.result.depth, precision);
    buffer += ',';
    append_number(buffer, row.result.time, precision);
    buffer += ',';
    buffer += models::to_string(row.result.end);
    if (switches) {
      buffer += ',';
      if (!row.result.switch_times.empty())
        append_number(buffer, row.result.switch_times[0], precision);
      buffer += ',';
      if (!row.result.switch_speeds.empty())
        append_number(buffer, row.result.switch_speeds[0], precision);
    }
    if (uehara) {
      buffer += ',';
      append_number(buffer, *row.uehara_depth, precision);
    }
    buffer += '\n';
    if (buffer.size() > (1 << 16)) {
      out << buffer;
      buffer.clear();
    }
  }
  out << buffer;
}

void write_json(std::ostream& out, const models::PonceletModel& model,
                std::span<const Prediction> rows) {
  using json = nlohmann::ordered_json;
  const bool switches = has_switch(model);
  json doc;
  doc["model"] = model.describe();
  doc["units"] = {{"v0", "m/s"},     {"depth", "m"},      {"t_stop", "s"},
                  {"t_switch", "s"}, {"v_switch", "m/s"}, {"uehara_depth", "m"}};
  json list = json::array();
  for (const auto& row : rows) {
    json r = {{"v0", row.v0},
              {"depth", row.result.depth},
              {"t_stop", row.result.time},
              {"end", models::to_string(row.result.end)}};
    if (switches) {
      r["t_switch"] = row.result.switch_times.empty() ? json() : json(row.result.switch_times[0]);
      r["v_switch"] = row.result.switch_speeds.empty() ? json() : json(row.result.switch_speeds[0]);
    }
    if (row.uehara_depth) r["uehara_depth"] = *row.uehara_depth;
    list.push_back(std::move(r));
  }
  doc["rows"] = std::move(list);
  out << doc.dump(1) << '\n';
}

void write_trajectory_csv(std::ostream& out, const models::PonceletModel& model, double v0,
                          const models::Trajectory& trajectory, int precision) {
  std::string buffer = fmt::format(
      "# trajectory of the Poncelet model {}\n# mass={:.17g}\n# v0={:.17g}\n# g={:.17g}\nt,z,v,F\n",
      model.describe(), model.mass, v0, model.gravity);
  for (std::size_t i = 0; i < trajectory.time.size(); ++i) {
    fmt::format_to(std::back_inserter(buffer), "{:.{}g},{:.{}g},{:.{}g},{:.{}g}\n",
                   trajectory.time[i], precision, trajectory.depth[i], precision,
                   trajectory.speed[i], precision, trajectory.force[i], precision);
  }
  out << buffer;
}

}  // namespace gi::predict
