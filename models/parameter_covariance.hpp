#pragma once
// What a calibration knows about its model's errors, kept with the model so that predictions can
// carry error bars: the covariance of the fitted parameters (the statistical error) and the
// out-of-sample error of the form (the error of the law itself, which no σ of a parameter
// contains).

#include <string>
#include <vector>

namespace gi::models {

// Names are the model's own parameters: "h." or "f." and the form's key ("h.h1", "f.k");
// parameters not listed are taken as exact. Units SI, as the model's.
struct ParameterCovariance {
  std::vector<std::string> names;
  std::vector<double> matrix;  // names.size()² values, row-major
  double at(std::size_t i, std::size_t j) const { return matrix[i * names.size() + j]; }
};

// The relative error of a form's predictions for impacts its calibration did not see: rms over
// the calibration's traces of |predicted / measured - 1|, each trace left out of the fit in turn
// (fitting/form_error.hpp). 1-σ-like, relative to the predicted value.
struct FormError {
  double depth = 0.0, t_stop = 0.0;  // relative
  std::size_t traces = 0;            // how many left-out predictions
};

}  // namespace gi::models
