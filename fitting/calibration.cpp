#include "fitting/calibration.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "fitting/levenberg_marquardt.hpp"
#include "fitting/model_selection.hpp"
#include "fitting/short_number.hpp"
#include "models/cvode_integrator.hpp"
#include "models/depth_space_solver.hpp"
#include "models/form_registry.hpp"

namespace gi::fitting {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double failed = 1e30;  // objective of a model that cannot be evaluated

double residual_scale(double option, double data) {
  return option > 0.0 ? option : data;
}

// ---------------------------------------------------------------- trajectory route
class TrajectoryMisfit {
 public:
  TrajectoryMisfit(const std::vector<Trace>& traces, const ModelFamily& family, double rtol,
                   const FitOptions& options)
      : traces_(traces),
        family_(family),
        integrator_(models::CvodeOptions{.method = models::CvodeMethod::adams, .rel_tol = rtol}) {
    for (const auto& t : traces_) {
      scale_z_.push_back(1.0 / residual_scale(options.weight_z, std::max(t.max_depth(), 1e-12)));
      scale_v_.push_back(1.0 / residual_scale(options.weight_v, t.v0));
      count_ += t.size() * (t.has_speed() ? 2 : 1);
    }
  }
  std::size_t count() const { return count_; }

  // Weighted residuals (model − data) / scale, z then v per trace. False when the model is
  // invalid or the integration fails.
  bool residuals(const std::vector<double>& theta, std::vector<double>& out) {
    out.clear();
    for (std::size_t k = 0; k < traces_.size(); ++k) {
      const Trace& t = traces_[k];
      const auto model = family_.model(theta, t.mass, t.gravity);
      if (!model.validate().empty()) return false;
      const models::SolveLimits limits{.max_depth = 1e3 * std::max(t.max_depth(), 1e-6),
                                       .max_time = t.t.back()};
      try {
        integrator_.integrate(model, t.v0, limits, t.t, &samples_);
      } catch (const std::exception&) {
        return false;
      }
      if (samples_.depth.size() != t.size()) return false;
      for (std::size_t i = 0; i < t.size(); ++i)
        out.push_back((samples_.depth[i] - t.z[i]) * scale_z_[k]);
      if (t.has_speed())
        for (std::size_t i = 0; i < t.size(); ++i)
          out.push_back((samples_.speed[i] - t.v[i]) * scale_v_[k]);
    }
    if (!mask_.empty())
      for (std::size_t j = 0; j < out.size(); ++j) out[j] *= mask_[j];
    return true;
  }

  // Residuals left out (0) or kept (1), in the order of residuals(); empty: all kept.
  void set_mask(std::vector<double> mask) {
    std::size_t kept = 0;
    for (double m : mask) kept += m != 0.0;
    count_ = kept;
    mask_ = std::move(mask);
  }
  // Where each trace's z and v blocks start in the residual vector, and their length.
  std::vector<std::pair<std::size_t, std::size_t>> blocks() const {
    std::vector<std::pair<std::size_t, std::size_t>> out;
    std::size_t at = 0;
    for (const auto& t : traces_) {
      for (int c = 0; c < (t.has_speed() ? 2 : 1); ++c) {
        out.push_back({at, t.size()});
        at += t.size();
      }
    }
    return out;
  }

  double rss(const std::vector<double>& theta) {
    if (!residuals(theta, buffer_)) return failed;
    double s = 0.0;
    for (double r : buffer_) s += r * r;
    return s;
  }

 private:
  const std::vector<Trace>& traces_;
  const ModelFamily& family_;
  models::CvodeIntegrator integrator_;
  models::Trajectory samples_;
  std::vector<double> scale_z_, scale_v_, buffer_, mask_;
  std::size_t count_ = 0;
};

// Lag-1 autocorrelation Σ r_i r_{i+1} / Σ r_i² of residuals, over those the mask keeps (an
// empty mask keeps all): near 0 for noise around the model, near 1 for a systematic misfit.
double lag1_autocorrelation(std::span<const double> r, std::span<const double> mask = {}) {
  auto kept = [&](std::size_t i) { return mask.empty() || mask[i] != 0.0; };
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (!kept(i)) continue;
    den += r[i] * r[i];
    if (i + 1 < r.size() && kept(i + 1)) num += r[i] * r[i + 1];
  }
  return den > 0.0 ? num / den : 0.0;
}

double median(std::vector<double> x) {
  if (x.empty()) return 0.0;
  const auto mid = x.begin() + std::ptrdiff_t(x.size() / 2);
  std::nth_element(x.begin(), mid, x.end());
  return *mid;
}

