// Compiled with -mavx2 -mfma (models/CMakeLists.txt) and called only on CPUs that have both
// (vector_math.cpp checks). Nothing else lives here: no inline function or template of another
// header may be instantiated in this file, or the linker could pick its AVX2 copy for every
// caller.
#include <immintrin.h>

#include <cstddef>

extern "C" __m256d _ZGVdN4v_erf(__m256d);
extern "C" __m256d _ZGVdN4v_erfc(__m256d);

namespace gi::models::vmath::detail {

namespace {
// Four at a time; a short tail goes through the same vector function, padded with copies of
// its last element, so every element takes the same path.
template <__m256d (*Fn)(__m256d)>
void avx2(const double* x, double* y, std::size_t n) {
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) _mm256_storeu_pd(y + i, Fn(_mm256_loadu_pd(x + i)));
  if (i == n) return;
  double in[4], out[4];
  for (std::size_t j = 0; j < 4; ++j) in[j] = x[i + (i + j < n ? j : n - 1 - i)];
  _mm256_storeu_pd(out, Fn(_mm256_loadu_pd(in)));
  for (std::size_t j = 0; i + j < n; ++j) y[i + j] = out[j];
}
}  // namespace

void erf_avx2(const double* x, double* y, std::size_t n) {
  avx2<_ZGVdN4v_erf>(x, y, n);
}
void erfc_avx2(const double* x, double* y, std::size_t n) {
  avx2<_ZGVdN4v_erfc>(x, y, n);
}

}  // namespace gi::models::vmath::detail
