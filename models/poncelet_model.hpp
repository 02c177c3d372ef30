#pragma once
// The generalised Poncelet law for a projectile in a granular bed,
//
//     m z'' = m g - f(z) - h(z) z'|z'|,
//
// z and v = z' positive downward, z = 0 at first contact (Tiwari et al., PRE 90, 062202,
// eq. (1)). A PonceletModel is plain validated data: the mass, gravity, and one h form and
// one f form chosen independently. Solvers (DepthSpaceSolver, CvodeIntegrator) take it by
// const reference.

#include <cmath>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "models/depth_resistance.hpp"
#include "models/velocity_drag.hpp"

namespace gi::models {

// The physical ranges the toolkit works in: wide (a grain of dust to a lander, a slow drop to a
// penetrator, a centrifuge's gravity) but bounded, so that every solve and every misfit stays
// finite and ends. Models, traces and the tools' options are checked against these.
struct PhysicalRange {
  double lower, upper;
  bool contains(double x) const { return x >= lower && x <= upper; }
};
inline constexpr PhysicalRange kMassRange{1e-9, 1e6};    // projectile mass, kg
inline constexpr PhysicalRange kGravityRange{0.0, 1e4};  // m/s^2
inline constexpr PhysicalRange kSpeedRange{0.0, 1e4};    // impact speed and |v|, m/s
// "in [1e-09, 1e+06] kg"
std::string describe(PhysicalRange range, std::string_view unit);

struct PonceletModel {
  double mass = 0.0;      // kg, in kMassRange
  double gravity = 9.81;  // m/s^2, in kGravityRange
  std::unique_ptr<VelocityDrag> h;
  std::unique_ptr<DepthResistance> f;

  PonceletModel() = default;
  PonceletModel(double mass, double gravity, std::unique_ptr<VelocityDrag> h,
                std::unique_ptr<DepthResistance> f);
  PonceletModel(const PonceletModel& other);
  PonceletModel& operator=(const PonceletModel& other);
  PonceletModel(PonceletModel&&) noexcept = default;
  PonceletModel& operator=(PonceletModel&&) noexcept = default;

  // Every violation, "mass = -1: must be > 0 (kg)", "h.h1 = ...", ...; empty when valid.
  std::vector<std::string> validate() const;

  // Total resisting force f(z) + h v|v| (N) with h taken in the given region.
  double drag_force(double z, double v, int region) const {
    return f->force(z) + h->coefficient(region) * v * std::abs(v);
  }
  // "h: two-regime (h1 = ..., ...); f: linear (k = ...)".
  std::string describe() const;

  // The form that holds a qualified parameter name ("h.h1", "f.k", as validate() and the
  // fitter name them), or nullptr when the name has neither prefix or its form lacks the key.
  // The key itself is name.substr(2).
  const ParametricForm* form_of(std::string_view name) const;
  ParametricForm* form_of(std::string_view name) {
    return const_cast<ParametricForm*>(std::as_const(*this).form_of(name));
  }
};

// Why a solution ended.
enum class ImpactEnd {
  stopped,      // v reached 0: the projectile is at rest at depth d
  depth_limit,  // reached the user's z_max while still moving
  time_limit,   // reached the user's t_max while still moving
};
const char* to_string(ImpactEnd end);

// Bounds that end a model which never stops; always finite, so no solver can hang.
struct SolveLimits {
  double max_depth = 10.0;  // z_max, m
  double max_time = 100.0;  // t_max, s
  std::vector<std::string> validate() const;
};

struct ImpactResult {
  double depth = 0.0;        // final depth d (m), or the depth at the limit
  double time = 0.0;         // stopping time t_stop (s), or the time at the limit
  double final_speed = 0.0;  // 0 when stopped, m/s
  ImpactEnd end = ImpactEnd::stopped;
  // Regime switches crossed (two-regime h): time (s) and speed (m/s) at each boundary.
  std::vector<double> switch_times;
  std::vector<double> switch_speeds;
  long steps = 0;        // solver steps (CVODE) or root iterations (depth space)
  long evaluations = 0;  // right-hand-side or integrand evaluations
  bool stopped() const { return end == ImpactEnd::stopped; }
};

}  // namespace gi::models