// Residuals more than `limit` robust standard deviations (1.4826 × the median absolute
// deviation, per block: one trace's z or v) from their block's median. Returns the mask
// (1 kept, 0 flagged) and the number flagged.
std::pair<std::vector<double>, std::size_t> flag_outliers(
    const std::vector<double>& r, const std::vector<std::pair<std::size_t, std::size_t>>& blocks,
    double limit) {
  std::vector<double> mask(r.size(), 1.0);
  std::size_t flagged = 0;
  for (auto [from, n] : blocks) {
    std::vector<double> block(r.begin() + std::ptrdiff_t(from),
                              r.begin() + std::ptrdiff_t(from + n));
    const double centre = median(block);
    for (double& x : block) x = std::abs(x - centre);
    const double sigma = 1.4826 * median(block);
    if (!(sigma > 0.0)) continue;
    for (std::size_t i = 0; i < n; ++i)
      if (std::abs(r[from + i] - centre) > limit * sigma) {
        mask[from + i] = 0.0;
        ++flagged;
      }
  }
  return {mask, flagged};
}

// ---------------------------------------------------------------- force route
struct ForcePoints {
  std::vector<double> z, v, F;
  double spacing = 0.0;  // typical z spacing of the averaged points, m
};

ForcePoints force_points(const std::vector<Trace>& traces, std::size_t per_trace) {
  ForcePoints out;
  double spacing = std::numeric_limits<double>::infinity();
  for (const auto& t : traces) {
    if (!t.has_force())
      throw std::invalid_argument(t.source + ": the force route needs the column F");
    const auto v = speed_or_derivative(t);
    Trace moving;
    // Up to the first rest only: the law holds while the projectile moves, and the bed carries
    // just the weight after it (noisy speeds at rest would otherwise leak through).
    const std::size_t rest = rest_index(t);
    for (std::size_t i = 0; i < rest; ++i) {
      if (!(v[i] > 1e-3 * t.v0)) continue;  // at rest the bed only carries the weight
      moving.t.push_back(t.t[i]);
      moving.z.push_back(t.z[i]);
      moving.v.push_back(v[i]);
      moving.F.push_back(t.F[i]);
    }
    const std::size_t window =
        std::max<std::size_t>(1, moving.size() / std::max<std::size_t>(per_trace, 1));
    const Trace averaged = block_average(moving, window);
    out.z.insert(out.z.end(), averaged.z.begin(), averaged.z.end());
    out.v.insert(out.v.end(), averaged.v.begin(), averaged.v.end());
    out.F.insert(out.F.end(), averaged.F.begin(), averaged.F.end());
    if (averaged.size() > 1) spacing = std::min(spacing, t.max_depth() / double(averaged.size()));
  }
  out.spacing = std::isfinite(spacing) ? spacing : 0.0;
  return out;
}

// h(z) with each region's indicator smoothed over `width` (3 point spacings; a ramp centred on the
// boundary): the regression's misfit is then continuous in z_s instead of a staircase over
// the sample depths, which the local search and the Jacobian need.
double smoothed_h(const models::VelocityDrag& h, double z, double width) {
  auto ramp = [&](double x) {
    return width > 0 ? std::clamp(x / width + 0.5, 0.0, 1.0) : (x >= 0 ? 1.0 : 0.0);
  };
  double value = 0.0;
  const int n = h.region_count();
  for (int i = 0; i < n; ++i) {
    const double enter = i == 0 ? 1.0 : ramp(z - h.region_start(i));
    const double leave = i + 1 < n ? ramp(z - h.region_start(i + 1)) : 0.0;
    value += h.coefficient(i) * (enter - leave);
  }
  return value;
}

class ForceRegression {
 public:
  ForceRegression(ForcePoints points, const ModelFamily& family, double mass, double gravity)
      : points_(std::move(points)), family_(family), mass_(mass), gravity_(gravity) {
    for (std::size_t i = 0; i < family.size(); ++i)
      (family.parameters()[i].amplitude ? amplitudes_ : shapes_).push_back(i);
    b_ = Eigen::Map<const Eigen::VectorXd>(points_.F.data(), Eigen::Index(points_.F.size()));
  }
  const std::vector<std::size_t>& shapes() const { return shapes_; }
  // Width of the regime-boundary ramp in point spacings: 3 while searching (a continuous
  // misfit), one spacing for the final polish (little bias from the points inside the ramp).
  void set_smoothing(double spacings) { smoothing_ = spacings; }
  std::size_t count() const { return points_.F.size(); }

  // The model force at the points for a full θ.
  Eigen::VectorXd predict(const std::vector<double>& theta) const {
    const auto model = family_.model(theta, mass_, gravity_);
    Eigen::VectorXd out(static_cast<Eigen::Index>(count()));
    for (std::size_t i = 0; i < count(); ++i) {
      const double z = points_.z[i], v = points_.v[i];
      out[Eigen::Index(i)] =
          model.f->force(z) +
          smoothed_h(*model.h, z, smoothing_ * points_.spacing) * v * std::abs(v);
    }
    return out;
  }

