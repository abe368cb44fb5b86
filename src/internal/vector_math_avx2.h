// The AVX2 bodies of the batched special functions (vector_math.h), in a
// file of their own that is compiled with -mavx2 -mfma: they may only be
// called once the CPU is known to have both (vector_math.cc checks).
#pragma once

#include <cstddef>

namespace covgame::internal {

#if defined(COVGAME_HAVE_LIBMVEC)
void ExpBatchAvx2(const double* x, double* y, std::size_t n);
void ErfBatchAvx2(const double* x, double* y, std::size_t n);
void ErfcBatchAvx2(const double* x, double* y, std::size_t n);
#endif

}  // namespace covgame::internal
