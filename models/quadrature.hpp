#pragma once
// Adaptive Gauss–Kronrod (10/21) quadrature: the workhorse of the depth-space solver
// for integrals without a closed form. Pure, header-only, no allocation for the
// common case (a fixed-size interval stack).

#include <algorithm>
#include <array>
#include <cmath>

namespace gi::models {

struct QuadratureResult {
  double value = 0.0;
  double error = 0.0;  // estimated absolute error
  int evaluations = 0;
  bool converged = true;
};

namespace detail {
// Kronrod 21-point abscissae (positive half, descending, then the centre) and weights, and the
// Gauss 10-point weights of the odd-indexed abscissae (QUADPACK's qk21 values, recomputed to 34
// digits as the zeros of the Stieltjes polynomial E_11 and the moment equations).
inline constexpr std::array<double, 11> kronrod21_x = {0.9956571630258080807355272806890028,
                                                       0.9739065285171717200779640120844521,
                                                       0.9301574913557082260012071800595083,
                                                       0.865063366688984510732096688423493,
                                                       0.7808177265864168970637175783450424,
                                                       0.6794095682990244062343273651148736,
                                                       0.5627571346686046833390000992726941,
                                                       0.4333953941292471907992659431657842,
                                                       0.2943928627014601981311266031038656,
                                                       0.14887433898163121088482600112972,
                                                       0.0};
inline constexpr std::array<double, 11> kronrod21_w = {
    0.01169463886737187427806439606219205, 0.03255816230796472747881897245938976,
    0.05475589657435199603138130024458018, 0.07503967481091995276704314091619001,
    0.09312545458369760553506546508336634, 0.109387158802297641899210590325805,
    0.1234919762620658510779581098310742,  0.1347092173114733259280540017717068,
    0.1427759385770600807970942731387171,  0.147739104901338491374841515972068,
    0.1494455540029169056649364683898212};
inline constexpr std::array<double, 5> gauss10_w = {
    0.06667134430868813759356880989333179, 0.1494513491505805931457763396576973,
    0.2190863625159820439955349342281632, 0.2692667193099963550912269215694694,
    0.2955242247147528701738929946513383};

// QUADPACK's error heuristic: |K - G| scaled by the integrand's variation, which is far closer
// to the true error of the Kronrod rule than |K - G| itself.
inline double kronrod_error(double k_minus_g, double asc) {
  double error = std::abs(k_minus_g);
  if (asc != 0.0 && error != 0.0) {
    const double x = 200.0 * error / asc;
    error = asc * std::min(1.0, x * std::sqrt(x));  // x^1.5
  }
  return error;
}

template <class F>
inline void kronrod21(F&& f, double a, double b, double& value, double& error) {
  const double c = 0.5 * (a + b), r = 0.5 * (b - a);
  std::array<double, 21> fx;  // f at c - r x_j (j < 10), c, c + r x_j
  for (int j = 0; j < 10; ++j) {
    const double dx = r * kronrod21_x[j];
    fx[j] = f(c - dx);
    fx[20 - j] = f(c + dx);
  }
  fx[10] = f(c);
  double k = fx[10] * kronrod21_w[10];
  double g = 0.0;  // the 10-point Gauss rule has no centre node
  for (int j = 0; j < 10; ++j) {
    const double s = fx[j] + fx[20 - j];
    k += kronrod21_w[j] * s;
    if (j % 2 == 1) g += gauss10_w[j / 2] * s;
  }
  const double mean = 0.5 * k;
  double asc = kronrod21_w[10] * std::abs(fx[10] - mean);
  for (int j = 0; j < 10; ++j)
    asc += kronrod21_w[j] * (std::abs(fx[j] - mean) + std::abs(fx[20 - j] - mean));
  value = k * r;
  error = kronrod_error((k - g) * r, asc * std::abs(r));
}

}  // namespace detail

// Integrates f over [a, b] until the estimated error is below max(abs_tol, rel_tol·|I|),
// bisecting the worst interval first, with the 21-point Gauss–Kronrod rule (fewer evaluations
// than the 15-point one for the smooth integrands here: benchmarks.md). At most `max_intervals`
// subintervals.
template <class F>
QuadratureResult integrate_adaptive(F&& f, double a, double b, double rel_tol = 1e-13,
                                    double abs_tol = 0.0, int max_intervals = 64) {
  struct Piece {
    double a, b, value, error;
  };
  constexpr int capacity = 256;
  std::array<Piece, capacity> pieces;
  if (max_intervals > capacity) max_intervals = capacity;
  int n = 1;
  detail::kronrod21(f, a, b, pieces[0].value, pieces[0].error);
  pieces[0].a = a;
  pieces[0].b = b;
  QuadratureResult result;
  result.evaluations = 21;
  for (;;) {
    double total = 0.0, total_error = 0.0;
    int worst = 0;
    for (int i = 0; i < n; ++i) {
      total += pieces[i].value;
      total_error += pieces[i].error;
      if (pieces[i].error > pieces[worst].error) worst = i;
    }
    result.value = total;
    result.error = total_error;
    const double tol = std::max(abs_tol, rel_tol * std::abs(total));
    if (total_error <= tol || !std::isfinite(total)) break;
    if (n >= max_intervals) {
      result.converged = false;
      break;
    }
    const Piece p = pieces[worst];
    const double mid = 0.5 * (p.a + p.b);
    if (!(mid > p.a && mid < p.b)) {  // interval below floating-point resolution
      result.converged = false;
      break;
    }
    pieces[worst] = {p.a, mid, 0.0, 0.0};
    pieces[n] = {mid, p.b, 0.0, 0.0};
    detail::kronrod21(f, p.a, mid, pieces[worst].value, pieces[worst].error);
    detail::kronrod21(f, mid, p.b, pieces[n].value, pieces[n].error);
    result.evaluations += 42;
    ++n;
  }
  return result;
}

}  // namespace gi::models