  // Given the shape parameters, solves the amplitudes by non-negative least squares (exact:
  // every subset of active columns, at most 2^3 here) and returns the full θ and its RSS.
  double profile(const std::vector<double>& shape_values, std::vector<double>& theta) const {
    theta.assign(family_.size(), 0.0);
    for (std::size_t k = 0; k < shapes_.size(); ++k) theta[shapes_[k]] = shape_values[k];
    const auto model = family_.model(theta, mass_, gravity_);
    if (!model.validate().empty()) return failed;
    const Eigen::Index n = Eigen::Index(count()), p = Eigen::Index(amplitudes_.size());
    Eigen::MatrixXd A(n, p);
    for (Eigen::Index j = 0; j < p; ++j) {
      std::vector<double> unit = theta;
      unit[amplitudes_[std::size_t(j)]] = 1.0;
      A.col(j) = predict(unit);
    }
    double best = std::numeric_limits<double>::infinity();
    Eigen::VectorXd best_x = Eigen::VectorXd::Zero(p);
    const unsigned subsets = 1u << unsigned(p);
    // The full set first: its unconstrained optimum is usually feasible, and then it is the
    // non-negative optimum too.
    for (unsigned mask = subsets; mask-- > 0;) {
      std::vector<Eigen::Index> cols;
      for (Eigen::Index j = 0; j < p; ++j)
        if (mask & (1u << unsigned(j))) cols.push_back(j);
      Eigen::VectorXd x = Eigen::VectorXd::Zero(p);
      bool feasible = true;
      if (!cols.empty()) {
        Eigen::MatrixXd S(n, Eigen::Index(cols.size()));
        for (std::size_t c = 0; c < cols.size(); ++c) S.col(Eigen::Index(c)) = A.col(cols[c]);
        const Eigen::VectorXd xs = S.colPivHouseholderQr().solve(b_);
        for (std::size_t c = 0; c < cols.size(); ++c) {
          feasible = feasible && xs[Eigen::Index(c)] >= 0.0;
          x[cols[c]] = xs[Eigen::Index(c)];
        }
      }
      if (!feasible) continue;
      const double rss = (A * x - b_).squaredNorm();
      if (rss < best) {
        best = rss;
        best_x = x;
      }
      if (mask == subsets - 1) break;
    }
    for (Eigen::Index j = 0; j < p; ++j) theta[amplitudes_[std::size_t(j)]] = best_x[j];
    return best;
  }

  Eigen::VectorXd residuals(const std::vector<double>& theta) const { return predict(theta) - b_; }

 private:
  ForcePoints points_;
  const ModelFamily& family_;
  double mass_, gravity_;
  std::vector<std::size_t> amplitudes_, shapes_;
  Eigen::VectorXd b_;
  double smoothing_ = 3.0;
};

// Best of a global stage then a local polish, both in the unit box.
SearchResult two_stage(const std::function<double(std::span<const double>)>& global_objective,
                       const std::function<double(std::span<const double>)>& local_objective,
                       std::vector<double> x0, const FitOptions& options, CandidateFit& fit,
                       const ResidualFunction* residuals = nullptr) {
  SearchResult start{x0, local_objective(x0), 1, "START"};
  fit.evaluations += 1;
  SearchResult global = minimise_in_unit_box(global_objective, x0, options.global);
  fit.evaluations += global.evaluations;
  fit.global_status = global.status;
  std::vector<double> from = global.x;
  if (options.global.algorithm != "none") {
    const double at_global = local_objective(global.x);
    fit.evaluations += 1;
    if (!(at_global < start.value)) from = x0;
  }
  SearchOptions local_options = options.local;
  if (local_options.algorithm == "LM" && !residuals) local_options.algorithm = "LN_BOBYQA";
  auto polish = [&](const std::vector<double>& x) {
    return local_options.algorithm == "LM"
               ? levenberg_marquardt(*residuals, x,
                                     {.max_evaluations = local_options.max_evaluations})
               : minimise_in_unit_box(local_objective, x, local_options);
  };
  SearchResult local = polish(from);
  fit.evaluations += local.evaluations;
  // A polish that stops on its budget has not converged: it goes on from where it stopped, up
  // to kPolishRounds budgets in all, and the candidate is marked unconverged if that is not
  // enough (model_selection.hpp).
  constexpr int kPolishRounds = 5;
  for (int round = 1; round < kPolishRounds && local.status == "MAXEVAL_REACHED"; ++round) {
    SearchResult more = polish(local.x);
    fit.evaluations += more.evaluations;
    local = std::move(more);
  }
  fit.local_status = local.status;
  // Compared on one objective: Levenberg–Marquardt reports its own normalisation of the RSS.
  const double at_local = local_objective(local.x);
  fit.evaluations += 1;
  return at_local <= start.value ? local : start;
}

