#include "models/cvode_integrator.hpp"

#include "models/cvode_vector2.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace gi::models {

namespace {

void check(int flag, const char* call, const std::string& detail = {}) {
  if (flag < 0)
    throw std::runtime_error(std::string(call) + " failed (flag " + std::to_string(flag) + ")" +
                             (detail.empty() ? "" : ": " + detail));
}

template <class T>
T* check_ptr(T* p, const char* call) {
  if (!p) throw std::runtime_error(std::string(call) + " returned NULL");
  return p;
}

// What the C callbacks see. No exception may cross them: they store it and return -1.
struct CallbackData {
  const PonceletModel* model = nullptr;
  int region = 0;
  double next_boundary = 0.0;  // start of region + 1, or +inf
  double max_depth = 0.0;
  std::exception_ptr error;
  std::string last_message;
};

int rhs(sunrealtype, N_Vector y, N_Vector ydot, void* user) {
  auto* d = static_cast<CallbackData*>(user);
  try {
    const double* s = N_VGetArrayPointer(y);
    double* out = N_VGetArrayPointer(ydot);
    const double z = s[0], v = s[1];
    const PonceletModel& m = *d->model;
    out[0] = v;
    // h v² rather than h v|v|: the same while v >= 0, which is all the solution ever uses (the
    // v = 0 root ends it), but smooth across v = 0, so the step that brackets the stop sees no
    // kink in the second derivative (fewer failed error tests and steps there).
    out[1] = m.gravity - (m.f->force(z) + m.h->coefficient(d->region) * v * v) / m.mass;
    return std::isfinite(out[1]) ? 0 : 1;  // recoverable: CVODE retries a smaller step
  } catch (...) {
    d->error = std::current_exception();
    return -1;
  }
}

int jacobian(sunrealtype, N_Vector y, N_Vector, SUNMatrix J, void* user, N_Vector, N_Vector,
             N_Vector) {
  auto* d = static_cast<CallbackData*>(user);
  try {
    const double* s = N_VGetArrayPointer(y);
    const auto& m = *d->model;
    SM_ELEMENT_D(J, 0, 0) = 0.0;
    SM_ELEMENT_D(J, 0, 1) = 1.0;
    SM_ELEMENT_D(J, 1, 0) = -m.f->force_slope(s[0]) / m.mass;
    SM_ELEMENT_D(J, 1, 1) = -2.0 * m.h->coefficient(d->region) * s[1] / m.mass;  // of h v²
    return 0;
  } catch (...) {
    d->error = std::current_exception();
    return -1;
  }
}

int roots(sunrealtype, N_Vector y, sunrealtype* g, void* user) {
  auto* d = static_cast<CallbackData*>(user);
  const double* s = N_VGetArrayPointer(y);
  g[0] = s[1];                                                          // v = 0: at rest
  g[1] = std::isinf(d->next_boundary) ? 1.0 : s[0] - d->next_boundary;  // regime switch
  g[2] = s[0] - d->max_depth;                                           // z_max
  return 0;
}

void error_handler(int, const char*, const char*, char* msg, void* user) {
  static_cast<CallbackData*>(user)->last_message = msg ? msg : "";
}

}  // namespace

std::vector<std::string> CvodeOptions::validate() const {
  std::vector<std::string> errors;
  if (!(rel_tol >= 1e-15 && rel_tol <= 0.1))
    errors.push_back("rtol = " + (std::ostringstream() << rel_tol).str() +
                     ": must be in [1e-15, 0.1]");
  if (!(depth_abs_tol >= 0.0) || !(speed_abs_tol >= 0.0))
    errors.push_back("atol: must be >= 0 (0 selects the default)");
  if (max_steps < 1) errors.push_back("max_steps: must be >= 1");
  return errors;
}

