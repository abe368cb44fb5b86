// Standard normal moments over an interval
// (include/covgame/integrals/interval_moments.h) against 100-digit
// antiderivatives, an algorithm independent of the incomplete gamma functions
// the library uses.
#include "covgame/integrals/interval_moments.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <boost/math/constants/constants.hpp>
#include <boost/math/special_functions/erf.hpp>
#include <boost/multiprecision/cpp_bin_float.hpp>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace covgame {
namespace {

using Big = boost::multiprecision::cpp_bin_float_100;

// Boost's incomplete gamma is accurate to a few ulp; 1e-14 (~45 ulp) leaves
// room for the difference and the product with C_k, and a wrong term shows
// at 1e-3 or worse. The difference loses log10(minuend / result) digits
// more (Tolerance below), as the header documents.
constexpr double kReference = 1e-14;

// Antiderivatives F_k with F_k' = z^k psi(z), by integration by parts, in
// the form that vanishes at +infinity (upper = true) or at -infinity:
//   F_0 = -Q, F_1 = -psi, F_2 = -Q - z psi, F_3 = -(z^2 + 2) psi,
//   F_4 = -3 Q - (z^3 + 3 z) psi,
// with Q(z) = erfc(z / sqrt 2) / 2 for the upper form and Q = -Phi(z) =
// -erfc(-z / sqrt 2) / 2 for the lower one (the two differ by a constant).
// Tails are then small numbers, not 1 minus a small number, so 100 digits
// hold every interval's difference with room to spare.
Big Antiderivative(int k, const Big& z, bool upper) {
  const Big psi = exp(-z * z / 2) / sqrt(2 * boost::math::constants::pi<Big>());
  const Big q = upper ? Big(boost::math::erfc(z / sqrt(Big(2))) / 2)
                      : Big(-boost::math::erfc(-z / sqrt(Big(2))) / 2);
  switch (k) {
    case 0:
      return -q;
    case 1:
      return -psi;
    case 2:
      return -q - z * psi;
    case 3:
      return -(z * z + 2) * psi;
    default:
      return -3 * q - (z * z * z + 3 * z) * psi;
  }
}

// The reference I_k and the minuend of the library's one-signed difference,
// \int_alpha^inf z^k psi for alpha >= 0 (or the mirror for beta <= 0), 0 for
// an interval that contains 0 (two half intervals, no cancellation).
struct Reference {
  double value;
  double minuend;
};

Reference ReferenceMoment(int k, double alpha, double beta) {
  const bool upper = alpha >= 0.0;
  const Big value = Antiderivative(k, Big(beta), upper) - Antiderivative(k, Big(alpha), upper);
  double minuend = 0.0;
  if (alpha >= 0.0) minuend = static_cast<double>(abs(Antiderivative(k, Big(alpha), true)));
  if (beta <= 0.0) minuend = static_cast<double>(abs(Antiderivative(k, Big(beta), false)));
  return {static_cast<double>(value), minuend};
}

// The documented accuracy: kReference relative, times minuend / |I_k| where
// the difference of incomplete gamma functions cancels (an interval much
// narrower than its distance from 0 and the scale 1 of psi).
double Tolerance(const Reference& reference) {
  const double cancellation = std::max(1.0, reference.minuend / std::abs(reference.value));
  return kReference * cancellation * std::abs(reference.value);
}

TEST(StandardNormalIntervalMoment, MatchesHundredDigitAntiderivatives) {
  const std::pair<double, double> intervals[] = {{-1.0, 2.0},
                                                 {0.0, 0.5},
                                                 {-3.0, -2.5},
                                                 {1e-6, 2e-6},
                                                 {-2e-6, 1e-6},
                                                 {8.0, 9.0},
                                                 {-12.0, -10.0},
                                                 {20.0, 20.5},
                                                 {37.0, 38.0},
                                                 {-0.3, 40.0},
                                                 {-40.0, 40.0},
                                                 {5.0, 5.0 + 1e-9}};
  for (const auto& [alpha, beta] : intervals) {
    for (int k = 0; k <= kMaxIntervalMomentOrder; ++k) {
      const Reference expected = ReferenceMoment(k, alpha, beta);
      const double actual = StandardNormalIntervalMoment(k, alpha, beta);
      EXPECT_NEAR(actual, expected.value, Tolerance(expected))
          << "k = " << k << " on [" << alpha << ", " << beta << "]";
    }
  }
}

TEST(StandardNormalIntervalMoment, TailIntervalsKeepFullRelativeAccuracy) {
  // Far in a tail the P/Q choice keeps the minuend ~ the result: no loss.
  for (const auto& [alpha, beta] :
       {std::pair{8.0, 9.0}, std::pair{20.0, 20.5}, std::pair{-38.0, -37.0}}) {
    for (int k = 0; k <= kMaxIntervalMomentOrder; ++k) {
      const Reference expected = ReferenceMoment(k, alpha, beta);
      ASSERT_LT(expected.minuend, 1.01 * std::abs(expected.value)) << k;
      EXPECT_NEAR(StandardNormalIntervalMoment(k, alpha, beta),
                  expected.value,
                  kReference * std::abs(expected.value))
          << "k = " << k << " on [" << alpha << ", " << beta << "]";
    }
  }
}

TEST(StandardNormalIntervalMoment, SymmetricIntervalsGiveTheTruncatedMoments) {
  for (double epsilon : {0.01, 1.37, 6.0}) {
    for (int k = 0; k <= kMaxIntervalMomentOrder; ++k) {
      EXPECT_NEAR(StandardNormalIntervalMoment(k, -epsilon, epsilon),
                  TruncatedNormalMoment(k, epsilon),
                  kReference * TruncatedNormalMoment(k & ~1, epsilon))
          << k;
    }
  }
}

TEST(StandardNormalIntervalMoment, RejectsBadInput) {
  EXPECT_THROW(StandardNormalIntervalMoment(-1, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(StandardNormalIntervalMoment(kMaxIntervalMomentOrder + 1, 0.0, 1.0),
               std::invalid_argument);
  EXPECT_THROW(StandardNormalIntervalMoment(0, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(StandardNormalIntervalMoment(0, std::nan(""), 1.0), std::invalid_argument);
  EXPECT_THROW(StandardNormalIntervalMoment(0, 0.0, INFINITY), std::invalid_argument);
}

}  // namespace
}  // namespace covgame