// σ from the Jacobian of the residual vector at θ (central differences inside the bounds).
void estimate_uncertainties(
    const std::function<bool(const std::vector<double>&, Eigen::VectorXd&)>& residuals, double rss,
    std::size_t n, CandidateFit& fit) {
  const auto& specs = fit.family.parameters();
  const std::size_t p = specs.size();
  fit.parameters.clear();
  fit.covariance.clear();
  for (std::size_t i = 0; i < p; ++i) {
    ParameterEstimate e;
    e.spec = specs[i];
    e.value = fit.theta[i];
    const double width = specs[i].upper - specs[i].lower;
    e.at_bound = fit.theta[i] <= specs[i].lower + 1e-9 * width ||
                 fit.theta[i] >= specs[i].upper - 1e-9 * width;
    fit.parameters.push_back(e);
  }
  if (p == 0) return;
  Eigen::VectorXd base;
  if (!residuals(fit.theta, base)) return;
  Eigen::MatrixXd J(base.size(), Eigen::Index(p));
  for (std::size_t i = 0; i < p; ++i) {
    const double width = specs[i].upper - specs[i].lower;
    const double step = 1e-6 * std::max(std::abs(fit.theta[i]), 1e-3 * width);
    std::vector<double> up = fit.theta, down = fit.theta;
    up[i] = std::min(specs[i].upper, fit.theta[i] + step);
    down[i] =
        std::max(specs[i].lower + (specs[i].positive ? 1e-12 * width : 0.0), fit.theta[i] - step);
    Eigen::VectorXd ru, rd;
    if (!residuals(up, ru) || !residuals(down, rd) || !(up[i] > down[i])) {
      J.col(Eigen::Index(i)).setZero();
      continue;
    }
    J.col(Eigen::Index(i)) = (ru - rd) / (up[i] - down[i]);
  }
  // Effect of sweeping each parameter across its whole search range, relative to the largest:
  // a parameter that moves the residuals a million times less than another is not resolved by
  // these data whatever the noise (e.g. z_s when h1 = h2).
  double largest = 0.0;
  std::vector<double> reach(p);
  for (std::size_t i = 0; i < p; ++i) {
    reach[i] = J.col(Eigen::Index(i)).norm() * (specs[i].upper - specs[i].lower);
    largest = std::max(largest, reach[i]);
  }
  const double dof = n > p ? double(n - p) : 1.0;
  double s2 = std::max(rss, 0.0) / dof;
  // Correlated residuals (a model that misses structure, not white noise) carry fewer
  // independent samples than their count: with lag-1 autocorrelation ρ the variance grows by
  // (1 + ρ) / (1 - ρ) (the AR(1) effective sample size).
  {
    const double rho = std::clamp(
        lag1_autocorrelation(std::span<const double>(base.data(), std::size_t(base.size()))), 0.0,
        0.999);
    const double inflation = (1.0 + rho) / (1.0 - rho);
    fit.sigma_inflation = std::sqrt(inflation);
    if (fit.sigma_inflation > 3.0)
      fit.warnings.push_back(
          "the residuals are strongly correlated (lag-1 autocorrelation " + short_number(rho) +
          "): the model misses systematic structure, and the uncertainties are widened by " +
          short_number(fit.sigma_inflation, 2) + "x for it");
    s2 *= inflation;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinV);
  const auto& sv = svd.singularValues();
  const auto& V = svd.matrixV();
  const double tol = 1e-10 * (sv.size() ? sv[0] : 0.0);
  auto resolved = [&](Eigen::Index k) { return sv[k] > tol && sv[k] > 0.0; };
  // The covariance s² V diag(1 / σ_k²) Vᵀ over the resolved directions; its diagonal gives the σ.
  std::vector<double> covariance(p * p, 0.0);
  for (std::size_t i = 0; i < p; ++i)
    for (std::size_t j = 0; j < p; ++j) {
      double c = 0.0;
      for (Eigen::Index k = 0; k < sv.size(); ++k)
        if (resolved(k)) c += V(Eigen::Index(i), k) * V(Eigen::Index(j), k) / (sv[k] * sv[k]);
      covariance[i * p + j] = s2 * c;
    }
  bool complete = true;  // every parameter has a finite variance
  for (std::size_t i = 0; i < p; ++i) {
    bool null = reach[i] < 1e-6 * largest;
    for (Eigen::Index k = 0; k < sv.size(); ++k)
      if (!resolved(k) && std::abs(V(Eigen::Index(i), k)) > 1e-3) null = true;
    auto& e = fit.parameters[i];
    e.sigma = null ? std::numeric_limits<double>::infinity() : std::sqrt(covariance[i * p + i]);
    complete = complete && !null;
    // A parameter the data cannot pin down: in a null direction of J, or known no better than
    // its own size (and not simply zero because the optimum sits on its lower bound).
    if (null ||
        (e.sigma > std::abs(e.value) && !(e.at_bound && e.value == e.spec.lower && s2 == 0))) {
      e.identifiable = false;
      fit.warnings.push_back(e.spec.name + " is not identifiable from the trace(s): " +
                             (null ? std::string("the misfit does not change with it")
                                   : "its uncertainty exceeds its value"));
    }
  }
  // Kept only when every parameter is identifiable: a null direction makes the matrix
  // meaningless, and a parameter known no better than its own size makes its propagation a
  // false precision.
  for (const auto& e : fit.parameters) complete = complete && e.identifiable;
  if (complete) fit.covariance = std::move(covariance);
}