struct CvodeIntegrator::Impl {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  N_Vector abs_tol = nullptr;
  N_Vector dky = nullptr;  // interpolated state at a sample time
  SUNMatrix matrix = nullptr;
  SUNLinearSolver linear_solver = nullptr;
  SUNNonlinearSolver nonlinear_solver = nullptr;
  void* mem = nullptr;
  CallbackData data;

  explicit Impl(const CvodeOptions& o) {
    try {
      check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
      // Two-element vectors with straight-line operations (cvode_vector2.hpp): at N = 2
      // CVODE's time is vector-kernel overhead, not arithmetic. CVODE clones y for its own.
      y = check_ptr(detail::new_vector2(ctx), "new_vector2");
      abs_tol = check_ptr(detail::new_vector2(ctx), "new_vector2");
      dky = check_ptr(detail::new_vector2(ctx), "new_vector2");
      N_VConst(0.0, y);
      const int lmm = o.method == CvodeMethod::adams ? CV_ADAMS : CV_BDF;
      mem = check_ptr(CVodeCreate(lmm, ctx), "CVodeCreate");
      check(CVodeSetErrHandlerFn(mem, error_handler, &data), "CVodeSetErrHandlerFn");
      check(CVodeInit(mem, rhs, 0.0, y), "CVodeInit");
      check(CVodeSetUserData(mem, &data), "CVodeSetUserData");
      double* tol = N_VGetArrayPointer(abs_tol);
      tol[0] = o.depth_abs_tol > 0.0 ? o.depth_abs_tol : o.rel_tol * 1e-3;
      tol[1] = o.speed_abs_tol > 0.0 ? o.speed_abs_tol : o.rel_tol * 1e-3;
      check(CVodeSVtolerances(mem, o.rel_tol, abs_tol), "CVodeSVtolerances");
      if (o.method == CvodeMethod::bdf) {
        matrix = check_ptr(SUNDenseMatrix(2, 2, ctx), "SUNDenseMatrix");
        linear_solver = check_ptr(SUNLinSol_Dense(y, matrix, ctx), "SUNLinSol_Dense");
        check(CVodeSetLinearSolver(mem, linear_solver, matrix), "CVodeSetLinearSolver");
        check(CVodeSetJacFn(mem, jacobian), "CVodeSetJacFn");
      } else {
        nonlinear_solver = check_ptr(SUNNonlinSol_FixedPoint(y, 0, ctx), "SUNNonlinSol_FixedPoint");
        check(CVodeSetNonlinearSolver(mem, nonlinear_solver), "CVodeSetNonlinearSolver");
        // CVODE keeps h unchanged while the ratio it proposes is below 1.5 (so that a matrix
        // need not be refactored); Adams with fixed-point iteration has no matrix, and taking
        // every growth above 5 % cuts the steps by 15 % at rtol 1e-8 (75 -> 64 on the bench's
        // model) and the depth error from 4.5e-8 to 2e-9 (docs/benchmarks.md).
        check(CVodeSetEtaFixedStepBounds(mem, 0.0, 1.05), "CVodeSetEtaFixedStepBounds");
      }
      check(CVodeRootInit(mem, 3, roots), "CVodeRootInit");
      const int directions[3] = {-1, +1, +1};
      check(CVodeSetRootDirection(mem, const_cast<int*>(directions)), "CVodeSetRootDirection");
      check(CVodeSetNoInactiveRootWarn(mem), "CVodeSetNoInactiveRootWarn");
      check(CVodeSetMaxNumSteps(mem, o.max_steps), "CVodeSetMaxNumSteps");
    } catch (...) {
      release();
      throw;
    }
  }
  ~Impl() { release(); }
  void release() {
    if (mem) CVodeFree(&mem);
    if (linear_solver) SUNLinSolFree(linear_solver);
    if (matrix) SUNMatDestroy(matrix);
    if (nonlinear_solver) SUNNonlinSolFree(nonlinear_solver);
    if (abs_tol) N_VDestroy(abs_tol);
    if (dky) N_VDestroy(dky);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
    mem = nullptr;
    linear_solver = nullptr;
    matrix = nullptr;
    nonlinear_solver = nullptr;
    abs_tol = y = nullptr;
  }
  void throw_if_failed(int flag, const char* call, double t) {
    if (data.error) std::rethrow_exception(std::exchange(data.error, nullptr));
    if (flag < 0)
      throw std::runtime_error(std::string(call) + " failed at t = " + std::to_string(t) +
                               " s (flag " + std::to_string(flag) + "): " + data.last_message);
  }
};

