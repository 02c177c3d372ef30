#pragma once
// Adaptive Gauss–Kronrod (7/15) quadrature: the workhorse of the depth-space solver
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
// Kronrod 15-point abscissae on [-1, 1] (positive half, descending) and weights;
// the Gauss 7-point rule uses the odd-indexed abscissae (QUADPACK's qk15 tables).
inline constexpr std::array<double, 8> kronrod_x = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.000000000000000000000000000000000};
inline constexpr std::array<double, 8> kronrod_w = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
inline constexpr std::array<double, 4> gauss_w = {
    0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
    0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

template <class F>
inline void kronrod15(F&& f, double a, double b, double& value, double& error) {
  const double c = 0.5 * (a + b), r = 0.5 * (b - a);
  std::array<double, 15> fx;  // f at c - r x_j (j < 7), c, c + r x_j
  for (int j = 0; j < 7; ++j) {
    const double dx = r * kronrod_x[j];
    fx[j] = f(c - dx);
    fx[14 - j] = f(c + dx);
  }
  fx[7] = f(c);
  double k = fx[7] * kronrod_w[7];
  double g = fx[7] * gauss_w[3];
  for (int j = 0; j < 7; ++j) {
    const double s = fx[j] + fx[14 - j];
    k += kronrod_w[j] * s;
    if (j % 2 == 1) g += gauss_w[j / 2] * s;
  }
  // QUADPACK's error heuristic: |K - G| scaled by the integrand's variation, which is far
  // closer to the true error of the 15-point rule than |K - G| itself.
  const double mean = 0.5 * k;
  double asc = kronrod_w[7] * std::abs(fx[7] - mean);
  for (int j = 0; j < 7; ++j)
    asc += kronrod_w[j] * (std::abs(fx[j] - mean) + std::abs(fx[14 - j] - mean));
  value = k * r;
  error = std::abs((k - g) * r);
  asc *= std::abs(r);
  if (asc != 0.0 && error != 0.0) error = asc * std::min(1.0, std::pow(200.0 * error / asc, 1.5));
}
}  // namespace detail

// Integrates f over [a, b] until the estimated error is below max(abs_tol, rel_tol·|I|),
// bisecting the worst interval first. At most `max_intervals` subintervals.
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
  detail::kronrod15(f, a, b, pieces[0].value, pieces[0].error);
  pieces[0].a = a;
  pieces[0].b = b;
  QuadratureResult result;
  result.evaluations = 15;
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
    detail::kronrod15(f, p.a, mid, pieces[worst].value, pieces[worst].error);
    detail::kronrod15(f, mid, p.b, pieces[n].value, pieces[n].error);
    result.evaluations += 30;
    ++n;
  }
  return result;
}

}  // namespace gi::models