void fill_misfits(const std::vector<Trace>& traces, const FitOptions& options, CandidateFit& fit) {
  models::CvodeIntegrator integrator(models::CvodeOptions{.rel_tol = options.rtol});
  const models::DepthSpaceSolver exact;
  fit.per_trace.clear();
  for (const auto& t : traces) {
    TraceMisfit m;
    m.trace_depth = t.max_depth();
    if (rest_index(t) == t.size()) {
      const double v_end = speed_or_derivative(t).back();
      if (v_end > 0.05 * t.v0)
        fit.warnings.push_back(
            t.source + ": the trace ends before the projectile stops (v = " + short_number(v_end) +
            " m/s, " + short_number(100.0 * v_end / t.v0, 2) +
            " % of v0, at t = " + short_number(t.t.back()) +
            " s): the final depth and the depth-dependent terms are extrapolated");
    }
    const auto model = fit.model(t);
    models::Trajectory s;
    const models::SolveLimits limits{.max_depth = 1e3 * std::max(t.max_depth(), 1e-6),
                                     .max_time = t.t.back()};
    integrator.integrate(model, t.v0, limits, t.t, &s);
    auto rms = [&](const std::vector<double>& a, const std::vector<double>& b) {
      if (b.empty() || a.size() != b.size()) return std::numeric_limits<double>::quiet_NaN();
      double sum = 0.0;
      for (std::size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
      return std::sqrt(sum / double(a.size()));
    };
    m.rms_z = rms(s.depth, t.z);
    m.rms_v = rms(s.speed, t.v);
    m.rms_F = rms(s.force, t.F);
    const models::SolveLimits far{.max_depth = 100.0 * std::max(t.max_depth(), 1e-3),
                                  .max_time = 100.0 * std::max(t.t.back(), 1e-3)};
    models::ImpactResult r;
    try {
      r = exact.solve(model, t.v0, far);
    } catch (const std::runtime_error& e) {  // the exact path gave up: integrate in time instead
      fit.warnings.push_back(t.source + ": " + e.what() + "; depth and t_stop from CVODE");
      r = integrator.integrate(model, t.v0, far);
    }
    m.model_depth = r.depth;
    m.model_time = r.time;
    m.model_stopped = r.stopped();
    if (!r.switch_times.empty()) {
      m.switch_time = r.switch_times.front();
      m.switch_speed = r.switch_speeds.front();
    }
    if (!m.model_stopped)
      fit.warnings.push_back(t.source + ": the fitted model does not stop (it ends at " +
                             std::string(models::to_string(r.end)) + ")");
    fit.per_trace.push_back(m);
  }
}

double rms_force(const std::vector<Trace>& traces) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto& t : traces)
    for (double f : t.F) sum += f * f, ++n;
  return n ? std::sqrt(sum / double(n)) : 0.0;
}

void information_criteria(CandidateFit& fit) {
  const double n = double(fit.residuals), p = double(fit.family.size());
  const double mean = std::max(
      {fit.rss / n, fit.misfit_floor * fit.misfit_floor, std::numeric_limits<double>::min()});
  fit.aic = n * std::log(mean) + 2.0 * p;
  fit.bic = n * std::log(mean) + p * std::log(n);
}

