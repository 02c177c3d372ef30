// The array erf and erfc (models/vector_math.hpp) against the scalar std::erf and std::erfc,
// over the whole range the exponential form uses (its arguments reach ±30 and beyond), at every
// array length up to a few vector widths: each element within a few ulps, and nothing written
// past the end.

#include "models/vector_math.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <string_view>
#include <vector>

namespace gi::models {
namespace {

// Arguments from -30 to 30, denser near 0 where erf changes fastest, plus the special points.
std::vector<double> arguments() {
  std::vector<double> x{0.0,  -0.0,  1e-300, -1e-300, 1e-8, 0.5,  0.84375,
                        1.25, 2.857, 6.0,    26.5,    27.3, 100.0};
  for (double t = -30.0; t <= 30.0; t += 0.0137) x.push_back(t);
  for (double t = 1e-6; t < 2.0; t *= 1.37) x.push_back(-t), x.push_back(t);
  return x;
}

// |a - b| within `ulps` units in the last place of b (subnormal and zero results by an
// absolute floor).
void expect_ulps(double a, double b, double ulps, double x, std::string_view fn) {
  const double ulp = std::max(std::abs(b) * std::numeric_limits<double>::epsilon(),
                              std::numeric_limits<double>::denorm_min());
  EXPECT_LE(std::abs(a - b), ulps * ulp) << fn << "(" << x << "): " << a << " against " << b;
}

// With libmvec the path follows the CPU: AVX2 (with FMA) where it has them, else SSE2.
TEST(VectorMath, PathFollowsTheCpu) {
  const std::string_view path = vmath::path();
  std::cout << "vmath path on this machine: " << path << "\n";
  ASSERT_TRUE(path == "avx2" || path == "sse2" || path == "scalar") << path;
#if defined(__x86_64__)
  if (path != "scalar") {
    const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    EXPECT_EQ(path, avx2 ? "avx2" : "sse2");
  }
#endif
}

TEST(VectorMath, ErfAndErfcWithinFourUlpsOfTheScalarFunctions) {
  const auto x = arguments();
  std::vector<double> erf(x.size()), erfc(x.size());
  vmath::erf(x.data(), erf.data(), x.size());
  vmath::erfc(x.data(), erfc.data(), x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    ASSERT_TRUE(std::isfinite(erf[i]) && std::isfinite(erfc[i])) << x[i];
    // glibc documents both within 4 ulps of the correctly rounded result: 8 between them.
    expect_ulps(erf[i], std::erf(x[i]), 8.0, x[i], "erf");
    expect_ulps(erfc[i], std::erfc(x[i]), 8.0, x[i], "erfc");
  }
}

// Lengths 0 to 9 cover empty, odd tails and several full vectors on every path; the element at
// n must stay untouched, and an element's value must not depend on the call it came in.
TEST(VectorMath, EveryLengthWritesExactlyItsElementsWithTheSameValues) {
  const std::vector<double> x{0.3, -1.7, 2.2, 0.0, 5.5, -0.01, 1.1, 3.9, -4.4, 0.77};
  std::vector<double> erf_all(x.size()), erfc_all(x.size());
  vmath::erf(x.data(), erf_all.data(), x.size());
  vmath::erfc(x.data(), erfc_all.data(), x.size());
  for (std::size_t n = 0; n < x.size(); ++n) {
    std::vector<double> erf(x.size(), -7.0), erfc(x.size(), -7.0);
    vmath::erf(x.data(), erf.data(), n);
    vmath::erfc(x.data(), erfc.data(), n);
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(erf[i], erf_all[i]) << "n=" << n << " i=" << i;
      EXPECT_EQ(erfc[i], erfc_all[i]) << "n=" << n << " i=" << i;
    }
    EXPECT_EQ(erf[n], -7.0) << "n=" << n;
    EXPECT_EQ(erfc[n], -7.0) << "n=" << n;
  }
}

}  // namespace
}  // namespace gi::models
