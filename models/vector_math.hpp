#pragma once
// erf and erfc over arrays, by glibc's vector math library (libmvec, part of libc6) where the
// build found it: four values per call on machines with AVX2, two with SSE2 (every x86-64),
// and std::erf / std::erfc one by one elsewhere. libmvec's functions are within 4 ulps of the
// correctly rounded value, as glibc's scalar ones are, but not always the same bits: a
// result is the same on every call on one machine, whatever the order or the thread, but may
// differ in its last bits from the scalar function and between machines with and without AVX2.
// The exact depth-space solver evaluates its quadrature nodes through these: with AVX2 an erfc
// takes 5-7x less time than std::erfc (models_bench, benchmarks.md).

#include <cstddef>

namespace gi::models::vmath {

// y[i] = erf(x[i]), i < n. (The access attributes tell the
// compiler that only the first n elements are read and written.)
[[gnu::access(read_only, 1, 3), gnu::access(write_only, 2, 3)]] void erf(const double* x, double* y,
                                                                         std::size_t n);
// y[i] = erfc(x[i]), i < n.
[[gnu::access(read_only, 1, 3), gnu::access(write_only, 2, 3)]] void erfc(const double* x,
                                                                          double* y, std::size_t n);
// Which path the calls take on this machine: "avx2", "sse2" or "scalar".
const char* path();

}  // namespace gi::models::vmath
