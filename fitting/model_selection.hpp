#pragma once
// Which of the fitted candidates the data support, and their order.
//
// BIC alone prefers a needless parameter whenever it lowers the misfit at all, even by the
// round-off a noise-free trace leaves (a two-regime h with h1 = h2 ranked above the constant h it
// equals). So the ranking has two tiers: the candidates the data support, by BIC, then the rest,
// by BIC, each with the reasons it is not supported:
//
//  * a parameter that is not identifiable, or that sits on its search bound (an exponential f
//    whose lambda runs to its upper bound is the quadratic limit of the form);
//  * a local polish that stopped on its evaluation budget (not converged);
//  * a nesting constraint that holds within the uncertainty. The forms nest as follows:
//      - two-regime h with h1 = h2 (or z_s not identifiable) is constant h: the richer is not
//        supported when |h1 - h2| < 2 σ(h1 - h2), said as "h1/h2 = 1.000 ± 0.002";
//      - every f with its amplitude (k, f_inf) at 0 is f = none: not supported when the
//        amplitude is within 2 σ of 0;
//      - an exponential f with lambda → ∞ (and f_inf / lambda² fixed) is the quadratic f; the
//        bound rule above catches it.
//
// The misfit floor that keeps round-off out of the comparison is applied when the criteria are
// computed (CandidateFit::misfit_floor).

#include <vector>

#include "fitting/calibration.hpp"

namespace gi::fitting {

// Why a candidate is not supported by the data; empty when it is.
std::vector<std::string> unsupported_because(const CandidateFit& fit);

// Fills each candidate's `unsupported` and orders them: supported first, each tier by BIC; a
// candidate whose BIC is not a number last.
void rank_candidates(std::vector<CandidateFit>& fits);

}  // namespace gi::fitting
