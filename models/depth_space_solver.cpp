#include "models/depth_space_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "models/exponential_moments.hpp"
#include "models/quadrature.hpp"

namespace gi::models {

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// One h region [begin, end) with a = 2h/m and u(begin) = u_begin.
struct Region {
  double begin = 0.0;
  double end = inf;
  double a = 0.0;
  double u_begin = 0.0;
};

// The projectile's u(z) and u'(z) inside one region.
class RegionProfile {
 public:
  RegionProfile(const PonceletModel& model, const Region& region)
      : f_(*model.f), two_g_(2.0 * model.gravity), two_over_m_(2.0 / model.mass), r_(region) {}

  // Forward from the region's start: accurate away from a root.
  double u(double z) const {
    const double delta = z - r_.begin;
    if (!(delta > 0.0)) return r_.u_begin;
    return forward(decay(r_.a, delta), f_.decayed_integral(r_.a, r_.begin, z));
  }
  // Backward from a root d (u(d) = 0): accurate near the root, where the forward form
  // subtracts nearly equal numbers.
  double u_from_root(double z, double d) const {
    const double delta = d - z;
    if (!(delta > 0.0)) return 0.0;
    return backward(decay(r_.a, delta), f_.decayed_integral(r_.a, z, d));
  }
  double du(double z, double u_value) const {
    return two_g_ - two_over_m_ * f_.force(z) - r_.a * u_value;
  }
  // A depth the stop cannot come before: with f at its supremum F everywhere, u_F <= u (they
  // start alike and u_F' - u' = 2 (f - F) / m - a (u_F - u)), and u_F has the closed-form root
  // begin + log1p(a u_begin / (2F/m - 2g)) / a. The region's start where F <= m g or F = inf.
  double stop_lower_bound() const {
    const double net = two_over_m_ * f_.limit_force() - two_g_;  // 2F/m - 2g
    if (!(net > 0.0) || !std::isfinite(net)) return r_.begin;
    const double x = r_.a * r_.u_begin / net;
    return r_.begin + (x > 0.0 ? std::log1p(x) / r_.a : r_.u_begin / net);
  }
  const Region& region() const { return r_; }
  std::string describe() const {
    return "h region from z = " + std::to_string(r_.begin) + " m, 2h/m = " + std::to_string(r_.a) +
           " 1/m, u = " + std::to_string(r_.u_begin) + " m^2/s^2 there";
  }
  double gravity() const { return 0.5 * two_g_; }

 private:
  // u from the decay pair and the form's decayed integral over Δ: forward, Δ = z − begin;
  // backward, Δ = d − z from a root d.
  double forward(const Decay& k, double integral) const {
    return k.factor * r_.u_begin + two_g_ * k.length - two_over_m_ * integral;
  }
  double backward(const Decay& k, double integral) const {
    return (two_over_m_ * integral - two_g_ * k.length) / k.factor;
  }

