// Standard normal moments over an interval; see
// include/covgame/integrals/interval_moments.h.
#include "covgame/integrals/interval_moments.h"

#include <array>
#include <boost/math/policies/policy.hpp>
#include <boost/math/special_functions/gamma.hpp>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <stdexcept>
#include <string>

namespace covgame {
namespace {

// C_k = \int_0^\infty z^k psi(z) dz = 2^{k/2} Gamma((k+1)/2) / (2 sqrt(pi)), so
// that \int_0^t z^k psi = C_k P((k+1)/2, t^2/2). Exact values:
// even k: (k-1)!!/2; odd k = 2n-1: 2^{n-1} (n-1)! / sqrt(2 pi).
constexpr double kInvSqrt2Pi = 0.5 * std::numbers::inv_sqrtpi * std::numbers::sqrt2;
constexpr std::array<double, kMaxIntervalMomentOrder + 1> kHalfLineMoment = {
    0.5, kInvSqrt2Pi, 0.5, 2.0 * kInvSqrt2Pi, 1.5};

// (k-1)!! for even k = 0, 2, 4, 6, 8: the full-line moments E[Z^k].
constexpr std::array<double, 5> kEvenFullLineMoment = {1.0, 1.0, 3.0, 15.0, 105.0};

// These closed forms are cheap (a few calls per reduced-game query), so
// they keep Boost's long-double evaluation for double arguments, which the
// library otherwise turns off (CMakeLists.txt): the 1-D checks compare
// cancelling determinant forms at a few ulp.
using Promote = boost::math::policies::policy<boost::math::policies::promote_double<true>>;
double GammaP(double a, double x) { return boost::math::gamma_p(a, x, Promote()); }
double GammaQ(double a, double x) { return boost::math::gamma_q(a, x, Promote()); }

// \int_alpha^beta z^k psi(z) dz for 0 <= alpha <= beta (header comment).
double NonNegativeIntervalMoment(int k, double alpha, double beta) {
  const double shape = 0.5 * (k + 1);
  const double x_alpha = 0.5 * alpha * alpha;
  const double x_beta = 0.5 * beta * beta;
  const double p_beta = GammaP(shape, x_beta);
  const double q_alpha = GammaQ(shape, x_alpha);
  const double normalized =
      (p_beta <= q_alpha) ? p_beta - GammaP(shape, x_alpha) : q_alpha - GammaQ(shape, x_beta);
  return kHalfLineMoment[static_cast<std::size_t>(k)] * normalized;
}

// \int_0^t z^k psi(z) dz for t >= 0.
double HalfIntervalMoment(int k, double t) {
  return kHalfLineMoment[static_cast<std::size_t>(k)] * GammaP(0.5 * (k + 1), 0.5 * t * t);
}

// I_k for alpha <= beta.
double IntervalMoment(int k, double alpha, double beta) {
  const double parity = (k % 2 == 0) ? 1.0 : -1.0;  // (-z)^k = parity z^k
  if (alpha >= 0.0) return NonNegativeIntervalMoment(k, alpha, beta);
  if (beta <= 0.0) return parity * NonNegativeIntervalMoment(k, -beta, -alpha);
  return HalfIntervalMoment(k, beta) + parity * HalfIntervalMoment(k, -alpha);
}

}  // namespace

double StandardNormalDensity(double z) { return kInvSqrt2Pi * std::exp(-0.5 * z * z); }

double TruncatedNormalMoment(int k, double epsilon) {
  if (k < 0 || k > kMaxTruncatedMomentOrder) {
    throw std::invalid_argument("TruncatedNormalMoment: order k must be in [0, " +
                                std::to_string(kMaxTruncatedMomentOrder) + "], got " +
                                std::to_string(k));
  }
  if (!std::isfinite(epsilon) || epsilon < 0.0) {
    throw std::invalid_argument("TruncatedNormalMoment: epsilon must be finite and >= 0");
  }
  if (k % 2 == 1) return 0.0;  // odd integrand on a symmetric interval
  return kEvenFullLineMoment[static_cast<std::size_t>(k / 2)] *
         GammaP(0.5 * (k + 1), 0.5 * epsilon * epsilon);
}

double StandardNormalIntervalMoment(int k, double alpha, double beta) {
  if (k < 0 || k > kMaxIntervalMomentOrder) {
    throw std::invalid_argument("StandardNormalIntervalMoment: order k must be in [0, " +
                                std::to_string(kMaxIntervalMomentOrder) + "], got " +
                                std::to_string(k));
  }
  if (!(alpha <= beta) || !std::isfinite(alpha) || !std::isfinite(beta)) {
    throw std::invalid_argument("StandardNormalIntervalMoment: need finite alpha <= beta");
  }
  return IntervalMoment(k, alpha, beta);
}

}  // namespace covgame
