#include "internal/vector_math.h"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "internal/vector_math_avx2.h"

namespace covgame::internal {
namespace {

bool DetectVectorMath() {
#if defined(COVGAME_HAVE_LIBMVEC)
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

MathPath InitialPath() {
  if (!DetectVectorMath()) return MathPath::kScalar;
  const char* scalar = std::getenv("COVGAME_SCALAR_MATH");
  if (scalar != nullptr && std::strcmp(scalar, "1") == 0) return MathPath::kScalar;
  return MathPath::kVector;
}

std::atomic<MathPath>& PathSetting() {
  static std::atomic<MathPath> path{InitialPath()};
  return path;
}

bool UseVector() {
#if defined(COVGAME_HAVE_LIBMVEC)
  return PathSetting().load(std::memory_order_relaxed) == MathPath::kVector;
#else
  return false;
#endif
}

}  // namespace

MathPath ActiveMathPath() { return PathSetting().load(std::memory_order_relaxed); }

bool VectorMathAvailable() {
  static const bool available = DetectVectorMath();
  return available;
}

const char* ToString(MathPath path) { return path == MathPath::kVector ? "vector" : "scalar"; }

bool SetMathPathForTesting(MathPath path) {
  if (path == MathPath::kVector && !VectorMathAvailable()) {
    PathSetting().store(MathPath::kScalar);
    return false;
  }
  PathSetting().store(path);
  return true;
}

void ExpBatch(const double* x, double* y, std::size_t n) {
#if defined(COVGAME_HAVE_LIBMVEC)
  if (UseVector()) return ExpBatchAvx2(x, y, n);
#endif
  for (std::size_t k = 0; k < n; ++k) y[k] = std::exp(x[k]);
}

void ErfBatch(const double* x, double* y, std::size_t n) {
#if defined(COVGAME_HAVE_LIBMVEC)
  if (UseVector()) return ErfBatchAvx2(x, y, n);
#endif
  for (std::size_t k = 0; k < n; ++k) y[k] = std::erf(x[k]);
}

void ErfcBatch(const double* x, double* y, std::size_t n) {
#if defined(COVGAME_HAVE_LIBMVEC)
  if (UseVector()) return ErfcBatchAvx2(x, y, n);
#endif
  for (std::size_t k = 0; k < n; ++k) y[k] = std::erfc(x[k]);
}

}  // namespace covgame::internal
