#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "fitting/trace.hpp"

using gi::fitting::check_trace;
using gi::fitting::Trace;

namespace {
Trace good() {
  Trace t;
  t.mass = 0.05;
  t.v0 = 2.0;
  t.t = {0.0, 0.001, 0.002, 0.003};
  t.z = {0.0, 0.002, 0.0035, 0.0045};
  return t;
}
}  // namespace

TEST(Trace, AGoodTraceHasNoProblems) {
  EXPECT_TRUE(check_trace(good(), 3).empty());
}

TEST(Trace, ProblemsNameTheRowAndColumn) {
  auto t = good();
  t.t[2] = 0.001;  // not increasing
  auto p = check_trace(t, 3);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].row, 3u);
  EXPECT_EQ(p[0].column, "t");

  t = good();
  t.z[1] = std::numeric_limits<double>::quiet_NaN();
  p = check_trace(t, 3);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].row, 2u);
  EXPECT_EQ(p[0].column, "z");

  t = good();
  t.mass = -1.0;
  p = check_trace(t, 3);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].column, "mass");

  EXPECT_FALSE(check_trace(good(), 5).empty());  // fewer rows than needed
}

TEST(Trace, BlockAverageAndSubsampleKeepTheEnds) {
  auto t = good();
  const auto s = gi::fitting::subsample(t, 2);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.t.front(), 0.0);
  EXPECT_EQ(s.t.back(), 0.003);
  const auto a = gi::fitting::block_average(t, 2);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_DOUBLE_EQ(a.z[0], 0.001);
  EXPECT_DOUBLE_EQ(a.z[1], 0.004);
}
