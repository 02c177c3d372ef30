#pragma once
// An impact trace: the projectile's depth, speed and resisting force against time, as dem_run
// writes it and poncelet_fit reads it. SI units; z and v positive downward, z = 0 at first
// contact, F the force the bed exerts on the projectile (positive when it resists).
// Plain data: readers in src/io/ fill it, check_trace() says what is wrong with it.

#include <string>
#include <vector>

namespace gi::fitting {

struct Trace {
  std::string source;              // file name, for messages
  double mass = 0.0;               // projectile mass, kg
  double v0 = 0.0;                 // impact speed at z = 0, m/s
  double gravity = 9.81;           // m/s^2
  double diameter = 0.0;           // projectile diameter, m (0: not given; scaling laws need it)
  std::vector<double> t, z, v, F;  // v and F may be empty

  bool has_speed() const { return !v.empty(); }
  bool has_force() const { return !F.empty(); }
  std::size_t size() const { return t.size(); }
  double max_depth() const;
  double duration() const { return t.empty() ? 0.0 : t.back(); }
};

// One thing wrong with a trace; row is 1-based over the samples (0: not about a row).
struct TraceProblem {
  std::size_t row = 0;
  std::string column;  // "t", "z", "mass", ...
  double value = 0.0;
  std::string expected;
};

// Every check a fit relies on: mass, v0 and g in their physical ranges, equal column lengths,
// values finite and within physical bounds, strictly increasing time, a projectile that goes
// down, and at least `min_rows` samples before it comes to rest. Empty when usable.
std::vector<TraceProblem> check_trace(const Trace& trace, std::size_t min_rows);

// At most `count` samples, evenly spaced in index, always keeping the first and the last.
Trace subsample(const Trace& trace, std::size_t count);

// Index of the first sample at which the projectile has come to rest (speed, from the v column
// or else from dz/dt, at or below rest_fraction × v0), or size() when it never does.
std::size_t rest_index(const Trace& trace, double rest_fraction = 1e-3);
// d(values)/dt at each sample by central differences (one-sided at the ends).
std::vector<double> time_derivative(const Trace& trace, const std::vector<double>& values);
// The speed at each sample: the v column, or dz/dt by central differences without one.
std::vector<double> speed_or_derivative(const Trace& trace);
// At most `count` samples for a coarse search: nine tenths spread evenly over the motion (up
// to rest_index), a tenth over the rest after it, so that a long rest does not starve the
// motion of samples. Keeps the first and the last sample.
Trace subsample_motion(const Trace& trace, std::size_t count);
// Means over consecutive windows of `window` samples (the time averaging of the paper's force
// analysis). Columns that are empty stay empty.
Trace block_average(const Trace& trace, std::size_t window);

}  // namespace gi::fitting
