#include "internal/vector_math.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace covgame::internal {
namespace {

// Restores the process's math path after a test that switches it.
class MathPathGuard {
 public:
  MathPathGuard() : saved_(ActiveMathPath()) {}
  ~MathPathGuard() { SetMathPathForTesting(saved_); }

 private:
  MathPath saved_;
};

using Batch = void (*)(const double*, double*, std::size_t);
using Reference = long double (*)(long double);

struct Case {
  const char* name;
  Batch batch;
  Reference reference;
  double lo, hi;  // the arguments the engine passes (see the comments below)
};

// exp: the engine takes exp of -d^2/2 and of -(tau^2 - lo^2)/2, so
// arguments in [-745, 0] (below -745 it underflows to 0), plus small
// positive ones; erf: standardised edge coordinates, saturated beyond |6|;
// erfc: tails from just left of the centre to where it underflows (27).
const Case kCases[] = {
    {"exp", ExpBatch, [](long double x) { return expl(x); }, -745.0, 5.0},
    {"erf", ErfBatch, [](long double x) { return erfl(x); }, -6.0, 6.0},
    {"erfc", ErfcBatch, [](long double x) { return erfcl(x); }, -3.0, 27.0},
};

// Largest error in ulps of the double nearest the reference, over results
// in the normal range (below it the ulp is that of DBL_MIN, not relative).
double MaxUlpError(const Case& c, std::size_t n, std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(c.lo, c.hi);
  std::vector<double> x(n), y(n);
  for (double& v : x) v = u(rng);
  c.batch(x.data(), y.data(), n);
  double worst = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const long double r = c.reference(x[k]);
    const double rd = static_cast<double>(r);
    if (std::fabs(rd) < DBL_MIN) continue;
    const double ulp = std::nextafter(std::fabs(rd), INFINITY) - std::fabs(rd);
    worst =
        std::max(worst, static_cast<double>(std::fabs(static_cast<long double>(y[k]) - r)) / ulp);
  }
  return worst;
}

// The bound is what the engine's error analysis assumes of a function value
// on either path (vector_math.h): 4 ulp, a relative error below 1e-15.
// Measured on 2^16 arguments each (printed): scalar exp 0.50, erf 0.89,
// erfc 2.44; vector exp 2.77, erf 1.71, erfc 1.63.
TEST(VectorMath, EachPathMeetsItsUlpBound) {
  MathPathGuard guard;
  for (const MathPath path : {MathPath::kScalar, MathPath::kVector}) {
    if (!SetMathPathForTesting(path)) continue;
    for (const Case& c : kCases) {
      const double ulps = MaxUlpError(c, 1 << 16, 1);
      std::printf("%s %s: max %.2f ulp\n", ToString(path), c.name, ulps);
      EXPECT_LE(ulps, 4.0) << c.name << " " << ToString(path);
    }
  }
}

// Every element's value is independent of its position and of the batch's
// length, so splitting work differently (threads, panels) cannot change a
// bit. Checked on every path for lengths 1..9 (all remainders mod 4) at
// every offset, in place too.
TEST(VectorMath, ValuesDoNotDependOnPositionOrLength) {
  MathPathGuard guard;
  const std::vector<double> x = {-0.5, -3.25, -700.0, 0.125, 1.0, -12.0, -0.0, 2.5, -40.0};
  for (const MathPath path : {MathPath::kScalar, MathPath::kVector}) {
    if (!SetMathPathForTesting(path)) continue;
    for (const Case& c : kCases) {
      std::vector<double> whole(x.size());
      c.batch(x.data(), whole.data(), x.size());
      for (std::size_t len = 1; len <= x.size(); ++len) {
        for (std::size_t off = 0; off + len <= x.size(); ++off) {
          std::vector<double> part(x.begin() + off, x.begin() + off + len);
          c.batch(part.data(), part.data(), len);  // in place
          for (std::size_t k = 0; k < len; ++k) {
            EXPECT_EQ(part[k], whole[off + k]) << c.name << " " << ToString(path);
          }
        }
      }
    }
  }
}

TEST(VectorMath, PathsAgreeToTheirCombinedBound) {
  MathPathGuard guard;
  if (!VectorMathAvailable()) GTEST_SKIP() << "no AVX2 libmvec on this machine or build";
  std::mt19937_64 rng(7);
  for (const Case& c : kCases) {
    std::uniform_real_distribution<double> u(c.lo, c.hi);
    std::vector<double> x(4096), scalar(x.size()), vector(x.size());
    for (double& v : x) v = u(rng);
    SetMathPathForTesting(MathPath::kScalar);
    c.batch(x.data(), scalar.data(), x.size());
    SetMathPathForTesting(MathPath::kVector);
    c.batch(x.data(), vector.data(), x.size());
    for (std::size_t k = 0; k < x.size(); ++k) {
      if (std::fabs(scalar[k]) < DBL_MIN) continue;
      // 1 + 4 ulp of the result, each ulp <= 2.2e-16 relative.
      EXPECT_LE(std::fabs(vector[k] - scalar[k]), 5 * DBL_EPSILON * std::fabs(scalar[k]))
          << c.name << " at " << x[k];
    }
  }
}

TEST(VectorMath, SelectingAnUnavailablePathKeepsScalar) {
  MathPathGuard guard;
  const bool ok = SetMathPathForTesting(MathPath::kVector);
  EXPECT_EQ(ok, VectorMathAvailable());
  EXPECT_EQ(ActiveMathPath(), ok ? MathPath::kVector : MathPath::kScalar);
}

}  // namespace
}  // namespace covgame::internal
