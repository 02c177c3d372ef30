// The Hertz–Mindlin contact law with Tsuji damping and Coulomb friction, as pure functions of
// one contact's geometry, relative velocity and history (no particles, no lists): testable on
// its own and shared by sphere–sphere and sphere–wall contacts.
//
//   normal:     F_n = max(0, k_n ξ^{3/2} + η ξ^{1/4} ξ̇),   k_n = (4/3) E* √R*,  η = α(e) √(m* k_n)
//   tangential: s ← s rotated into the current tangent plane (length kept), s += v_t Δt,
//               F_t = −k_t √ξ s − η ξ^{1/4} v_t,  k_t = 8 G* √R*  (Mindlin no-slip, k_t √ξ =
//               8 G* √(R* ξ)); if |F_t| > μ F_n the force is scaled to μ F_n and the spring
//               truncated so that it alone holds the Coulomb force (s = −F_t/(k_t √ξ)). (Storing
//               the damping part in the spring too, as some codes do, lets a strongly damped
//               sliding contact drop below μ F_n for a step and undershoots the sliding impulse
//               by ~14% at e = 0.5.)
// Tsuji, Tanaka & Ishida, Powder Technol. 71 (1992) 239; α(e) is solved exactly for the clamped
// law (material.hpp), so the rebound is e at every speed. Torque on a sphere of radius R:
// −(R − ξ/2) n × F_t, with n the unit normal from the partner to the sphere.
#pragma once

#include <cmath>

#include "dem/material.hpp"
#include "dem/vec3.hpp"

namespace gi::dem {

struct ContactConstants {
  double kn = 0.0;   // (4/3) E* √R*        [N/m^{3/2}]
  double eta = 0.0;  // α √(m* k_n)          [kg s^-1 m^-1/4]
  double kt = 0.0;   // 8 G* √R*             [N/m^{3/2}]
  double mu = 0.0;   // Coulomb coefficient
};

inline ContactConstants contact_constants(const PairMaterial& p, double effective_radius,
                                          double effective_mass) {
  ContactConstants c;
  const double sr = std::sqrt(effective_radius);
  c.kn = 4.0 / 3.0 * p.effective_modulus * sr;
  c.eta = p.damping * std::sqrt(effective_mass * c.kn);
  c.kt = 8.0 * p.effective_shear_modulus * sr;
  c.mu = p.friction;
  return c;
}

struct ContactForce {
  Vec3 force;           // on the body whose normal is n
  Vec3 n_cross_ft;      // n × F_t (the torque is −(R − ξ/2) times this)
  double normal = 0.0;  // F_n ≥ 0
  bool sliding = false;
};

// n: unit normal pointing from the partner to this body; xi > 0: overlap; vrel: velocity of
// this body's contact point relative to the partner's; shear: the contact's spring (in/out).
// friction = false skips the whole tangential part (μ = 0 scenes pay nothing for it).
// damping_in_spring: truncate as LAMMPS's GRANULAR package does, storing the damping part in the
// spring too (for cross-validation against it; not the default, see above).
inline ContactForce hertz_mindlin(const ContactConstants& c, const Vec3& n, double xi,
                                  const Vec3& vrel, double dt, bool friction, Vec3& shear,
                                  bool damping_in_spring = false) {
  ContactForce out;
  const double r = std::sqrt(xi);  // ξ^{1/2}
  const double q = std::sqrt(r);   // ξ^{1/4}
  const double vn = dot(vrel, n);  // ξ̇ = −vn
  const double fn = c.kn * xi * r - c.eta * q * vn;
  out.normal = fn > 0.0 ? fn : 0.0;
  out.force = n * out.normal;
  if (!friction) return out;

  const Vec3 vt = vrel - n * vn;
  // Rotate the spring into the current tangent plane, keeping its length.
  const double sn = dot(shear, n);
  if (sn != 0.0) {
    // Projecting out the normal part shortens s from |s|² to |s|² − sn²; restore the length.
    // The normal turns by ~1e-4 rad per step, so ε = sn²/|s|² is ~1e-8 and the series
    // 1/√(1 − ε) = 1 + ε/2 + 3ε²/8 is exact to rounding; the square root is used otherwise.
    // A spring with no length left in the tangent plane (|s|² − sn² below 1e-20 |s|², that is
    // within rounding of 0: a head-on contact whose only "slip" was rounding along n) has no
    // direction to keep and is dropped, where the rescaling would multiply 0 by ∞.
    const double before = norm2(shear);
    const double left = before - sn * sn;
    shear -= n * sn;
    const double eps = sn * sn / before;
    shear *= left > 1e-20 * before
                 ? (eps < 1e-4 ? 1.0 + eps * (0.5 + 0.375 * eps) : std::sqrt(before / left))
                 : 0.0;
  }
  shear += vt * dt;
  const double kt = c.kt * r;
  const double damp = c.eta * q;
  Vec3 ft = -(shear * kt) - vt * damp;
  const double ft2 = norm2(ft);
  const double limit = c.mu * out.normal;
  if (ft2 > limit * limit) {
    ft *= ft2 > 0.0 ? limit / std::sqrt(ft2) : 0.0;
    shear = (damping_in_spring ? ft + vt * damp : ft) * (-1.0 / kt);
    out.sliding = true;
  }
  out.force += ft;
  out.n_cross_ft = cross(n, ft);
  return out;
}

// Elastic energy stored in a contact (normal Hertz plus the tangential spring).
inline double contact_energy(const ContactConstants& c, double xi, const Vec3& shear) {
  const double r = std::sqrt(xi);
  return 0.4 * c.kn * xi * xi * r + 0.5 * c.kt * r * norm2(shear);
}

}  // namespace gi::dem
