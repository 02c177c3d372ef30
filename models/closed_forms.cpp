#include "models/closed_forms.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace gi::models {

double lambert_w0(double x) {
  constexpr double inv_e = 0.36787944117144233;
  if (!(x >= -inv_e)) throw std::domain_error("lambert_w0: x < -1/e");
  if (x == 0.0) return 0.0;
  // Start: branch-point series near -1/e, log asymptotics for large x, x otherwise.
  double w;
  if (x < -0.25) {
    const double p = std::sqrt(2.0 * (std::numbers::e * x + 1.0));
    w = -1.0 + p - p * p / 3.0 + 11.0 / 72.0 * p * p * p;
  } else if (x < 3.0) {
    w = std::log1p(x);
  } else {
    const double l = std::log(x);
    w = l - std::log(l);
  }
  for (int i = 0; i < 50; ++i) {
    const double ew = std::exp(w);
    const double r = w * ew - x;
    const double wp1 = w + 1.0;
    if (wp1 == 0.0) break;
    const double step = r / (ew * wp1 - (w + 2.0) * r / (2.0 * wp1));
    w -= step;
    if (std::abs(step) <= 1e-16 * (1.0 + std::abs(w))) break;
  }
  return w;
}

double katsuragi_durian_depth(double m, double g, double h, double k, double v0) {
  const double a = 2.0 * h / m, c = 2.0 * k / m;
  const double beta = (2.0 * g + c / a) / a;
  const double y = a * a * beta / c;
  const double x = (a * a / c) * (v0 * v0 - beta) * std::exp(-y);
  return y / a + lambert_w0(x) / a;
}

double constant_resistance_depth(double m, double g, double h, double f0, double v0) {
  const double B = h / m, C = f0 / m - g;
  return std::log1p(B * v0 * v0 / C) / (2.0 * B);
}

double constant_resistance_time(double m, double g, double h, double f0, double v0) {
  const double B = h / m, C = f0 / m - g;
  return std::atan(v0 * std::sqrt(B / C)) / std::sqrt(B * C);
}

double oscillator_depth(double m, double g, double k, double v0) {
  const double w2 = k / m;
  return g / w2 + std::sqrt(g * g / (w2 * w2) + v0 * v0 / w2);
}

double oscillator_time(double m, double g, double k, double v0) {
  const double w = std::sqrt(k / m);
  return (std::numbers::pi - std::atan2(v0 * w, g)) / w;
}

// v' = g (1 - v^2 / vt^2): v = vt tanh(g t / vt + atanh(v0/vt)) below vt, coth above.
double terminal_sink_depth(double m, double g, double h, double v0, double t) {
  const double vt = std::sqrt(m * g / h);
  const double s = g * t / vt;
  if (v0 < vt) {
    const double c0 = std::atanh(v0 / vt);
    return vt * vt / g * std::log(std::cosh(s + c0) / std::cosh(c0));
  }
  if (v0 > vt) {
    const double c0 = std::atanh(vt / v0);  // acoth(v0/vt)
    return vt * vt / g * std::log(std::sinh(s + c0) / std::sinh(c0));
  }
  return vt * t;
}

double terminal_sink_speed(double m, double g, double h, double v0, double t) {
  const double vt = std::sqrt(m * g / h);
  const double s = g * t / vt;
  if (v0 < vt) return vt * std::tanh(s + std::atanh(v0 / vt));
  if (v0 > vt) return vt / std::tanh(s + std::atanh(vt / v0));
  return vt;
}

}  // namespace gi::models
