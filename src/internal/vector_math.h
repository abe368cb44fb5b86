// Batched special functions for the engine's inner loops: exp, erf and erfc
// over arrays, so that the quadrature nodes of a panel or the vertices of a
// cell are evaluated together.
//
// Two paths give the same functions:
//  - the vector path: glibc's libmvec AVX2 variants (4 lanes), chosen at run
//    time when the CPU has AVX2 and FMA and the build has libmvec
//    (CMake option COVGAME_VECTOR_MATH, on by default where available);
//  - the scalar path: std::exp, std::erf, std::erfc, element by element.
//
// Accuracy. Every error bound of the engine (moments to 1e-12 relative) is
// derived for function values with relative error below 1e-15; both paths
// meet it with 4 ulp (8.9e-16), the accuracy libmvec documents for its
// vector variants. Measured (tests/internal/vector_math_test.cc, random
// arguments over the ranges the engine uses, against long double): scalar
// exp 0.50, erf 0.89, erfc 2.44 ulp; vector exp 2.77, erf 1.71, erfc 1.63.
// So the paths agree to ~1e-15 relative, not bit for bit.
//
// Determinism. Each element's value depends on its argument and the path
// only, never on its position in the batch or on the batch's length (the
// vector path pads the last lanes), so results stay bitwise identical for
// any thread count and any split of the work.
//
// The path is fixed at start-up: the vector path where available, unless
// the environment sets COVGAME_SCALAR_MATH=1. SetMathPathForTesting switches
// it (tests run the accuracy suites on both).
#pragma once

#include <cstddef>

namespace covgame::internal {

enum class MathPath { kScalar, kVector };

// The path in use, and whether the vector path is available at all (built
// with libmvec and running on a CPU with AVX2 and FMA).
MathPath ActiveMathPath();
bool VectorMathAvailable();
const char* ToString(MathPath path);

// Selects the path for the whole process (not thread-safe against
// concurrent evaluations; tests call it between evaluations). Selecting
// kVector where it is not available keeps kScalar and returns false.
bool SetMathPathForTesting(MathPath path);

// y[k] = f(x[k]) for 0 <= k < n. x and y may be the same array (in place);
// otherwise they must not overlap.
void ExpBatch(const double* x, double* y, std::size_t n);
void ErfBatch(const double* x, double* y, std::size_t n);
void ErfcBatch(const double* x, double* y, std::size_t n);

}  // namespace covgame::internal