CvodeIntegrator::CvodeIntegrator(CvodeOptions options) : options_(options) {
  const auto errors = options_.validate();
  if (!errors.empty()) throw std::invalid_argument(errors.front());
  impl_ = std::make_unique<Impl>(options_);
}
CvodeIntegrator::~CvodeIntegrator() = default;
CvodeIntegrator::CvodeIntegrator(CvodeIntegrator&&) noexcept = default;
CvodeIntegrator& CvodeIntegrator::operator=(CvodeIntegrator&&) noexcept = default;

ImpactResult CvodeIntegrator::integrate(const PonceletModel& model, double v0,
                                        const SolveLimits& limits, std::span<const double> times,
                                        Trajectory* samples) {
  {
    auto errors = model.validate();
    for (auto& e : limits.validate()) errors.push_back(std::move(e));
    if (!(std::isfinite(v0) && v0 >= 0.0)) errors.push_back("v0 must be finite and >= 0 (m/s)");
    for (std::size_t i = 0; i < times.size(); ++i)
      if (!(std::isfinite(times[i]) && times[i] >= 0.0) || (i && times[i] < times[i - 1])) {
        errors.push_back("sample times must be finite, >= 0 and non-decreasing");
        break;
      }
    if (!errors.empty()) throw std::invalid_argument(errors.front());
  }
  Impl& s = *impl_;
  CallbackData& d = s.data;
  const auto& h = *model.h;
  d.model = &model;
  d.region = h.region_at(0.0);
  d.max_depth = limits.max_depth;
  auto set_boundary = [&] {
    d.next_boundary = d.region + 1 < h.region_count() ? h.region_start(d.region + 1)
                                                      : std::numeric_limits<double>::infinity();
  };
  set_boundary();

  double* y = N_VGetArrayPointer(s.y);
  y[0] = 0.0;
  y[1] = v0;
  double t = 0.0;
  s.throw_if_failed(CVodeReInit(s.mem, 0.0, s.y), "CVodeReInit", 0.0);
  s.throw_if_failed(CVodeSetStopTime(s.mem, limits.max_time), "CVodeSetStopTime", 0.0);

  if (samples) {
    *samples = Trajectory{};
    samples->time.reserve(times.size());
    samples->depth.reserve(times.size());
    samples->speed.reserve(times.size());
    samples->force.reserve(times.size());
  }
  std::size_t next = 0;
  auto record = [&](double time, double z, double v, bool at_rest) {
    samples->time.push_back(time);
    samples->depth.push_back(z);
    samples->speed.push_back(v);
    samples->force.push_back(at_rest ? model.mass * model.gravity
                                     : model.drag_force(z, v, d.region));
  };
  // Samples come from CVODE's own interpolant of the last step, taken once per step as its
  // Taylor coefficients about t_n (CVodeGetDky for k = 0..q) and evaluated here by Horner, so
  // the integrator takes its own steps (CV_ONE_STEP) whatever the sampling: 5000 samples cost
  // 5000 short polynomial evaluations, not 5000 library calls.
  const double* yi = N_VGetArrayPointer(s.dky);
  std::array<double, 13> cz{}, cv{};  // Taylor coefficients of z and v, order <= 12 (Adams)
  auto record_due = [&] {
    if (!samples || next >= times.size() || times[next] > t) return;
    int order = 0;
    double tn = t;
    s.throw_if_failed(CVodeGetLastOrder(s.mem, &order), "CVodeGetLastOrder", t);
    s.throw_if_failed(CVodeGetCurrentTime(s.mem, &tn), "CVodeGetCurrentTime", t);
    order = std::clamp(order, 0, 12);
    double factorial = 1.0;
    for (int k = 0; k <= order; ++k) {
      if (k > 0) factorial *= k;
      s.throw_if_failed(CVodeGetDky(s.mem, tn, k, s.dky), "CVodeGetDky", tn);
      cz[std::size_t(k)] = yi[0] / factorial;
      cv[std::size_t(k)] = yi[1] / factorial;
    }
    while (next < times.size() && times[next] <= t) {
      const double dt = times[next] - tn;
      double z = cz[std::size_t(order)], v = cv[std::size_t(order)];
      for (int k = order - 1; k >= 0; --k) {
        z = z * dt + cz[std::size_t(k)];
        v = v * dt + cv[std::size_t(k)];
      }
      record(times[next], z, v, false);
      ++next;
    }
  };

  ImpactResult result;
  long steps_before_call = 0;
  // Samples at t = 0 from the initial state (the interpolant exists only after a step).
  if (samples)
    while (next < times.size() && times[next] <= 0.0) record(times[next++], 0.0, v0, false);
  // Without samples CVODE runs on its own to the next root or t_max (CV_NORMAL): one call per
  // regime, not one per step. With samples each step returns, to be sampled (record_due).
  const int task = samples && next < times.size() ? CV_ONE_STEP : CV_NORMAL;
  for (;;) {
    const int flag = CVode(s.mem, limits.max_time, s.y, &t, task);
    if (flag != CV_TOO_MUCH_WORK) s.throw_if_failed(flag, "CVode", t);
    long steps = 0;
    CVodeGetNumSteps(s.mem, &steps);
    result.steps = steps_before_call + steps;
    if (result.steps > options_.max_steps || flag == CV_TOO_MUCH_WORK)
      throw std::runtime_error(
          "CVode: more than " + std::to_string(options_.max_steps) +
          " steps before t = " + std::to_string(t) + " s" +
          (options_.method == CvodeMethod::adams
               ? " (the motion is stiff there, e.g. a long fall at terminal speed: use the BDF "
                 "method, or the exact depth-space path)"
               : " (raise max_steps, loosen the tolerance or lower t_max)"));
    record_due();
    if (flag == CV_ROOT_RETURN) {
      int found[3] = {0, 0, 0};
      CVodeGetRootInfo(s.mem, found);
      if (found[0]) {
        result.end = ImpactEnd::stopped;
        break;
      }
      if (found[2]) {
        result.end = ImpactEnd::depth_limit;
        break;
      }
      if (found[1]) {  // regime switch: restart with the next h, never step across it
        result.switch_times.push_back(t);
        result.switch_speeds.push_back(y[1]);
        ++d.region;
        set_boundary();
        long rhs = 0;
        CVodeGetNumRhsEvals(s.mem, &rhs);
        result.evaluations += rhs;
        steps_before_call = result.steps;
        s.throw_if_failed(CVodeReInit(s.mem, t, s.y), "CVodeReInit", t);
        s.throw_if_failed(CVodeSetStopTime(s.mem, limits.max_time), "CVodeSetStopTime", t);
      }
      continue;
    }
    if (flag == CV_TSTOP_RETURN || t >= limits.max_time) {
      result.end = ImpactEnd::time_limit;
      break;
    }
  }
  long rhs = 0;
  CVodeGetNumRhsEvals(s.mem, &rhs);
  result.evaluations += rhs;
  result.depth = y[0];
  result.time = t;
  result.final_speed = result.end == ImpactEnd::stopped ? 0.0 : y[1];
  if (samples && result.end == ImpactEnd::stopped) {
    while (next < times.size()) record(times[next++], result.depth, 0.0, true);
  }
  return result;
}

}  // namespace gi::models
