// Standard normal moments over an interval
// (include/covgame/integrals/interval_moments.h) against 100-digit
// antiderivatives, an algorithm independent of the incomplete gamma functions
// the library uses.
#include "covgame/integrals/interval_moments.h"

#include <gtest/gtest.h>

#include <boost/math/constants/constants.hpp>
#include <boost/math/special_functions/erf.hpp>
#include <boost/multiprecision/cpp_bin_float.hpp>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace covgame {
namespace {

using Big = boost::multiprecision::cpp_bin_float_100;

// Boost's incomplete gamma is accurate to a few ulp; the difference of two of
// them loses log10(minuend / result) digits, which the P/Q choice keeps
// below 1 here; 1e-14 (~45 ulp) leaves room for that and the product with
// C_k, and a wrong term shows at 1e-3 or worse.
constexpr double kReference = 1e-14;

// F_k with F_k' = z^k psi(z), by integration by parts:
// F_0 = Phi, F_1 = -psi, F_2 = Phi - z psi, F_3 = -(z^2 + 2) psi,
// F_4 = 3 Phi - (z^3 + 3 z) psi. Phi from erfc, so the tails keep their
// digits; 100 digits absorb the cancellation of F(beta) - F(alpha).
Big Antiderivative(int k, const Big& z) {
  const Big psi = exp(-z * z / 2) / sqrt(2 * boost::math::constants::pi<Big>());
  const Big phi = boost::math::erfc(-z / sqrt(Big(2))) / 2;
  switch (k) {
    case 0:
      return phi;
    case 1:
      return -psi;
    case 2:
      return phi - z * psi;
    case 3:
      return -(z * z + 2) * psi;
    default:
      return 3 * phi - (z * z * z + 3 * z) * psi;
  }
}

double Reference(int k, double alpha, double beta) {
  return static_cast<double>(Antiderivative(k, Big(beta)) - Antiderivative(k, Big(alpha)));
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
      const double expected = Reference(k, alpha, beta);
      const double actual = StandardNormalIntervalMoment(k, alpha, beta);
      EXPECT_NEAR(actual, expected, kReference * std::abs(expected))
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
