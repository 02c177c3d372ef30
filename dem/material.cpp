#include "dem/material.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gi::dem {

std::vector<MaterialProblem> material_problems(const Material& m) {
  std::vector<MaterialProblem> out;
  auto in = [&](const char* key, double x, double lower, double upper, const char* expected) {
    if (!(x >= lower && x <= upper)) out.push_back({key, x, expected});
  };
  in("density", m.density, 1.0, 1e5, "expected a density in [1, 1e5] kg/m^3");
  in("youngs_modulus", m.youngs_modulus, 1e3, 1e13, "expected a Young's modulus in [1e3, 1e13] Pa");
  if (!(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5))
    out.push_back({"poisson_ratio", m.poisson_ratio, "expected a Poisson ratio in (-1, 0.5)"});
  in("friction", m.friction, 0.0, 10.0, "expected a friction coefficient in [0, 10]");
  in("restitution", m.restitution, 0.01, 1.0, "expected a restitution coefficient in [0.01, 1]");
  return out;
}

namespace {

// Acceleration of the dimensionless collision, clamped so the contact never pulls.
double accel(double x, double v, double alpha) {
  if (x <= 0.0) return 0.0;
  const double r = std::sqrt(x);
  return -std::max(0.0, x * r + alpha * std::sqrt(r) * v);
}

}  // namespace

double tsuji_restitution(double alpha) {
  // Classical RK4 with h = 1e-4 over a contact lasting about 3 time units (the x^{1/4}
  // singularity at first contact costs accuracy only in the first few steps).
  const double h = 1e-4;
  double x = 0.0, v = 1.0;
  for (int n = 0; n < 400000; ++n) {
    const double k1x = v, k1v = accel(x, v, alpha);
    const double k2x = v + 0.5 * h * k1v, k2v = accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v, alpha);
    const double k3x = v + 0.5 * h * k2v, k3v = accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v, alpha);
    const double k4x = v + h * k3v, k4v = accel(x + h * k3x, v + h * k3v, alpha);
    const double xn = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    const double vn = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    if (n > 0 && xn <= 0.0) {
      // Interpolate the speed at the crossing x = 0 (the force there is ~0, so v is smooth).
      const double s = x / (x - xn);
      return -(v + s * (vn - v));
    }
    x = xn, v = vn;
  }
  return 0.0;
}

double tsuji_damping_coefficient(double restitution) {
  if (!(restitution > 0.0 && restitution <= 1.0))
    throw std::invalid_argument("tsuji_damping_coefficient: restitution must lie in (0, 1]");
  if (restitution == 1.0) return 0.0;
  double lo = 0.0, hi = 1.0;
  while (tsuji_restitution(hi) > restitution) {
    hi *= 2.0;
    if (hi > 1e4) throw std::invalid_argument("tsuji_damping_coefficient: restitution too small");
  }
  for (int it = 0; it < 60 && hi - lo > 1e-12 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (tsuji_restitution(mid) > restitution)
      lo = mid;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

MaterialTable::MaterialTable(std::vector<Material> materials) : materials_(std::move(materials)) {
  const int n = count();
  pairs_.resize(static_cast<std::size_t>(n * n));
  for (int a = 0; a < n; ++a) {
    const auto problems = material_problems(materials_[a]);
    if (!problems.empty())
      throw std::invalid_argument("material '" + materials_[a].name + "': " + problems[0].key +
                                  ": " + problems[0].expected);
  }
  for (int a = 0; a < n; ++a)
    for (int b = a; b < n; ++b) {
      const Material& ma = materials_[a];
      const Material& mb = materials_[b];
      PairMaterial p;
      p.effective_modulus = 1.0 / ((1.0 - ma.poisson_ratio * ma.poisson_ratio) / ma.youngs_modulus +
                                   (1.0 - mb.poisson_ratio * mb.poisson_ratio) / mb.youngs_modulus);
      p.effective_shear_modulus =
          1.0 / (2.0 * (2.0 - ma.poisson_ratio) * (1.0 + ma.poisson_ratio) / ma.youngs_modulus +
                 2.0 * (2.0 - mb.poisson_ratio) * (1.0 + mb.poisson_ratio) / mb.youngs_modulus);
      pairs_[a * n + b] = p;
      set_pair(a, b, 0.5 * (ma.friction + mb.friction), 0.5 * (ma.restitution + mb.restitution));
    }
}

void MaterialTable::set_pair(int a, int b, double friction, double restitution) {
  const int n = count();
  if (a < 0 || b < 0 || a >= n || b >= n)
    throw std::out_of_range("MaterialTable::set_pair: no such material");
  if (!(friction >= 0.0))
    throw std::invalid_argument("MaterialTable::set_pair: friction must be >= 0");
  PairMaterial& p = pairs_[a * n + b];
  p.friction = friction;
  p.restitution = restitution;
  p.damping = tsuji_damping_coefficient(restitution);
  pairs_[b * n + a] = p;
}

bool MaterialTable::any_friction() const {
  return std::any_of(pairs_.begin(), pairs_.end(),
                     [](const PairMaterial& p) { return p.friction > 0.0; });
}

}  // namespace gi::dem