CandidateFit force_fit(const std::vector<Trace>& traces, ModelFamily family,
                       const FitOptions& options) {
  CandidateFit fit(std::move(family));
  fit.route = Route::force;
  ForceRegression regression(force_points(traces, options.force_points), fit.family,
                             traces.front().mass, traces.front().gravity);
  const auto& shapes = regression.shapes();
  const auto& specs = fit.family.parameters();
  auto shape_values = [&](std::span<const double> unit) {
    std::vector<double> values(shapes.size());
    for (std::size_t k = 0; k < shapes.size(); ++k) {
      const auto& s = specs[shapes[k]];
      values[k] = s.lower + std::clamp(unit[k], 0.0, 1.0) * (s.upper - s.lower);
    }
    return values;
  };
  std::vector<double> theta;
  auto objective = [&](std::span<const double> unit) {
    return regression.profile(shape_values(unit), theta);
  };
  // Shape parameters start mid-range in depth (z_s, lambda ~ the trace's depth).
  std::vector<double> x0(shapes.size(), 0.25);
  // Profile evaluations are a small least-squares solve (tens of µs), so the shape search
  // affords ten times the trajectory route's global budget.
  FitOptions shape_options = options;
  shape_options.global.max_evaluations = 10 * options.global.max_evaluations;
  const SearchResult best =
      shapes.empty() ? SearchResult{{}, objective(std::span<const double>{}), 1, "LINEAR"}
                     : two_stage(objective, objective, x0, shape_options, fit);
  if (shapes.empty()) fit.evaluations += 1;
  std::vector<double> x = best.x;
  if (!shapes.empty()) {
    regression.set_smoothing(1.0);
    SearchOptions polish = options.local;
    if (polish.algorithm == "LM" || polish.algorithm == "none") polish.algorithm = "LN_BOBYQA";
    const auto sharp = minimise_in_unit_box(objective, x, polish);
    fit.evaluations += sharp.evaluations;
    x = sharp.x;
    regression.set_smoothing(3.0);  // the Jacobian needs the continuous misfit
  }
  fit.rss = regression.profile(shape_values(x), fit.theta);
  fit.residuals = regression.count();
  estimate_uncertainties(
      [&](const std::vector<double>& th, Eigen::VectorXd& r) {
        r = regression.residuals(th);
        return true;
      },
      fit.rss, fit.residuals, fit);
  return fit;
}

// A switch depth makes the misfit multimodal. The search can settle on a switch at or below the
// shallowest impact's stop, where the second drag acts on the deeper traces' last millimetres
// only and the fit is no better than a constant h (measured: the paper's D10 traces at 1, 3 and
// 5 m/s gave z_s = 54 mm, h2 = 0, against z_s = 5.4 mm with two traces). Then the polish starts
// again from switches at fixed fractions of that stop, both drags equal to h1 there (the
// constant-h solution, a neutral start), and the best optimum is kept. A switch well inside
// every trace costs nothing more.
SearchResult restart_degenerate_switch(const std::vector<Trace>& traces, CandidateFit& fit,
                                       const ResidualFunction& residuals, SearchResult best,
                                       const FitOptions& options) {
  const auto& specs = fit.family.parameters();
  auto index = [&](const std::string& name) {
    for (std::size_t i = 0; i < specs.size(); ++i)
      if (specs[i].name == name) return i;
    return specs.size();
  };
  const std::size_t zs = index("h.z_s"), h1 = index("h.h1"), h2 = index("h.h2");
  if (zs == specs.size() || h1 == specs.size() || h2 == specs.size()) return best;
  double shallowest = std::numeric_limits<double>::infinity();
  for (const auto& t : traces) shallowest = std::min(shallowest, t.max_depth());
  if (!(shallowest > 0.0)) return best;
  const std::vector<double> theta = fit.family.from_unit(best.x);
  if (theta[zs] < 0.9 * shallowest) return best;
  auto misfit = [&](std::span<const double> u) {  // Σ r², the same for every start
    std::vector<double> r;
    if (!residuals(u, r)) return std::numeric_limits<double>::infinity();
    double sum = 0.0;
    for (double x : r) sum += x * x;
    return sum;
  };
  double best_misfit = misfit(best.x);
  for (double fraction : {0.05, 0.15, 0.35, 0.7}) {
    std::vector<double> start = theta;
    start[zs] = std::clamp(fraction * shallowest, specs[zs].lower, specs[zs].upper);
    start[h2] = std::clamp(start[h1], specs[h2].lower, specs[h2].upper);
    const SearchResult again =
        options.local.algorithm == "LM"
            ? levenberg_marquardt(residuals, fit.family.to_unit(start),
                                  {.max_evaluations = options.local.max_evaluations})
            : minimise_in_unit_box(misfit, fit.family.to_unit(start), options.local);
    const double m = misfit(again.x);
    fit.evaluations += again.evaluations + 1;
    if (m < best_misfit) best = again, best_misfit = m;
  }
  return best;
}

