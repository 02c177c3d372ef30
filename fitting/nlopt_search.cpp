#include "fitting/nlopt_search.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <stdexcept>

namespace gi::fitting {

namespace {
const std::vector<std::string> global_names = {"none",       "GN_DIRECT_L", "GN_DIRECT_L_RAND",
                                               "GN_CRS2_LM", "GN_ISRES",    "GN_ESCH"};
const std::vector<std::string> local_names = {
    "none", "LN_BOBYQA", "LN_NELDERMEAD", "LN_SBPLX", "LN_COBYLA", "LN_NEWUOA_BOUND", "LN_PRAXIS"};

struct OptDeleter {
  void operator()(nlopt_opt o) const { nlopt_destroy(o); }
};
using Opt = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, OptDeleter>;

struct Context {
  const std::function<double(std::span<const double>)>* objective;
  std::exception_ptr error;
  int evaluations = 0;
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_x;
};

double trampoline(unsigned n, const double* x, double*, void* data) {
  auto* c = static_cast<Context*>(data);
  try {
    ++c->evaluations;
    double value = (*c->objective)(std::span<const double>(x, n));
    if (!std::isfinite(value)) value = std::numeric_limits<double>::max();
    if (value < c->best) {
      c->best = value;
      c->best_x.assign(x, x + n);
    }
    return value;
  } catch (...) {
    c->error = std::current_exception();
    return std::numeric_limits<double>::max();
  }
}

void check(nlopt_result r, const char* call) {
  if (r < 0)
    throw std::runtime_error(std::string("NLopt ") + call +
                             " failed: " + nlopt_result_to_string(r));
}
}  // namespace

std::span<const std::string> global_algorithms() {
  return global_names;
}
std::span<const std::string> local_algorithms() {
  return local_names;
}

SearchResult minimise_in_unit_box(const std::function<double(std::span<const double>)>& objective,
                                  std::vector<double> x0, const SearchOptions& options) {
  const unsigned n = static_cast<unsigned>(x0.size());
  for (double& x : x0) x = std::clamp(x, 0.0, 1.0);
  SearchResult result;
  if (options.algorithm == "none" || n == 0) {
    result.x = x0;
    result.value = objective(x0);
    result.evaluations = 1;
    result.status = "NONE";
    return result;
  }
  const bool known =
      std::find(global_names.begin(), global_names.end(), options.algorithm) !=
          global_names.end() ||
      std::find(local_names.begin(), local_names.end(), options.algorithm) != local_names.end();
  if (!known) throw std::invalid_argument("unknown NLopt algorithm " + options.algorithm);
  const nlopt_algorithm algorithm = nlopt_algorithm_from_string(options.algorithm.c_str());
  if (static_cast<int>(algorithm) < 0)
    throw std::invalid_argument("NLopt does not know the algorithm " + options.algorithm);

  Opt opt(nlopt_create(algorithm, n));
  if (!opt) throw std::runtime_error("NLopt nlopt_create failed for " + options.algorithm);
  const std::vector<double> lower(n, 0.0), upper(n, 1.0);
  check(nlopt_set_lower_bounds(opt.get(), lower.data()), "set_lower_bounds");
  check(nlopt_set_upper_bounds(opt.get(), upper.data()), "set_upper_bounds");
  Context context{&objective, nullptr, 0, std::numeric_limits<double>::infinity(), x0};
  check(nlopt_set_min_objective(opt.get(), trampoline, &context), "set_min_objective");
  check(nlopt_set_maxeval(opt.get(), options.max_evaluations), "set_maxeval");
  if (options.x_rel_tol > 0.0)
    check(nlopt_set_xtol_rel(opt.get(), options.x_rel_tol), "set_xtol_rel");
  if (options.f_rel_tol > 0.0)
    check(nlopt_set_ftol_rel(opt.get(), options.f_rel_tol), "set_ftol_rel");
  // Initial step of the local methods: a tenth of the box, never leaving it.
  std::vector<double> step(n);
  for (unsigned i = 0; i < n; ++i)
    step[i] = std::max(1e-6, std::min(0.1, std::max(x0[i], 1.0 - x0[i]) * 0.5));
  check(nlopt_set_initial_step(opt.get(), step.data()), "set_initial_step");
  nlopt_srand(options.seed);

  std::vector<double> x = x0;
  double value = 0.0;
  const nlopt_result r = nlopt_optimize(opt.get(), x.data(), &value);
  if (context.error) std::rethrow_exception(context.error);
  // Roundoff-limited and max-eval endings still hold the best point found: keep it.
  if (r < 0 && r != NLOPT_ROUNDOFF_LIMITED) check(r, "optimize");
  result.x = context.best_x.empty() ? x : context.best_x;
  result.value = std::isfinite(context.best) ? context.best : value;
  result.evaluations = context.evaluations;
  result.status = nlopt_result_to_string(r);
  return result;
}

}  // namespace gi::fitting
