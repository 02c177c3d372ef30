#pragma once
// The covariance of a model's fitted parameters: what a calibration knows about how well its
// parameters are determined, kept with the model so that predictions can carry error bars.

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

}  // namespace gi::models