CandidateFit trajectory_fit(const std::vector<Trace>& traces, ModelFamily family,
                            const FitOptions& options) {
  CandidateFit fit(std::move(family));
  fit.route = Route::trajectory;
  std::vector<double> x0(fit.family.size(), 0.05);
  const bool have_force =
      std::all_of(traces.begin(), traces.end(), [](const Trace& t) { return t.has_force(); });
  if (!options.start.empty()) {
    if (options.start.size() != fit.family.size())
      throw std::invalid_argument("FitOptions::start: " + std::to_string(options.start.size()) +
                                  " values for the " + std::to_string(fit.family.size()) +
                                  " parameters of " + fit.family.label());
    std::vector<double> theta = options.start;
    const auto& specs = fit.family.parameters();
    for (std::size_t i = 0; i < theta.size(); ++i)
      theta[i] = std::clamp(theta[i], specs[i].lower, specs[i].upper);
    x0 = fit.family.to_unit(theta);
  } else if (options.start_from_force) {
    // Without a measured F, the force the trajectory implies, m (g - dv/dt) by central
    // differences, is good enough for a starting point (the polish fits z and v themselves),
    // once each trace is averaged into ~60 blocks: differentiated twice, 0.2 mm of noise on
    // z(t) sampled every 0.2 ms is 10^4 m/s² of noise on the acceleration, and 2 of 16 such
    // fits started there ended in a local minimum (tests/tools/uncertainty_test.cpp).
    std::vector<Trace> with_force = traces;
    if (!have_force)
      for (auto& t : with_force) {
        t = block_average(t, std::max<std::size_t>(1, t.size() / 60));
        t.v = speed_or_derivative(t);
        const auto acceleration = time_derivative(t, t.v);
        t.F.resize(t.size());
        for (std::size_t i = 0; i < t.size(); ++i) t.F[i] = t.mass * (t.gravity - acceleration[i]);
      }
    FitOptions quick = options;
    quick.local.max_evaluations = 400;
    const CandidateFit start = force_fit(with_force, fit.family, quick);
    fit.evaluations += start.evaluations;
    x0 = fit.family.to_unit(start.theta);
  }
  std::vector<Trace> coarse;
  for (const auto& t : traces) coarse.push_back(subsample_motion(t, options.search_samples));
  TrajectoryMisfit search(coarse, fit.family, options.search_rtol, options);
  TrajectoryMisfit full(traces, fit.family, options.rtol, options);
  const double n_coarse = double(search.count()), n_full = double(full.count());
  auto global_objective = [&](std::span<const double> u) {
    return search.rss(fit.family.from_unit(u)) / n_coarse;
  };
  auto local_objective = [&](std::span<const double> u) {
    return full.rss(fit.family.from_unit(u)) / n_full;
  };
  const ResidualFunction residuals = [&](std::span<const double> u, std::vector<double>& out) {
    if (!full.residuals(fit.family.from_unit(u), out)) return false;
    const double scale = 1.0 / std::sqrt(n_full);
    for (double& r : out) r *= scale;
    return true;
  };
  SearchResult best = two_stage(global_objective, local_objective, x0, options, fit, &residuals);
  best = restart_degenerate_switch(traces, fit, residuals, best, options);
  // Outliers (a tracking glitch, a frozen stretch): residuals beyond 8 robust sigmas. Reported
  // always; when they are few (at most 5 %, so not the model's own systematic misfit), left out
  // of a second polish from the first optimum.
  {
    std::vector<double> r;
    if (full.residuals(fit.family.from_unit(best.x), r)) {
      auto [mask, flagged] = flag_outliers(r, full.blocks(), 8.0);
      if (flagged > 0) {
        const double share = double(flagged) / double(r.size());
        // Lag-1 autocorrelation of the residuals that are not flagged: near 0 when the rest is
        // noise around the model, near 1 when the model itself misses structure (a DEM trace's
        // impact transient); then the flagged samples are that structure, not bad data.
        const double rho = lag1_autocorrelation(r, mask);
        const bool drop = share <= 0.05 && rho < 0.8;
        fit.warnings.push_back(
            std::to_string(flagged) + " samples (" + short_number(100.0 * share, 2) +
            " %) lie more than 8 robust sigmas off the fit (outliers?)" +
            (drop ? std::string(": they were left out of the final polish")
             : share > 0.05
                 ? std::string(": too many to leave out, so the model may simply not fit; "
                               "check the trace")
                 : ": kept, since the other residuals are correlated (" + short_number(rho, 2) +
                       ") and the model's own misfit may be at fault"));
        if (drop) {
          full.set_mask(std::move(mask));
          const double n_kept = double(full.count());
          const ResidualFunction kept = [&](std::span<const double> u, std::vector<double>& out) {
            if (!full.residuals(fit.family.from_unit(u), out)) return false;
            const double scale = 1.0 / std::sqrt(n_kept);
            for (double& x : out) x *= scale;
            return true;
          };
          SearchOptions polish = options.local;
          const auto again =
              polish.algorithm == "LM"
                  ? levenberg_marquardt(kept, best.x, {.max_evaluations = polish.max_evaluations})
                  : minimise_in_unit_box(
                        [&](std::span<const double> u) {
                          return full.rss(fit.family.from_unit(u)) / n_kept;
                        },
                        best.x, polish);
          fit.evaluations += again.evaluations;
          best = again;
        }
      }
    }
  }
  fit.theta = fit.family.from_unit(best.x);
  fit.rss = full.rss(fit.theta);
  fit.residuals = full.count();
  std::vector<double> buffer;
  estimate_uncertainties(
      [&](const std::vector<double>& th, Eigen::VectorXd& r) {
        if (!full.residuals(th, buffer)) return false;
        r = Eigen::Map<const Eigen::VectorXd>(buffer.data(), Eigen::Index(buffer.size()));
        return true;
      },
      fit.rss, fit.residuals, fit);
  return fit;
}

}  // namespace

