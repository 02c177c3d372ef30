#pragma once
// The registered h × f combinations as GoogleTest parameters, for the suites that run one test
// body over every form.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "models/form_registry.hpp"

namespace gi::testing {

struct Combination {
  std::string h, f;
};

inline std::vector<Combination> every_combination() {
  std::vector<Combination> out;
  for (auto h : models::velocity_drag_forms())
    for (auto f : models::depth_resistance_forms()) out.push_back({std::string(h), std::string(f)});
  return out;
}

// "two_regime_linear": a test name GoogleTest accepts.
inline std::string name_of(const ::testing::TestParamInfo<Combination>& info) {
  std::string s = info.param.h + "_" + info.param.f;
  for (char& c : s)
    if (c == '-') c = '_';
  return s;
}

}  // namespace gi::testing
