#include "fitting/levenberg_marquardt.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace gi::fitting {

namespace {
double sum_of_squares(const std::vector<double>& r) {
  double s = 0.0;
  for (double x : r) s += x * x;
  return s;
}
}  // namespace

SearchResult levenberg_marquardt(const ResidualFunction& residuals, std::vector<double> x,
                                 const LevenbergMarquardtOptions& options) {
  const std::size_t n = x.size();
  for (double& xi : x) xi = std::clamp(xi, 0.0, 1.0);
  SearchResult result;
  result.status = "MAXEVAL_REACHED";
  std::vector<double> r, trial_r;
  int evaluations = 1;
  if (!residuals(x, r)) {
    result.x = x;
    result.value = std::numeric_limits<double>::infinity();
    result.evaluations = evaluations;
    result.status = "FAILURE_AT_START";
    return result;
  }
  double rss = sum_of_squares(r);
  const double count = double(std::max<std::size_t>(r.size(), 1));
  double mu = 1e-3;
  Eigen::MatrixXd J(Eigen::Index(r.size()), Eigen::Index(n));
  while (evaluations + int(n) + 1 <= options.max_evaluations && n > 0) {
    // Forward differences, stepping inwards at the upper bound.
    for (std::size_t j = 0; j < n; ++j) {
      std::vector<double> xj = x;
      const double h = x[j] + options.difference_step <= 1.0 ? options.difference_step
                                                             : -options.difference_step;
      xj[j] += h;
      ++evaluations;
      if (!residuals(xj, trial_r) || trial_r.size() != r.size()) {
        J.col(Eigen::Index(j)).setZero();
        continue;
      }
      for (std::size_t i = 0; i < r.size(); ++i)
        J(Eigen::Index(i), Eigen::Index(j)) = (trial_r[i] - r[i]) / h;
    }
    const Eigen::Map<const Eigen::VectorXd> rv(r.data(), Eigen::Index(r.size()));
    const Eigen::MatrixXd A = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * rv;
    bool accepted = false;
    for (int attempt = 0; attempt < 12 && evaluations < options.max_evaluations; ++attempt) {
      Eigen::MatrixXd M = A;
      for (Eigen::Index k = 0; k < M.rows(); ++k) M(k, k) += mu * std::max(A(k, k), 1e-12);
      const Eigen::VectorXd step = -M.ldlt().solve(g);
      std::vector<double> trial = x;
      double length = 0.0;
      for (std::size_t j = 0; j < n; ++j) {
        trial[j] = std::clamp(x[j] + step[Eigen::Index(j)], 0.0, 1.0);
        length = std::max(length, std::abs(trial[j] - x[j]));
      }
      if (length < options.step_tol) {
        result.status = "XTOL_REACHED";
        accepted = false;
        attempt = 99;
        break;
      }
      ++evaluations;
      if (residuals(trial, trial_r) && trial_r.size() == r.size()) {
        const double trial_rss = sum_of_squares(trial_r);
        if (trial_rss < rss) {
          const double gain = (rss - trial_rss) / std::max(rss, std::numeric_limits<double>::min());
          x = trial;
          r.swap(trial_r);
          rss = trial_rss;
          mu = std::max(mu / 3.0, 1e-12);
          accepted = true;
          if (gain < options.rss_rel_tol) result.status = "FTOL_REACHED";
          break;
        }
      }
      mu *= 4.0;
    }
    if (!accepted || result.status != "MAXEVAL_REACHED") {
      if (result.status == "MAXEVAL_REACHED" && !accepted) result.status = "XTOL_REACHED";
      break;
    }
  }
  result.x = x;
  result.value = rss / count;
  result.evaluations = evaluations;
  return result;
}

}  // namespace gi::fitting
