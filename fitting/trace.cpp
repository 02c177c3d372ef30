#include "fitting/trace.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "models/poncelet_model.hpp"

namespace gi::fitting {

double Trace::max_depth() const {
  double d = 0.0;
  for (double x : z) d = std::max(d, x);
  return d;
}

namespace {
// Bounds on the samples, so that the misfit of any model stays finite: the models' own ranges
// (models/poncelet_model.hpp) for mass, g and speeds, and these for the rest.
constexpr double kLength = 1e3;  // |z|, m
constexpr double kTime = 1e6;    // t, s
constexpr double kForce = 1e12;  // |F|, N
using models::describe;
using models::kGravityRange;
using models::kMassRange;
using models::kSpeedRange;
}  // namespace

std::vector<TraceProblem> check_trace(const Trace& trace, std::size_t min_rows) {
  std::vector<TraceProblem> out;
  if (!kMassRange.contains(trace.mass))
    out.push_back({0, "mass", trace.mass, "the projectile mass " + describe(kMassRange, "kg")});
  if (!(kSpeedRange.contains(trace.v0) && trace.v0 > 0.0))
    out.push_back({0, "v0", trace.v0, "the impact speed, > 0 and " + describe(kSpeedRange, "m/s")});
  if (!kGravityRange.contains(trace.gravity))
    out.push_back({0, "g", trace.gravity, "gravity " + describe(kGravityRange, "m/s^2")});
  if (!(trace.diameter >= 0.0 && trace.diameter <= 1e3))
    out.push_back(
        {0, "diameter", trace.diameter, "the projectile diameter, in (0, 1e3] m, or absent"});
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
  auto bounded = [&](const std::vector<double>& column, const char* name, double bound,
                     const char* unit) {
    for (std::size_t i = 0; i < column.size(); ++i)
      if (!(std::abs(column[i]) <= bound)) {
        std::ostringstream o;
        o << "a finite number of magnitude at most " << bound << " " << unit;
        out.push_back({i + 1, name, column[i], o.str()});
        return;
      }
  };
  bounded(trace.t, "t", kTime, "s");
  bounded(trace.z, "z", kLength, "m");
  bounded(trace.v, "v", kSpeedRange.upper, "m/s");
  bounded(trace.F, "F", kForce, "N");
  if (!out.empty()) return out;
  for (std::size_t i = 1; i < n; ++i)
    if (!(trace.t[i] > trace.t[i - 1])) {
      out.push_back({i + 1, "t", trace.t[i],
                     "time strictly increasing (the previous row has t = " +
                         std::to_string(trace.t[i - 1]) + ")"});
      return out;
    }
  // The motion: a fit needs more moving samples than parameters, and a projectile that goes
  // down (z positive downward).
  // A nanometre and a nanosecond: below, no solver resolves the motion.
  if (!(trace.max_depth() >= 1e-9)) {
    out.push_back({0, "z", trace.max_depth(),
                   "a projectile that goes at least 1e-9 m below the surface (z > 0 downward, "
                   "z = 0 at first contact, in m)"});
    return out;
  }
  if (!(trace.t.back() - trace.t.front() >= 1e-9)) {
    out.push_back(
        {0, "t", trace.t.back() - trace.t.front(), "a trace that lasts at least 1e-9 s (t in s)"});
    return out;
  }
  // v0 is the speed at first contact (t = 0): a trace that starts there says what it is.
  if (trace.has_speed() && trace.t.front() == 0.0 &&
      !(std::abs(trace.v.front() - trace.v0) <=
        0.5 * std::max(std::abs(trace.v0), std::abs(trace.v.front())))) {
    out.push_back({0, "v0", trace.v0,
                   "the speed at first contact: the first sample (t = 0) has v = " +
                       (std::ostringstream() << trace.v.front()).str() +
                       " m/s, more than 50 % away (v positive downward, in m/s)"});
    return out;
  }
  const std::size_t moving = rest_index(trace);
  if (moving < min_rows)
    out.push_back({0, "v0", trace.v0,
                   "a trace with at least " + std::to_string(min_rows) +
                       " samples before the projectile comes to rest (speed <= 1e-3 v0); this "
                       "one has " +
                       std::to_string(moving) +
                       " (is v0 the speed of the first sample, and v in m/s, downward?)"});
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
  out.diameter = trace.diameter;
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
