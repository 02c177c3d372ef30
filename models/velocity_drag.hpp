#pragma once
// h(z): the coefficient of the inertial drag h(z) v|v| of the Poncelet law, in kg/m.
//
// An h form is piecewise constant over depth regions [start(i), start(i+1)), region 0
// starting at z = 0. The boundaries are genuine discontinuities: both solvers stop
// there (CVODE through a root function and a restart, the depth-space solver by
// splitting its integrals), so no solver ever steps across one.
//
// How to add a form: derive from VelocityDrag in models/forms/, give its parameters as
// ParameterSpec rows and its regions, and add one line to models/form_registry.cpp.

#include <memory>

#include "models/parametric_form.hpp"

namespace gi::models {

class VelocityDrag : public ParametricForm {
 public:
  virtual int region_count() const = 0;
  // Depth (m) at which region i begins; region_start(0) == 0, increasing with i.
  virtual double region_start(int region) const = 0;
  // h in region i, kg/m.
  virtual double coefficient(int region) const = 0;
  virtual std::unique_ptr<VelocityDrag> clone() const = 0;

  // The region containing depth z (a boundary belongs to the deeper region).
  int region_at(double z) const;
  double at(double z) const { return coefficient(region_at(z)); }

 protected:
  using ParametricForm::ParametricForm;
};

}  // namespace gi::models
