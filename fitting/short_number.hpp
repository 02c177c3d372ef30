#pragma once
// x with `digits` significant digits, for the fitter's messages (warnings, the reasons a
// candidate is not supported).

#include <cstdio>
#include <string>

namespace gi::fitting {

inline std::string short_number(double x, int digits = 3) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

}  // namespace gi::fitting
