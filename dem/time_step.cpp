#include "dem/time_step.hpp"

#include <cmath>
#include <numbers>

namespace gi::dem {

double rayleigh_time(double radius, double density, double shear_modulus, double poisson_ratio) {
  return std::numbers::pi * radius * std::sqrt(density / shear_modulus) /
         (0.1631 * poisson_ratio + 0.8766);
}

double hertz_duration_constant() {
  // t_c = 2 (ξ_max / v) ∫_0^1 (1 − u^{5/2})^{−1/2} du, the integral = Γ(2/5) Γ(1/2) / ((5/2)
  // Γ(9/10)).
  const double integral = std::tgamma(0.4) * std::tgamma(0.5) / (2.5 * std::tgamma(0.9));
  return 2.0 * integral * std::pow(15.0 / 16.0, 0.4);
}

double hertz_contact_time(double m, double r, double e, double v) {
  return hertz_duration_constant() * std::pow(m * m / (r * e * e * v), 0.2);
}

double hertz_max_overlap(double m, double r, double e, double v) {
  return std::pow(15.0 * m * v * v / (16.0 * e * std::sqrt(r)), 0.4);
}

double overlap_speed_coefficient(double m, double r, double e) {
  return 16.0 * e * std::sqrt(r) / (15.0 * m);
}

double hertz_peak_force(double m, double r, double e, double v) {
  const double xi = hertz_max_overlap(m, r, e, v);
  return 4.0 / 3.0 * e * std::sqrt(r) * xi * std::sqrt(xi);
}

}  // namespace gi::dem
