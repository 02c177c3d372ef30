// Materials and the pair constants of the Hertz–Mindlin law derived from them.
//
// A material is what the scene gives per kind of sphere or wall: density, Young's modulus E,
// Poisson ratio ν, Coulomb friction μ and normal restitution e. A pair of materials (a, b) has
//   1/E* = (1 − νa²)/Ea + (1 − νb²)/Eb,      1/G* = 2(2 − νa)(1 + νa)/Ea + 2(2 − νb)(1 + νb)/Eb,
// (G = E/(2(1 + ν)), so 1/G* = (2 − νa)/Ga + (2 − νb)/Gb), μ and e of the pair (by default the
// mean of the two materials' values; set_pair overrides), and the damping coefficient α(e) of
// the Tsuji form (see contact_law.hpp), solved once per pair so that a binary collision
// rebounds with exactly e at any speed.
#pragma once

#include <string>
#include <vector>

namespace gi::dem {

// The ranges are those of real grains and projectiles (a soft gel to diamond), wide but bounded
// so that the time step and the damping stay finite: material_problems() checks them.
struct Material {
  std::string name;
  double density = 0.0;         // kg/m^3, [1, 1e5]
  double youngs_modulus = 0.0;  // Pa, [1e3, 1e13]
  double poisson_ratio = 0.0;   // (−1, 0.5)
  double friction = 0.0;        // Coulomb μ, [0, 10]
  double restitution = 1.0;     // e, [0.01, 1]
};

// One property out of its range: the key ("density"), its value and what is expected.
struct MaterialProblem {
  std::string key;
  double value;
  std::string expected;
};
// Every property of `m` out of its range; empty when the material is physical. The one check
// of a material: the scene reader reports these against its keys, MaterialTable throws on them.
std::vector<MaterialProblem> material_problems(const Material& m);

// Damping coefficient α of F_d = α √(m* k_n) ξ^{1/4} ξ̇ that gives restitution e for a Hertz
// collision with the normal force clamped at zero (no attraction). α(1) = 0. Solves the
// dimensionless equation x'' = −x^{3/2} − α x^{1/4} x' (x(0) = 0, x'(0) = 1) by bisection.
double tsuji_damping_coefficient(double restitution);
// The restitution the same dimensionless collision gives for a damping coefficient α.
double tsuji_restitution(double alpha);

struct PairMaterial {
  double effective_modulus = 0.0;        // E*
  double effective_shear_modulus = 0.0;  // G*
  double friction = 0.0;                 // μ of the pair
  double restitution = 1.0;              // e of the pair
  double damping = 0.0;                  // α(e)
};

class MaterialTable {
 public:
  explicit MaterialTable(std::vector<Material> materials);

  // Overrides the pair's μ and e (both orders).
  void set_pair(int a, int b, double friction, double restitution);

  const PairMaterial& pair(int a, int b) const { return pairs_[a * count() + b]; }
  const Material& material(int a) const { return materials_[a]; }
  const std::vector<Material>& materials() const { return materials_; }
  int count() const { return static_cast<int>(materials_.size()); }
  // True when some pair has μ > 0: the tangential law is needed at all.
  bool any_friction() const;

 private:
  std::vector<Material> materials_;
  std::vector<PairMaterial> pairs_;
};

}  // namespace gi::dem
