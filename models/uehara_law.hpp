#pragma once
// Uehara's empirical penetration law (Uehara et al., PRL 90, 194301 (2003)):
//
//     d = (0.14 / mu) (rho_p / rho_g)^{1/2} D^{2/3} H^{1/3},   H = v0^2 / (2 g) + d,
//
// mu the grains' friction coefficient (> 0), rho_p and rho_g the projectile's and grains'
// densities (kg/m^3), D the projectile diameter (m), H the total drop distance (m).
// Since H contains d, the law is solved self-consistently: d^3 = A^3 (v0^2/(2g) + d).

#include <string>
#include <vector>

namespace gi::models {

struct UeharaMaterial {
  double friction = 0.0;            // mu, > 0
  double projectile_density = 0.0;  // kg/m^3, > 0
  double grain_density = 0.0;       // kg/m^3, > 0
  double diameter = 0.0;            // D, m, > 0
  std::vector<std::string> validate() const;
};

// Depth (m) for impact speed v0 (m/s); gravity g in m/s^2 (> 0).
double uehara_depth(const UeharaMaterial& material, double v0, double g = 9.81);

}  // namespace gi::models
