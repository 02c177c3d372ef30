#include "models/vector_math.hpp"

#include <cmath>

#if defined(GI_HAVE_LIBMVEC)
#include <emmintrin.h>

// glibc's vector ABI names (x86_64 libmvec): two doubles per call, SSE2.
extern "C" __m128d _ZGVbN2v_erf(__m128d);
extern "C" __m128d _ZGVbN2v_erfc(__m128d);

namespace gi::models::vmath::detail {
// vector_math_avx2.cpp, compiled for AVX2 and called only where the CPU has it.
void erf_avx2(const double* x, double* y, std::size_t n);
void erfc_avx2(const double* x, double* y, std::size_t n);
}  // namespace gi::models::vmath::detail
#endif

namespace gi::models::vmath {

namespace {

#if defined(GI_HAVE_LIBMVEC)
bool has_avx2() {
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return avx2;
}

// Two at a time; an odd last element goes through the same vector function (its other lane a
// copy), so every element of every call takes the same path.
template <__m128d (*Fn)(__m128d)>
void sse2(const double* x, double* y, std::size_t n) {
  std::size_t i = 0;
  for (; i + 2 <= n; i += 2) _mm_storeu_pd(y + i, Fn(_mm_loadu_pd(x + i)));
  if (i < n) y[i] = _mm_cvtsd_f64(Fn(_mm_set1_pd(x[i])));
}
#endif

// The AVX2 kernel where the CPU has it, else SSE2's, else the scalar function one by one.
void apply(bool is_erf, const double* x, double* y, std::size_t n) {
#if defined(GI_HAVE_LIBMVEC)
  if (has_avx2()) return is_erf ? detail::erf_avx2(x, y, n) : detail::erfc_avx2(x, y, n);
  return is_erf ? sse2<_ZGVbN2v_erf>(x, y, n) : sse2<_ZGVbN2v_erfc>(x, y, n);
#else
  for (std::size_t i = 0; i < n; ++i) y[i] = is_erf ? std::erf(x[i]) : std::erfc(x[i]);
#endif
}
}  // namespace

void erf(const double* x, double* y, std::size_t n) {
  apply(true, x, y, n);
}
void erfc(const double* x, double* y, std::size_t n) {
  apply(false, x, y, n);
}

const char* path() {
#if defined(GI_HAVE_LIBMVEC)
  return has_avx2() ? "avx2" : "sse2";
#else
  return "scalar";
#endif
}

}  // namespace gi::models::vmath