  const DepthResistance& f_;
  double two_g_, two_over_m_;
  Region r_;
};

// First root of u in (lo, hi] given u(lo) > 0 >= u(hi).
// Search: while u still rises (u' >= 0) step forward with growing steps; once it falls, take
// Newton steps from the left. The first point with u <= 0 closes the bracket.
// Polish: Newton safeguarded by bisection inside the bracket (rtsafe).
double find_stop_depth(const RegionProfile& p, double lo, double hi, long& iterations) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  double x = lo, ux = p.u(lo);
  // Start from the stop's lower bound when it is inside: Newton from the region's start spends
  // most of its steps crossing the e^{-az} decay a step of ~1/a at a time.
  if (const double bound = p.stop_lower_bound(); bound > lo && bound < hi) {
    ++iterations;
    const double ub = p.u(bound);
    if (ub > 0.0) {
      x = bound;
      ux = ub;
    } else if (ub < 0.0) {
      hi = bound;  // only by rounding: u >= u_F > 0 before the bound
    } else {
      return bound;
    }
  }
  // First forward step: a twentieth of the free-fall distance that doubles u (v^2 / 2g).
  double step = std::max((hi - lo) * 0x1p-30, std::min(0.25 * (hi - lo), 0.05 * ux / p.gravity()));
  // Bracketing phase: Newton from the left while it makes progress (it cannot overshoot where u
  // is convex, and an overshoot where u is concave just closes the bracket), doubling forward
  // steps while u still grows. Bounded: whatever is left is polished by rtsafe below.
  for (int it = 0; it < 64; ++it) {
    ++iterations;
    const double slope = p.du(x, ux);
    double next = slope < 0.0 ? x - ux / slope : x + step;
    if (slope >= 0.0) step *= 2.0;
    if (!(next < hi)) break;  // the bracket is [x, hi]
    if (!(next > x)) break;   // no progress at this resolution
    const double un = p.u(next);
    if (un == 0.0) return next;
    if (un < 0.0) {
      hi = next;
      break;
    }
    x = next;
    ux = un;
  }
  lo = x;
  // rtsafe on [lo, hi] with u(lo) > 0 >= u(hi), from the left end where u is already known.
  double z = lo, uz = ux;
  double dz_old = hi - lo, dz = dz_old;
  for (int it = 0; it < 200; ++it) {
    ++iterations;
    const double slope = p.du(z, uz);
    const bool newton_ok = slope < 0.0 && ((z - hi) * slope - uz) * ((z - lo) * slope - uz) < 0.0 &&
                           std::abs(2.0 * uz) < std::abs(dz_old * slope);
    dz_old = dz;
    if (newton_ok) {
      dz = uz / slope;
      z -= dz;
    } else {
      dz = 0.5 * (hi - lo);
      z = lo + dz;
    }
    if (std::abs(dz) <= 2.0 * eps * std::abs(z)) return z;
    uz = p.u(z);
    if (uz > 0.0)
      lo = z;
    else if (uz < 0.0)
      hi = z;
    else
      return z;
    if (hi - lo <= 2.0 * eps * std::abs(hi)) return 0.5 * (lo + hi);
  }
  return 0.5 * (lo + hi);
}

// The stopping-time integrand in σ on [0, 1] over [a, a + rest]: the smoothstep substitution
// z = a + rest σ²(3 − 2σ), which removes the 1/sqrt singularity at a stop.
struct TimeIntegrand {
  const RegionProfile& p;
  double a, rest, root;
  bool ends_at_root;

  double operator()(double sigma) const {
    const double z = a + rest * sigma * sigma * (3.0 - 2.0 * sigma);
    // Backward from the root near it, but only within a decay length of it: the backward form
    // grows as e^{a (d - z)} and cancels catastrophically further up.
    const bool near_root = ends_at_root && sigma > 0.5 && p.region().a * (root - z) < 1.0;
    const double u = near_root ? p.u_from_root(z, root) : p.u(z);
    if (!(u > 0.0)) return 0.0;
    return 6.0 * rest * sigma * (1.0 - sigma) / std::sqrt(u);
  }
};

// ∫_{z0}^{z1} dz / sqrt(u) inside one region; `root` is the depth where u vanishes at z1
// (or NaN when u(z1) > 0).
//
// A start from near rest (u(z0) = U small, u' = U' > 0) puts a near-singularity of 1/sqrt(u)
// a distance c = U/U' before z0, invisible to a rule on [z0, z1] when c << z1 - z0 (a
// 15-point rule then misses it and its error estimate with it). The integral is then graded:
// pieces [z0 + 4^k c, z0 + 4^(k+1) c], each of which sees the singularity at a distance
// comparable to its own length, up to a quarter of the interval; the rest takes the smoothstep
// substitution z = a + L σ²(3 - 2σ), which removes the 1/sqrt singularity at a stop.
double region_time(const RegionProfile& p, double z0, double z1, double root, double rel_tol,
                   long& evaluations) {
  const double length = z1 - z0;
  if (!(length > 0.0)) return 0.0;
  const bool ends_at_root = !std::isnan(root);
  auto check = [&](const QuadratureResult& q, double a, double b) {
    evaluations += q.evaluations;
    if (!q.converged || !std::isfinite(q.value))
      throw std::runtime_error(
          "depth-space solver: the stopping-time integral did not converge on z in [" +
          std::to_string(a) + ", " + std::to_string(b) + "] m (" + p.describe() + ")");
    return q.value;
  };
  double total = 0.0, a = z0;
  const double u0 = p.u(z0), slope0 = p.du(z0, u0);
  if (u0 > 0.0 && slope0 > 0.0 && u0 < slope0 * length / 64.0) {
    const double c = u0 / slope0;
    for (double edge = 4.0 * c; edge < 0.25 * length; edge *= 4.0) {
      const double b = z0 + edge;
      auto plain = [&](double z) { return 1.0 / std::sqrt(p.u(z)); };
      total += check(integrate_adaptive(plain, a, b, rel_tol, 0.0, 128), a, b);
      a = b;
    }
  }
  const TimeIntegrand integrand{p, a, z1 - a, root, ends_at_root};
  total += check(integrate_adaptive(integrand, 0.0, 1.0, rel_tol, 0.0, 128), a, z1);
  return total;
}

