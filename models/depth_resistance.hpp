#pragma once
// f(z): the depth-dependent resistance of the Poncelet law, in newtons, z >= 0 in metres.
//
// A form is a resistance, not a spring: it acts only while the projectile moves down and
// holds it once it has stopped. Every form satisfies f(0) = 0, f >= 0 and is
// non-decreasing in z (the property tests check this over the registry).
//
// How to add a form: write a class deriving from DepthResistance in models/forms/
// (parameters as ParameterSpec rows, force(), force_slope(), limit_force(), clone(),
// and integrate_decayed() if it has a closed form, integrate_decayed_many() if its special
// functions are cheaper over arrays), then add one line to
// models/form_registry.cpp. Neither solver changes.

#include <memory>
#include <span>

#include "models/exponential_moments.hpp"
#include "models/parametric_form.hpp"

namespace gi::models {

// Which end of [z0, z1] a caller holds fixed over a run of integrate_decayed calls (the
// depth-space solver: the region's start going forward, the stop going back). A form may then
// arrange its closed form around that end (the exponential form factors e^{-aL} out of it); the
// value stays a pure function of the arguments, the hint included.
enum class FixedEnd { none, lower, upper };

class DepthResistance : public ParametricForm {
 public:
  virtual double force(double z) const = 0;        // f(z), N
  virtual double force_slope(double z) const = 0;  // df/dz, N/m
  // sup over z >= 0 of f: +inf for unbounded forms. A projectile of weight m g can only
  // come to rest where f >= m g.
  virtual double limit_force() const = 0;
  // I(a, z0, z1) = ∫_{z0}^{z1} exp(-a (z1 - s)) f(s) ds  [N·m], a >= 0 in 1/m, 0 <= z0 <= z1.
  double decayed_integral(double a, double z0, double z1) const {
    return integrate_decayed(a, z0, z1, decay(a, z1 - z0), FixedEnd::none);
  }
  // The same with k = decay(a, z1 - z0) given: the depth-space solver has it at every u(z), and
  // a closed form that needs e^{-aΔ} or ∫_0^Δ e^{-ar} dr takes them from it (the exponential
  // form). The default is decayed_integral_by_quadrature; forms with a closed form override it.
  virtual double integrate_decayed(double a, double z0, double z1, Decay k, FixedEnd fixed) const;
  // The same at several points sharing a and the fixed end: out[i] = I(a, z0[i], z1[i]) with
  // k[i] = decay(a, z1[i] - z0[i]); all four spans of one length. The default calls
  // integrate_decayed point by point (the same bits); a form may evaluate its special functions
  // for all points at once (the exponential form, through vmath), within a few ulps of the
  // point-by-point values. The depth-space solver passes the quadrature's nodes through it.
  virtual void integrate_decayed_many(double a, std::span<const double> z0,
                                      std::span<const double> z1, std::span<const Decay> k,
                                      FixedEnd fixed, std::span<double> out) const;
  // Adaptive Gauss–Kronrod quadrature of I, the reference the closed forms are tested against.
  double decayed_integral_by_quadrature(double a, double z0, double z1) const;
  virtual std::unique_ptr<DepthResistance> clone() const = 0;

 protected:
  using ParametricForm::ParametricForm;
};

}  // namespace gi::models
