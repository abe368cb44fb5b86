#include "internal/vector_math_avx2.h"

#if defined(COVGAME_HAVE_LIBMVEC)

#include <immintrin.h>

// glibc's libmvec, AVX2 variants (vector function ABI: 'd' = AVX2, N4 = four
// lanes, v = one vector argument).
extern "C" {
__m256d _ZGVdN4v_exp(__m256d);
__m256d _ZGVdN4v_erf(__m256d);
__m256d _ZGVdN4v_erfc(__m256d);
}

namespace covgame::internal {
namespace {

// Applies f to four lanes at a time; the last 1-3 elements go through a
// padded copy, so that every element is computed by the same vector
// function whatever its position (vector_math.h, "Determinism"). The pad
// value 0 is in every function's domain.
template <__m256d (*f)(__m256d)>
void Apply(const double* x, double* y, std::size_t n) {
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) _mm256_storeu_pd(y + k, f(_mm256_loadu_pd(x + k)));
  if (k == n) return;
  alignas(32) double lanes[4] = {0.0, 0.0, 0.0, 0.0};
  for (std::size_t i = k; i < n; ++i) lanes[i - k] = x[i];
  _mm256_store_pd(lanes, f(_mm256_load_pd(lanes)));
  for (std::size_t i = k; i < n; ++i) y[i] = lanes[i - k];
}

}  // namespace

void ExpBatchAvx2(const double* x, double* y, std::size_t n) { Apply<_ZGVdN4v_exp>(x, y, n); }
void ErfBatchAvx2(const double* x, double* y, std::size_t n) { Apply<_ZGVdN4v_erf>(x, y, n); }
void ErfcBatchAvx2(const double* x, double* y, std::size_t n) { Apply<_ZGVdN4v_erfc>(x, y, n); }

}  // namespace covgame::internal

#endif  // COVGAME_HAVE_LIBMVEC
