#pragma once
// Scaling laws: a model calibrated for one projectile carried to another (another diameter D,
// density rho_p, or grain friction mu), without a new DEM study.
//
// A law says how three scales change from the calibrated impact to the new one: the drag
// coefficient h (S_h), the depth resistance's force (S_F) and its lengths (S_L). A form's
// parameters change by their units: kg/m by S_h, N by S_F, N/m^n by S_F / S_L^n, m by S_L; the
// mass by (rho_p'/rho_p)(D'/D)^3.
//
//  * katsuragi-durian, as Tiwari et al. (PRE 90, 062202, 2014) cite Katsuragi & Durian (Nature
//    Phys. 3, 420, 2007): h ∝ (m mu / D)(rho_g / rho_p) and k ∝ (1/mu)(rho_p/rho_g)^{1/2} m g / D,
//    lengths ∝ D. So h/m ∝ 1/D and f/m depends on mu and the densities only: at one speed the
//    depth grows as D.
//  * uehara: the similarity z -> lambda z, t -> lambda t at the same v0, with lambda from
//    Uehara's law d ∝ mu^{-1} (rho_p/rho_g)^{1/2} D^{2/3} (Uehara et al., PRL 90, 194301,
//    2003): h/m and f/m scale by 1/lambda, lengths by lambda, so the depth of an impact where
//    gravity is negligible scales as Uehara's does (D^{2/3}).
//  * fitted: per parameter p ∝ D^{x_p}, the exponents fitted (least squares in log p against
//    log D) to models of the same family calibrated at two or more diameters (same grains and
//    projectile density); sizes only.

#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "models/parameter_covariance.hpp"
#include "models/poncelet_model.hpp"

namespace gi::models {

// The volume of a sphere of diameter d (m^3): a projectile's density is its mass over this.
inline double sphere_volume(double d) {
  return std::numbers::pi * d * d * d / 6.0;
}

// What a law needs of an impact: the projectile and the grains.
struct ImpactSetup {
  double diameter = 0.0;            // D, m
  double projectile_density = 0.0;  // rho_p, kg/m^3
  double grain_density = 0.0;       // rho_g, kg/m^3 (only its ratio enters)
  double grain_friction = 0.0;      // mu (only its ratio enters)
  std::vector<std::string> validate() const;
};

struct ScaleFactors {
  double h = 1.0, force = 1.0, length = 1.0;  // S_h, S_F, S_L
};

struct ScalingLaw {
  std::string_view name, reference, formula;
  ScaleFactors (*factors)(const ImpactSetup& from, const ImpactSetup& to);
};
// katsuragi-durian, uehara (the fitted law is fit_size_law).
std::span<const ScalingLaw> scaling_laws();
const ScalingLaw* find_scaling_law(std::string_view name);  // nullptr when unknown

// A model carried from `from` to `to` by the factors, with its covariance (nullptr: none)
// scaled alike (each parameter times its constant factor). Throws std::invalid_argument for a
// parameter whose unit the law cannot scale.
struct Transferred {
  PonceletModel model;
  std::optional<ParameterCovariance> covariance;
};
Transferred transfer(const PonceletModel& model, const ParameterCovariance* covariance,
                     const ImpactSetup& from, const ImpactSetup& to, const ScaleFactors& factors);

// The fitted law: models of one family calibrated at two or more diameters (with their
// covariances, or nullptr), each parameter p ∝ D^{x_p} by least squares in log p; the model at
// `diameter` with its propagated covariance (the calibrations taken as independent) and the
// exponents. Throws std::invalid_argument for models of different families, fewer than two
// distinct diameters, or a parameter that is not positive in every model.
struct SizeLawFit {
  Transferred result;
  std::vector<std::string> names;  // "h.h1", ...
  std::vector<double> exponents;   // x_p
};
SizeLawFit fit_size_law(std::span<const PonceletModel> models,
                        std::span<const ParameterCovariance* const> covariances,
                        std::span<const double> diameters, double diameter);

}  // namespace gi::models
