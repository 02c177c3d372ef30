#include "fitting/trace.hpp"

#include <algorithm>
#include <cmath>

namespace gi::fitting {

double Trace::max_depth() const {
  double d = 0.0;
  for (double x : z) d = std::max(d, x);
  return d;
}

std::vector<TraceProblem> check_trace(const Trace& trace, std::size_t min_rows) {
  std::vector<TraceProblem> out;
  if (!(trace.mass > 0.0) || !std::isfinite(trace.mass))
    out.push_back({0, "mass", trace.mass, "the projectile mass: a finite number > 0 (kg)"});
  if (!(trace.v0 > 0.0) || !std::isfinite(trace.v0))
    out.push_back({0, "v0", trace.v0, "the impact speed: a finite number > 0 (m/s)"});
  const std::size_t n = trace.t.size();
  if (trace.z.size() != n) out.push_back({0, "z", double(trace.z.size()), "as many values as t"});
  if (trace.has_speed() && trace.v.size() != n)
    out.push_back({0, "v", double(trace.v.size()), "as many values as t"});
  if (trace.has_force() && trace.F.size() != n)
    out.push_back({0, "F", double(trace.F.size()), "as many values as t"});
  if (n < min_rows)
    out.push_back({0, "t", double(n),
                   "at least " + std::to_string(min_rows) + " rows (more rows than parameters)"});
  if (!out.empty()) return out;
  auto finite = [&](const std::vector<double>& column, const char* name) {
    for (std::size_t i = 0; i < column.size(); ++i)
      if (!std::isfinite(column[i])) {
        out.push_back({i + 1, name, column[i], "a finite number"});
        return;
      }
  };
  finite(trace.t, "t");
  finite(trace.z, "z");
  finite(trace.v, "v");
  finite(trace.F, "F");
  for (std::size_t i = 1; i < n; ++i)
    if (!(trace.t[i] > trace.t[i - 1])) {
      out.push_back({i + 1, "t", trace.t[i],
                     "time strictly increasing (the previous row has t = " +
                         std::to_string(trace.t[i - 1]) + ")"});
      break;
    }
  return out;
}

namespace {
template <class Pick>
Trace select(const Trace& trace, std::size_t count, Pick&& pick) {
  Trace out;
  out.source = trace.source;
  out.mass = trace.mass;
  out.v0 = trace.v0;
  out.gravity = trace.gravity;
  auto take = [&](const std::vector<double>& from, std::vector<double>& to) {
    if (from.empty()) return;
    to.resize(count);
    for (std::size_t i = 0; i < count; ++i) to[i] = pick(from, i);
  };
  take(trace.t, out.t);
  take(trace.z, out.z);
  take(trace.v, out.v);
  take(trace.F, out.F);
  return out;
}
}  // namespace

Trace subsample(const Trace& trace, std::size_t count) {
  const std::size_t n = trace.size();
  if (count >= n || count < 2) return trace;
  return select(trace, count, [&](const std::vector<double>& c, std::size_t i) {
    return c[(i * (n - 1)) / (count - 1)];
  });
}

std::vector<double> time_derivative(const Trace& t, const std::vector<double>& values) {
  std::vector<double> out(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = std::min(i + 1, t.size() - 1);
    out[i] = b > a ? (values[b] - values[a]) / (t.t[b] - t.t[a]) : 0.0;
  }
  return out;
}

std::vector<double> speed_or_derivative(const Trace& t) {
  return t.has_speed() ? t.v : time_derivative(t, t.z);
}

std::size_t rest_index(const Trace& trace, double rest_fraction) {
  const auto v = speed_or_derivative(trace);
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i] <= rest_fraction * trace.v0) return i;
  return v.size();
}

Trace subsample_motion(const Trace& trace, std::size_t count) {
  const std::size_t n = trace.size();
  if (count >= n || count < 4) return subsample(trace, count);
  const std::size_t rest = rest_index(trace);
  if (rest + 1 >= n) return subsample(trace, count);
  const std::size_t tail = std::min(n - rest, std::max<std::size_t>(2, count / 10));
  const std::size_t head = std::min(rest + 1, count - tail);
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < head; ++i) rows.push_back(head > 1 ? i * rest / (head - 1) : 0);
  for (std::size_t i = 1; i <= tail; ++i) rows.push_back(rest + i * (n - 1 - rest) / tail);
  rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
  return select(trace, rows.size(),
                [&](const std::vector<double>& c, std::size_t i) { return c[rows[i]]; });
}

Trace block_average(const Trace& trace, std::size_t window) {
  const std::size_t n = trace.size();
  if (window <= 1 || n == 0) return trace;
  const std::size_t count = n / window;
  return select(trace, count, [&](const std::vector<double>& c, std::size_t i) {
    double sum = 0.0;
    for (std::size_t j = i * window; j < (i + 1) * window; ++j) sum += c[j];
    return sum / static_cast<double>(window);
  });
}

}  // namespace gi::fitting
