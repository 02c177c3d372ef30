#include "models/forms/exponential_resistance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "models/exponential_moments.hpp"

namespace gi::models {

namespace {
constexpr std::array<ParameterSpec, 2> specs = {
    ParameterSpec{"f_inf", "N", 0.0, 1e12, false, "deep (saturated) resistance", true},
    ParameterSpec{"lambda", "m", 0.0, 1e3, true, "depth over which the resistance saturates"}};

// erfcx(x) = exp(x^2) erfc(x) for x >= 0, to a few ulps: exp(x^2) is evaluated with x^2 split
// exactly into hi + lo (fma), and above x = 26, where erfc underflows, the asymptotic series
// (terms fall by 1/(2x^2) < 1e-3 each, so eight terms are below 1e-20).
double erfcx(double x) {
  if (x < 26.0) {
    const double hi = x * x;
    const double lo = std::fma(x, x, -hi);
    return std::exp(hi) * (1.0 + lo) * std::erfc(x);
  }
  const double w = 1.0 / (2.0 * x * x);
  double term = 1.0, sum = 1.0;
  for (int n = 1; n <= 8; ++n) {
    term *= -(2.0 * n - 1.0) * w;
    sum += term;
  }
  return sum / (x * std::sqrt(std::numbers::pi));
}

// eps_n(x) = ∫_0^1 t^n e^{-x t} dt for n = 0..terms, each to a relative few ulps, from
// eps_0(x) and e^{-x} (the caller's Decay): the upward recurrence
// eps_n = (n eps_{n-1} - e^{-x}) / x for n <= x (errors shrink by n/x), Miller's downward
// recurrence eps_{n-1} = (x eps_n + e^{-x}) / n for n > x, started from a guess just far
// enough up: its error shrinks by x/m at each step down from m, so the start is the first order
// whose product of those factors down to `terms` is below 1e-17 (4–6 orders up below
// x = 0.005, 13–17 at x = 1, at most 50).
constexpr int max_terms = 16;
constexpr int miller_start = max_terms + 50;
consteval std::array<double, miller_start + 1> reciprocals() {
  std::array<double, miller_start + 1> r{};
  for (int m = 1; m <= miller_start; ++m) r[std::size_t(m)] = 1.0 / m;
  return r;
}
constexpr auto inverse = reciprocals();

void kernel_moments(double x, double eps0, double e, int terms,
                    std::array<double, max_terms + 1>& eps) {
  eps[0] = eps0;
  int n = 1;
  for (; n <= terms && n <= x; ++n) eps[std::size_t(n)] = (n * eps[std::size_t(n - 1)] - e) / x;
  if (n > terms) return;
  int start = terms;
  for (double shrink = 1.0; shrink > 1e-17 && start < terms + 50;)
    shrink *= x * inverse[std::size_t(++start)];
  double next = e / (start + 1);  // guess for eps_start
  for (int m = start; m > n; --m) {
    next = (x * next + e) * inverse[std::size_t(m)];  // eps_{m-1}
    if (m - 1 <= terms) eps[std::size_t(m - 1)] = next;
  }
}

// Thin or shallow intervals (L min(y1², 1) <= λ/1000, L = z1 - z0, y = z/λ): the closed form
// below subtracts numbers of size f_inf L from each other to leave one of size ~ f L y² λ/L...
// and loses digits as L/λ -> 0 or z/λ -> 0. Here f is expanded about z1 instead, with f^(n)
// from the Hermite polynomials (e^{-y²} Σ H_n(y) t^n / n! = e^{-(y-t)²}):
//   ∫_0^L e^{-a r} f(z1 - r) dr = L [f(z1) eps_0(aL) - f_inf e^{-y1²} Σ_{n>=1} H_n(y1) q^n
//   eps_n(aL) / n!],  q = L/λ <= 0.1 (L <= z1),
// truncated where (2 max(y, 3) q)^n / n! < 1e-16 (16 terms at q = 0.1).
double thin_decayed_integral(double f_inf, double lambda, double a, double z0, double z1, Decay k) {
  const double length = z1 - z0, y = z1 / lambda, q = length / lambda;
  const int terms = q <= 1e-6 ? 3 : q <= 1e-3 ? 6 : q <= 0.03 ? 11 : max_terms;
  std::array<double, max_terms + 1> eps;
  kernel_moments(a * length, k.length / length, k.factor, terms, eps);
  double h_prev = 1.0, h = 2.0 * y;  // H_0, H_1
  double weight = q;                 // q^n / n!
  double sum = 0.0;
  for (int n = 1; n <= terms; ++n) {
    sum += h * weight * eps[std::size_t(n)];
    const double h_next = 2.0 * y * h - 2.0 * n * h_prev;
    h_prev = h;
    h = h_next;
    weight *= q * inverse[std::size_t(n + 1)];
  }
  const double em1 = std::expm1(-y * y);  // e^{-y²} = 1 + em1 to an ulp while y² < 1/2
  const double e = y * y < 0.5 ? 1.0 + em1 : std::exp(-y * y);
  return length * (-f_inf * em1 * eps[0] - f_inf * e * sum);
}

// The thin case from the surface (z0 = 0, where the solver's first region starts), q = L/λ <=
// 0.1 and x = aL <= 1/4, by the double series of f = f_inf Σ_{n>=1} (-1)^{n+1} (s/λ)^{2n} / n!
// against ∫_0^L e^{-a(L-s)} s^{2n} ds = L^{2n+1} Σ_j (-x)^j (2n)! / (2n+j+1)!:
//   I = f_inf L Σ_{n=1}^{7} q^{2n} Σ_{j=0}^{11} c_nj x^j,
//   c_nj = (-1)^{n+1+j} (2n)! / (n! (2n+j+1)!).
// No moments, no Hermite recurrence, no exp: 84 multiply-adds. Truncation: the n = 8 and j = 12
// terms are below 1e-17 of the first, q^2/3.
constexpr int surface_orders = 7, surface_powers = 12;
consteval std::array<std::array<double, surface_powers>, surface_orders> surface_series() {
  std::array<std::array<double, surface_powers>, surface_orders> c{};
  for (int n = 1; n <= surface_orders; ++n) {
    double ratio = 1.0 / (2 * n + 1);  // (2n)! / (2n+j+1)!, built up over j
    double n_factorial = 1.0;
    for (int m = 2; m <= n; ++m) n_factorial *= m;
    for (int j = 0; j < surface_powers; ++j) {
      if (j > 0) ratio /= 2 * n + j + 1;
      c[std::size_t(n - 1)][std::size_t(j)] =
          (((n + 1 + j) % 2) ? -1.0 : 1.0) * ratio / n_factorial;
    }
  }
  return c;
}
constexpr auto surface_coefficients = surface_series();

double surface_decayed_integral(double f_inf, double lambda, double a, double length) {
  const double q2 = (length / lambda) * (length / lambda), x = a * length;
  double sum = 0.0;
  for (int n = surface_orders - 1; n >= 0; --n)
    sum = sum * q2 + detail::horner(surface_coefficients[std::size_t(n)], x);
  return f_inf * length * q2 * sum;
}

// Thin or shallow: L min(y1², 1) <= λ/1000, where the closed form loses digits (the series of
// thin_decayed_integral instead).
bool thin_interval(double length, double y1, double lam) {
  return length * std::min(y1 * y1, 1.0) <= 1e-3 * lam;
}
}  // namespace

ExponentialResistance::ExponentialResistance(double f_inf, double lambda) : DepthResistance(2) {
  set_parameter("f_inf", f_inf);
  set_parameter("lambda", lambda);
}

std::span<const ParameterSpec> ExponentialResistance::parameter_specs() const {
  return specs;
}

double ExponentialResistance::force(double z) const {
  const double x = z / lambda();
  return -f_inf() * std::expm1(-x * x);  // no cancellation at shallow depth
}

double ExponentialResistance::force_slope(double z) const {
  const double x = z / lambda();
  return 2.0 * f_inf() * x / lambda() * std::exp(-x * x);
}

// ∫ e^{-a(z1-s)} f_inf (1 - e^{-(s/λ)²}) ds = f_inf [(1 - e^{-aL})/a - J],  L = z1 - z0, and
// completing the square (c = aλ/2, x = s/λ - c) gives J = λ√π/2 E [erf x1 - erf x0] with
// E = e^{x1² - (z1/λ)²} = e^{c (c - 2 z1/λ)}. The erf difference is taken on the
// side where it does not cancel beyond the difference itself:
//   x0 >= 0:      erfc x0 - erfc x1       (E <= 1: nothing overflows; what underflows is
//                                          below 1e-290 of the result)
//   x1 <= 0:      erfc(-x1) - erfc(-x0)   (E up to e^{x1²}: this way while -x1 < 25)
//   x0 < 0 < x1:  erf x1 + erf(-x0)       (E <= 1)
// Further left (-x1 >= 25, a thick decay with c > 25 above z1) each term keeps its own
// scaling, J = λ√π/2 [e^{-(z1/λ)²} erfcx(-x1) - e^{-aL - (z0/λ)²} erfcx(-x0)], every exponent
// <= 0.
double ExponentialResistance::decayed_integral(double a, double z0, double z1) const {
  if (!(z1 > z0)) return 0.0;
  const double lam = lambda(), length = z1 - z0;
  if (thin_interval(length, z1 / lam, lam) && z0 == 0.0 && a * length <= 0.25)
    return surface_decayed_integral(f_inf(), lam, a, length);
  const Decay k = decay(a, length);  // e^{-aL} and (1 - e^{-aL})/a
  if (thin_interval(length, z1 / lam, lam))
    return thin_decayed_integral(f_inf(), lam, a, z0, z1, k);
  const double c = 0.5 * a * lam;
  const double y0 = z0 / lam, y1 = z1 / lam;
  const double x0 = y0 - c, x1 = y1 - c;
  const double scale = 0.5 * lam * std::sqrt(std::numbers::pi);
  double j;
  if (x1 <= -25.0) {
    j = scale * (std::exp(-y1 * y1) * erfcx(-x1) - k.factor * std::exp(-y0 * y0) * erfcx(-x0));
  } else {
    const double e = std::exp(c * (c - 2.0 * y1));
    if (x0 >= 0.0)
      j = scale * e * (std::erfc(x0) - std::erfc(x1));
    else if (x1 <= 0.0)
      j = scale * e * (std::erfc(-x1) - std::erfc(-x0));
    else
      j = scale * e * (std::erf(x1) + std::erf(-x0));
  }
  return f_inf() * (k.length - j);
}

}  // namespace gi::models
