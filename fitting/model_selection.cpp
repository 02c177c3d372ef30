#include "fitting/model_selection.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "fitting/short_number.hpp"

namespace gi::fitting {

namespace {

const ParameterEstimate* find(const CandidateFit& fit, const std::string& name) {
  for (const auto& p : fit.parameters)
    if (p.spec.name == name) return &p;
  return nullptr;
}

// The covariance of two parameters (0 without a covariance matrix).
double covariance(const CandidateFit& fit, const std::string& a, const std::string& b) {
  const std::size_t p = fit.parameters.size();
  if (fit.covariance.size() != p * p) return 0.0;
  std::size_t i = p, j = p;
  for (std::size_t k = 0; k < p; ++k) {
    if (fit.parameters[k].spec.name == a) i = k;
    if (fit.parameters[k].spec.name == b) j = k;
  }
  return i < p && j < p ? fit.covariance[i * p + j] : 0.0;
}

// Two-regime h: are the two drags told apart?
void two_regime_reasons(const CandidateFit& fit, std::vector<std::string>& out) {
  const auto *h1 = find(fit, "h.h1"), *h2 = find(fit, "h.h2"), *zs = find(fit, "h.z_s");
  if (!h1 || !h2 || !zs) return;
  const double c12 = covariance(fit, "h.h1", "h.h2");
  const double s1 = h1->sigma, s2 = h2->sigma;
  const double ratio = h1->value / h2->value;
  const double ratio_sigma =
      std::abs(ratio) * std::sqrt(std::max(0.0, (s1 / h1->value) * (s1 / h1->value) +
                                                    (s2 / h2->value) * (s2 / h2->value) -
                                                    2.0 * c12 / (h1->value * h2->value)));
  std::ostringstream ratio_text;
  ratio_text << "h1/h2 = " << std::fixed << std::setprecision(3) << ratio;
  if (std::isfinite(ratio_sigma))
    ratio_text << " ± " << std::defaultfloat << std::setprecision(2) << ratio_sigma;
  const double sigma_difference = std::sqrt(std::max(0.0, s1 * s1 + s2 * s2 - 2.0 * c12));
  if (!zs->identifiable)
    out.push_back("two-regime not supported: " + ratio_text.str() + ", no switch depth");
  else if (!(std::abs(h1->value - h2->value) >= 2.0 * sigma_difference))
    out.push_back("two-regime not supported: " + ratio_text.str() + ", h1 = h2 within 2 sigma");
}

// An f form's amplitude: is the resistance there at all?
void amplitude_reasons(const CandidateFit& fit, std::vector<std::string>& out) {
  for (const auto& p : fit.parameters)
    if (p.spec.name.starts_with("f.") && p.spec.amplitude && std::isfinite(p.sigma) &&
        !(p.value >= 2.0 * p.sigma))
      out.push_back(p.spec.name + " = " + short_number(p.value, 4) + " ± " +
                    short_number(p.sigma, 2) + ": f = none within 2 sigma");
}

}  // namespace

std::vector<std::string> unsupported_because(const CandidateFit& fit) {
  std::vector<std::string> out;
  if (!std::isfinite(fit.bic)) out.push_back("misfit not a number");
  for (const auto& p : fit.parameters) {
    if (!p.identifiable) out.push_back(p.spec.name + " not identifiable");
    if (p.at_bound) out.push_back(p.spec.name + " on its search bound");
  }
  if (fit.local_status == "MAXEVAL_REACHED")
    out.push_back("polish not converged (it stopped on its evaluation budget)");
  two_regime_reasons(fit, out);
  amplitude_reasons(fit, out);
  return out;
}

void rank_candidates(std::vector<CandidateFit>& fits) {
  for (auto& f : fits) f.unsupported = unsupported_because(f);
  const auto key = [](const CandidateFit& c) {
    const double bic = std::isfinite(c.bic) ? c.bic : std::numeric_limits<double>::infinity();
    return std::make_tuple(!std::isfinite(c.bic), !c.unsupported.empty(), bic);
  };
  std::stable_sort(fits.begin(), fits.end(),
                   [&](const CandidateFit& a, const CandidateFit& b) { return key(a) < key(b); });
}

}  // namespace gi::fitting
