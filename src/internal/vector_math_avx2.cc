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
// masked load and store, so that every element is computed by the same
// vector function whatever its position (vector_math.h, "Determinism"). The
// masked lanes read 0, which is in every function's domain, and are never
// stored. The masks for a tail of 1, 2 or 3 elements (all bits set = used):
alignas(32) constexpr long long kTailMasks[3][4] = {{-1, 0, 0, 0}, {-1, -1, 0, 0}, {-1, -1, -1, 0}};

template <__m256d (*f)(__m256d)>
void Apply(const double* x, double* y, std::size_t n) {
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) _mm256_storeu_pd(y + k, f(_mm256_loadu_pd(x + k)));
  if (k == n) return;
  // The tail by a masked load (unused lanes read as 0, whatever lies beyond
  // x + n) and a masked store: each value depends on its argument only.
  const __m256i mask = _mm256_load_si256(reinterpret_cast<const __m256i*>(kTailMasks[n - k - 1]));
  _mm256_maskstore_pd(y + k, mask, f(_mm256_maskload_pd(x + k, mask)));
}

}  // namespace

void ExpBatchAvx2(const double* x, double* y, std::size_t n) { Apply<_ZGVdN4v_exp>(x, y, n); }
void ErfBatchAvx2(const double* x, double* y, std::size_t n) { Apply<_ZGVdN4v_erf>(x, y, n); }
void ErfcBatchAvx2(const double* x, double* y, std::size_t n) { Apply<_ZGVdN4v_erfc>(x, y, n); }

}  // namespace covgame::internal

#endif  // COVGAME_HAVE_LIBMVEC
