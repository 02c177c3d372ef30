#pragma once
// f(z): the depth-dependent resistance of the Poncelet law, in newtons, z >= 0 in metres.
//
// A form is a resistance, not a spring: it acts only while the projectile moves down and
// holds it once it has stopped. Every form satisfies f(0) = 0, f >= 0 and is
// non-decreasing in z (the property tests check this over the registry).
//
// How to add a form: write a class deriving from DepthResistance in models/forms/
// (parameters as ParameterSpec rows, force(), force_slope(), limit_force(), clone(),
// and decayed_integral() if it has a closed form), then add one line to
// models/form_registry.cpp. Neither solver changes.

#include <memory>

#include "models/parametric_form.hpp"

namespace gi::models {

class DepthResistance : public ParametricForm {
 public:
  virtual double force(double z) const = 0;        // f(z), N
  virtual double force_slope(double z) const = 0;  // df/dz, N/m
  // sup over z >= 0 of f: +inf for unbounded forms. A projectile of weight m g can only
  // come to rest where f >= m g.
  virtual double limit_force() const = 0;
  // I(a, z0, z1) = ∫_{z0}^{z1} exp(-a (z1 - s)) f(s) ds  [N·m], a >= 0 in 1/m, 0 <= z0 <= z1.
  // The depth-space solver's one question to a form. The default is
  // decayed_integral_by_quadrature; forms with a closed form override it.
  virtual double decayed_integral(double a, double z0, double z1) const;
  // Adaptive Gauss–Kronrod quadrature of I, the reference the closed forms are tested against.
  double decayed_integral_by_quadrature(double a, double z0, double z1) const;
  virtual std::unique_ptr<DepthResistance> clone() const = 0;

 protected:
  using ParametricForm::ParametricForm;
};

}  // namespace gi::models