std::vector<Region> regions_of(const PonceletModel& model, double v0) {
  std::vector<Region> out;
  const auto& h = *model.h;
  for (int i = 0; i < h.region_count(); ++i) {
    const double begin = h.region_start(i);
    const double end = i + 1 < h.region_count() ? h.region_start(i + 1) : inf;
    if (!(end > begin)) continue;  // empty region, e.g. z_s = 0
    out.push_back({begin, end, 2.0 * h.coefficient(i) / model.mass, 0.0});
  }
  out.front().begin = 0.0;
  out.front().u_begin = v0 * v0;
  return out;
}

void require_valid(const PonceletModel& model, double v0, const SolveLimits& limits) {
  auto errors = model.validate();
  for (auto& e : limits.validate()) errors.push_back(std::move(e));
  if (!(std::isfinite(v0) && v0 >= 0.0)) errors.push_back("v0 must be finite and >= 0 (m/s)");
  if (!errors.empty()) throw std::invalid_argument(errors.front());
}

}  // namespace

double DepthSpaceSolver::squared_speed(const PonceletModel& model, double v0, double z) {
  auto regions = regions_of(model, v0);
  for (std::size_t i = 0; i < regions.size(); ++i) {
    RegionProfile p(model, regions[i]);
    if (z < regions[i].end || i + 1 == regions.size()) return p.u(z);
    regions[i + 1].u_begin = p.u(regions[i].end);
  }
  return 0.0;
}

ImpactResult DepthSpaceSolver::solve(const PonceletModel& model, double v0,
                                     const SolveLimits& limits) const {
  require_valid(model, v0, limits);
  ImpactResult result;
  auto regions = regions_of(model, v0);
  double time = 0.0;

  for (std::size_t i = 0; i < regions.size(); ++i) {
    const RegionProfile p(model, regions[i]);
    const Region& r = regions[i];
    const bool last_region = i + 1 == regions.size() || r.end >= limits.max_depth;
    const double end = std::min(r.end, limits.max_depth);

    // At rest at the region's start and pushed back up: stops there.
    if (r.u_begin <= 0.0 && p.du(r.begin, 0.0) <= 0.0) {
      result.depth = r.begin;
      result.time = time;
      result.end = ImpactEnd::stopped;
      return result;
    }

    const double u_end = p.u(end);
    ++result.evaluations;
    const bool stops_here = u_end <= 0.0;
    const double z_end = stops_here ? find_stop_depth(p, r.begin, end, result.steps) : end;
    const double dt = region_time(p, r.begin, z_end, stops_here ? z_end : std::nan(""),
                                  options_.time_rel_tol, result.evaluations);

    if (time + dt > limits.max_time) {
      // Still moving at t_max: find z with t(z) = t_max by Newton on t, dt/dz = 1/sqrt(u).
      const double target = limits.max_time - time;
      double lo = r.begin, hi = z_end, z = r.begin + (z_end - r.begin) * target / dt;
      for (int it = 0; it < 100; ++it) {
        const double tz =
            region_time(p, r.begin, z, std::nan(""), options_.time_rel_tol, result.evaluations);
        const double err = tz - target;
        (err > 0.0 ? hi : lo) = z;
        const double u = p.u(z);
        double next = u > 0.0 ? z - err * std::sqrt(u) : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        if (std::abs(next - z) <= 1e-15 * std::abs(z) + 1e-300) {
          z = next;
          break;
        }
        z = next;
      }
      result.depth = z;
      result.time = limits.max_time;
      result.final_speed = std::sqrt(std::max(0.0, p.u(z)));
      result.end = ImpactEnd::time_limit;
      return result;
    }
    time += dt;

    if (stops_here) {
      result.depth = z_end;
      result.time = time;
      result.end = ImpactEnd::stopped;
      return result;
    }
    if (last_region) {
      result.depth = end;
      result.time = time;
      result.final_speed = std::sqrt(u_end);
      result.end = ImpactEnd::depth_limit;
      return result;
    }
    result.switch_times.push_back(time);
    result.switch_speeds.push_back(std::sqrt(u_end));
    regions[i + 1].u_begin = u_end;
  }
  return result;  // not reached: the last region always returns
}

}  // namespace gi::models
