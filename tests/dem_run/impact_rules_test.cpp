// The stop rules of an impact as pure functions of its trace: the rest test (below the
// threshold while touching, for the hold time), the halt (the first such sample) and the end of
// a halted ball that never comes to rest (after_halt).
#include <gtest/gtest.h>

#include <cmath>

#include "src/dem_run/impact.hpp"

namespace gi::dem_run {
namespace {

// A trace sampled every 1 ms: speed v[k], contacts c[k], depth 10 k mm.
ImpactResult trace(std::vector<double> v, std::vector<double> contacts) {
  ImpactResult r;
  for (std::size_t k = 0; k < v.size(); ++k) {
    r.t.push_back(1e-3 * static_cast<double>(k));
    r.z.push_back(1e-2 * static_cast<double>(k));
  }
  r.v = std::move(v);
  r.contacts = std::move(contacts);
  return r;
}

TEST(ImpactRules, TheHaltIsTheFirstSampleBelowTheThresholdWhileTouching) {
  // Below at 2 ms but in free flight (a bounce apex: no contact), then touching and below at
  // 4 ms, then lifted faster than the threshold (as a relaxing bed lifts a halted ball).
  ImpactResult r = trace({3.0, 1.0, 0.001, 0.5, 0.002, -0.01, -0.02}, {1, 1, 0, 2, 2, 2, 2});
  set_halt(r, 0.005);
  EXPECT_DOUBLE_EQ(r.t_halt, 4e-3);
  EXPECT_DOUBLE_EQ(r.depth_halt, 4e-2);
}

TEST(ImpactRules, AnImpactThatNeverFallsBelowTheThresholdHasNoHalt) {
  ImpactResult r = trace({3.0, 2.0, 1.0}, {1, 1, 1});
  set_halt(r, 0.5);
  EXPECT_LT(r.t_halt, 0.0);
}

TEST(ImpactRules, RestNeedsTheSpeedBelowTheThresholdForTheHoldTime) {
  // Below from 2 ms, above again at 4 ms, below from 5 ms: at rest at 8 ms with a 3 ms hold, and
  // t_stop (below_since) is 5 ms, later than the halt at 2 ms.
  const std::vector<double> v = {3.0, 1.0, 0.001, 0.002, 0.3, 0.001, 0.001, 0.0, 0.0, 0.0};
  double below_since = -1.0;
  std::size_t at_rest = v.size();
  for (std::size_t k = 0; k < v.size(); ++k)
    if (rest_reached(1e-3 * static_cast<double>(k), v[k], 1, 0.005, 3e-3, below_since)) {
      at_rest = k;
      break;
    }
  EXPECT_EQ(at_rest, 8u);
  EXPECT_DOUBLE_EQ(below_since, 5e-3);
  ImpactResult r = trace(v, std::vector<double>(v.size(), 1.0));
  set_halt(r, 0.005);
  EXPECT_DOUBLE_EQ(r.t_halt, 2e-3);
}

TEST(ImpactRules, AHaltedBallThatIsLiftedEndsAfterHaltAfterItsHalt) {
  // The trace of the first test: halted at 4 ms, then lifted. With after_halt = 1.5 ms the run
  // ends at the first sample 1.5 ms or more after the halt (6 ms), not before.
  const ImpactResult r =
      trace({3.0, 1.0, 0.001, 0.5, 0.002, -0.01, -0.02, -0.02}, {1, 1, 0, 2, 2, 2, 2, 2});
  RunSpec run;
  run.hold = 1e-3, run.after_halt = 1.5e-3;
  double t_halt = -1.0, below_since = -1.0;
  std::size_t end = r.t.size();
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    const std::string verdict =
        end_reached(r.t[k], std::abs(r.v[k]), r.contacts[k], 0.005, run, below_since, t_halt);
    ASSERT_NE(verdict, "rest") << k;
    if (verdict == "halted") {
      end = k;
      break;
    }
  }
  EXPECT_EQ(end, 6u);
  EXPECT_DOUBLE_EQ(t_halt, 4e-3);
  // The same trace with after_halt off runs on to its end.
  run.after_halt = 0.0, t_halt = -1.0, below_since = -1.0;
  for (std::size_t k = 0; k < r.t.size(); ++k)
    EXPECT_EQ(end_reached(r.t[k], std::abs(r.v[k]), r.contacts[k], 0.005, run, below_since, t_halt),
              "")
        << k;
}

TEST(ImpactRules, AfterHaltZeroNeverEndsARunAndNoHaltNeverExpires) {
  EXPECT_FALSE(halt_expired(1.0, 0.1, 0.0));   // off
  EXPECT_FALSE(halt_expired(1.0, -1.0, 0.5));  // not halted
  EXPECT_FALSE(halt_expired(0.5, 0.1, 0.5));   // 0.4 s after the halt, 0.5 s allowed
  EXPECT_TRUE(halt_expired(0.6, 0.1, 0.5));
}

}  // namespace
}  // namespace gi::dem_run