std::span<const std::string> local_search_algorithms() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out{"LM"};
    for (const auto& n : local_algorithms()) out.push_back(n);
    return out;
  }();
  return names;
}

const char* to_string(Route route) {
  return route == Route::force ? "force" : "trajectory";
}

std::vector<std::string> FitOptions::validate() const {
  std::vector<std::string> errors;
  auto known = [](std::span<const std::string> names, const std::string& name) {
    return std::find(names.begin(), names.end(), name) != names.end();
  };
  auto list = [](std::span<const std::string> names) {
    std::string s;
    for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
    return s;
  };
  // Named as the tools' options are (poncelet_fit --global-evals ...). Every budget is bounded,
  // so that a fit always ends.
  auto number = [](double x) { return (std::ostringstream() << x).str(); };
  if (!known(global_algorithms(), global.algorithm))
    errors.push_back("global = " + global.algorithm + ": expected one of " +
                     list(global_algorithms()));
  if (!known(local_search_algorithms(), local.algorithm))
    errors.push_back("local = " + local.algorithm + ": expected one of " +
                     list(local_search_algorithms()));
  if (!(global.max_evaluations >= 1 && global.max_evaluations <= 10000000))
    errors.push_back("global-evals = " + number(global.max_evaluations) + ": must be in [1, 1e7]");
  if (!(local.max_evaluations >= 1 && local.max_evaluations <= 10000000))
    errors.push_back("local-evals = " + number(local.max_evaluations) + ": must be in [1, 1e7]");
  if (!(rtol >= 1e-14 && rtol <= 0.1))
    errors.push_back("rtol = " + number(rtol) + ": must be in [1e-14, 0.1]");
  if (!(search_rtol >= 1e-14 && search_rtol <= 0.1))
    errors.push_back("search-rtol = " + number(search_rtol) + ": must be in [1e-14, 0.1]");
  if (!(search_samples >= 2 && search_samples <= 1000000))
    errors.push_back("search-samples = " + number(double(search_samples)) +
                     ": must be in [2, 1e6]");
  if (!(force_points >= 2 && force_points <= 1000000))
    errors.push_back("force-points = " + number(double(force_points)) + ": must be in [2, 1e6]");
  if (!(weight_z == 0.0 || (weight_z >= 1e-9 && weight_z <= 1e3)))
    errors.push_back("weight-z = " + number(weight_z) +
                     ": must be 0 (the trace's depth) or a length in [1e-9, 1e3] m");
  if (!(weight_v == 0.0 || (weight_v >= 1e-9 && weight_v <= 1e4)))
    errors.push_back("weight-v = " + number(weight_v) +
                     ": must be 0 (the trace's v0) or a speed in [1e-9, 1e4] m/s");
  return errors;
}

double CandidateFit::value(const std::string& name) const {
  const auto& specs = family.parameters();
  for (std::size_t i = 0; i < specs.size(); ++i)
    if (specs[i].name == name) return theta[i];
  return std::numeric_limits<double>::quiet_NaN();
}

CandidateFit fit_family(const std::vector<Trace>& traces, ModelFamily family,
                        const FitOptions& options) {
  if (traces.empty()) throw std::invalid_argument("no traces to fit");
  const auto start = Clock::now();
  family.set_bounds_from(traces);
  CandidateFit fit = options.route == Route::force
                         ? force_fit(traces, std::move(family), options)
                         : trajectory_fit(traces, std::move(family), options);
  fit.misfit_floor = options.route == Route::force ? 1e-8 * rms_force(traces) : 10.0 * options.rtol;
  information_criteria(fit);
  fill_misfits(traces, options, fit);
  fit.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return fit;
}

std::vector<CandidateFit> fit_all(const std::vector<Trace>& traces, const FitOptions& options,
                                  std::vector<std::string> h_forms,
                                  std::vector<std::string> f_forms, const FitProgress& progress) {
  if (h_forms.empty())
    for (auto n : models::velocity_drag_forms()) h_forms.emplace_back(n);
  if (f_forms.empty())
    for (auto n : models::depth_resistance_forms()) f_forms.emplace_back(n);
  std::vector<CandidateFit> fits;
  const std::size_t total = h_forms.size() * f_forms.size();
  for (const auto& h : h_forms)
    for (const auto& f : f_forms) {
      ModelFamily family(h, f);
      if (progress) progress(fits.size() + 1, total, family.label());
      fits.push_back(fit_family(traces, std::move(family), options));
    }
  rank_candidates(fits);
  if (!std::isfinite(fits.front().bic))
    throw std::runtime_error("no candidate has a finite misfit on these traces");
  return fits;
}

}  // namespace gi::fitting
