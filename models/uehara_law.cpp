#include "models/uehara_law.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace gi::models {

std::vector<std::string> UeharaMaterial::validate() const {
  std::vector<std::string> errors;
  // Ranges of real grains and projectiles, so that the depth is finite.
  auto in = [&](double x, const char* name, double lower, double upper, const char* unit) {
    if (!(x >= lower && x <= upper)) {
      std::ostringstream o;
      o << name << " = " << x << ": must be in [" << lower << ", " << upper << "] (" << unit << ")";
      errors.push_back(o.str());
    }
  };
  in(friction, "mu", 1e-3, 10.0, "-");
  in(projectile_density, "rho_p", 1.0, 1e5, "kg/m^3");
  in(grain_density, "rho_g", 1.0, 1e5, "kg/m^3");
  in(diameter, "diameter", 1e-6, 1e3, "m");
  return errors;
}

double uehara_depth(const UeharaMaterial& mat, double v0, double g) {
  const auto errors = mat.validate();
  if (!errors.empty()) throw std::invalid_argument(errors.front());
  if (!(g > 0.0) || !(std::isfinite(v0) && v0 >= 0.0))
    throw std::invalid_argument("uehara_depth: need g > 0 and finite v0 >= 0");
  const double A = 0.14 / mat.friction * std::sqrt(mat.projectile_density / mat.grain_density) *
                   std::cbrt(mat.diameter * mat.diameter);
  const double A3 = A * A * A;
  const double h0 = v0 * v0 / (2.0 * g);
  // p(d) = d^3 - A^3 d - A^3 h0 is convex for d > 0 with one positive root below
  // A^{3/2} + A h0^{1/3}: Newton from there decreases monotonically onto it.
  double d = std::pow(A, 1.5) + A * std::cbrt(h0);
  for (int i = 0; i < 100; ++i) {
    const double p = d * d * d - A3 * d - A3 * h0;
    const double dp = 3.0 * d * d - A3;
    const double step = p / dp;
    d -= step;
    if (std::abs(step) <= 1e-15 * d) break;
  }
  return d;
}

}  // namespace gi::models
