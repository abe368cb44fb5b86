// Closed forms of the reduced 1-D game; see include/covgame/game/reduced_game.h and
// docs/derivations.md (section 6) for the derivations.
#include "covgame/game/reduced_game.h"

#include <array>
#include <boost/math/tools/roots.hpp>
#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace covgame {
namespace {

// Masses below this are treated as "the Gaussian does not reach [a, b]": the
// centroids c^p = (\int x phi)/m and c^s are then 0/0. 1e-300 leaves a margin
// of ~1e7 above the smallest normal double, so the quotients stay normal.
constexpr double kMinimumMass = 1e-300;

// Orders of interval moments needed by the game: 0..4 (H_ss and dc^s/ds use
// \int z^4 psi, nothing needs more).
constexpr int kGameMomentCount = kMaxIntervalMomentOrder + 1;

void RequireFinite(double value, const char* name) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument(std::string("reduced game: ") + name + " must be finite");
  }
}

void ValidateGame(double a, double b, double sigma, double k_p, double k_s) {
  RequireFinite(a, "a");
  RequireFinite(b, "b");
  RequireFinite(sigma, "sigma");
  RequireFinite(k_p, "k_p");
  RequireFinite(k_s, "k_s");
  if (!(a < b)) throw std::invalid_argument("reduced game: need a < b for the domain [a, b]");
  if (!(sigma > 0.0)) throw std::invalid_argument("reduced game: need sigma > 0");
  if (!(k_p > 0.0) || !(k_s > 0.0)) {
    throw std::invalid_argument("reduced game: need gains k_p > 0 and k_s > 0");
  }
}

// Moments of w = sigma z + d (w = x - p when z = (x - s)/sigma, d = s - p)
// from the z-moments I_0..I_j by the binomial theorem.
struct ShiftedMoments {
  std::array<double, kGameMomentCount> w{};  // M_j = \int w^j psi dz
};

ShiftedMoments ShiftMoments(const std::array<double, kGameMomentCount>& z_moment,
                            double sigma,
                            double d) {
  ShiftedMoments out;
  // Pascal's triangle rows 0..4.
  constexpr std::array<std::array<double, kGameMomentCount>, kGameMomentCount> kBinomial = {{
      {1, 0, 0, 0, 0},
      {1, 1, 0, 0, 0},
      {1, 2, 1, 0, 0},
      {1, 3, 3, 1, 0},
      {1, 4, 6, 4, 1},
  }};
  for (int j = 0; j < kGameMomentCount; ++j) {
    double sum = 0.0;
    for (int i = 0; i <= j; ++i) {
      sum += kBinomial[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)] *
             std::pow(sigma, i) * std::pow(d, j - i) * z_moment[static_cast<std::size_t>(i)];
    }
    out.w[static_cast<std::size_t>(j)] = sum;
  }
  return out;
}

}  // namespace

double MidpointHessianSS(double epsilon) {
  return TruncatedNormalMoment(4, epsilon) - TruncatedNormalMoment(2, epsilon);
}

double EpsilonCritical() {
  static const double epsilon_c = [] {
    // H_ss decreases on (0, 1) from H_ss(0) = 0 and increases on (1, inf) to 2,
    // so [1, 2] brackets the unique positive root: H_ss(1) = -0.19, H_ss(2) = 0.61.
    constexpr double kLower = 1.0;
    constexpr double kUpper = 2.0;
    // Stop when the bracket is 4 ulp wide (relative 1e-15 < the 1e-14 asked).
    const boost::math::tools::eps_tolerance<double> tolerance(std::numeric_limits<double>::digits -
                                                              2);
    constexpr std::uintmax_t kMaxIterations = 100;
    std::uintmax_t iterations = kMaxIterations;
    const auto [lo, hi] = boost::math::tools::toms748_solve(
        [](double e) { return MidpointHessianSS(e); }, kLower, kUpper, tolerance, iterations);
    if (iterations >= kMaxIterations) {
      throw std::logic_error("EpsilonCritical: TOMS 748 did not converge");
    }
    return 0.5 * (lo + hi);
  }();
  return epsilon_c;
}

ReducedGameMidpoint AnalyzeReducedGame(double a, double b, double sigma, double k_p, double k_s) {
  ValidateGame(a, b, sigma, k_p, k_s);
  ReducedGameMidpoint out;
  const double e = (b - a) / (2.0 * sigma);
  out.epsilon = e;
  out.mu0 = TruncatedNormalMoment(0, e);
  out.mu2 = TruncatedNormalMoment(2, e);
  out.mu4 = TruncatedNormalMoment(4, e);
  out.epsilon_c = EpsilonCritical();
  out.gamma = k_p / k_s;
  const double h_ss = out.mu4 - out.mu2;
  out.gamma_hopf = h_ss / out.mu2;

  out.hessian << 2.0 * out.mu0, -2.0 * out.mu2, -2.0 * out.mu2, h_ss;
  // N(epsilon) = epsilon^2 mu0 - 2 mu2 = \int (epsilon^2 - 2 z^2) psi > 0; it
  // equals mu0 (epsilon^2 - 2) + 4 epsilon psi (eq. detJrewrite's numerator)
  // but this form cancels by at most a factor 3 (at epsilon -> 0).
  const double numerator = e * e * out.mu0 - 2.0 * out.mu2;
  const double e_psi = e * StandardNormalDensity(e);
  out.det_hessian = -4.0 * e_psi * numerator;
  out.det_factor = 2.0 * e_psi * numerator / (out.mu0 * out.mu2);

  out.jacobian << -k_p, k_p * out.mu2 / out.mu0, -2.0 * k_s, k_s * out.gamma_hopf;
  out.trace = k_s * (out.gamma_hopf - out.gamma);
  out.det = k_p * k_s * out.det_factor;
  out.local_nash = out.hessian(0, 0) > 0.0 && h_ss < 0.0;
  if (out.gamma_hopf > 0.0) {
    out.hopf_angular_frequency = k_s * std::sqrt(out.gamma_hopf * out.det_factor);
  }
  return out;
}

ReducedGameEvaluation EvaluateReducedGame(
    double a, double b, double sigma, double k_p, double k_s, double p, double s) {
  ValidateGame(a, b, sigma, k_p, k_s);
  RequireFinite(p, "p");
  RequireFinite(s, "s");

  // z = (x - s)/sigma maps [a, b] to [alpha, beta] and phi dx to psi dz.
  const double alpha = (a - s) / sigma;
  const double beta = (b - s) / sigma;
  std::array<double, kGameMomentCount> z_moment{};
  for (int k = 0; k < kGameMomentCount; ++k) {
    z_moment[static_cast<std::size_t>(k)] = StandardNormalIntervalMoment(k, alpha, beta);
  }
  const double i0 = z_moment[0], i1 = z_moment[1], i2 = z_moment[2], i3 = z_moment[3],
               i4 = z_moment[4];
  if (!(i0 > kMinimumMass)) {
    throw std::domain_error(
        "EvaluateReducedGame: the Gaussian mass in [a, b] underflows (s is too many sigma "
        "outside the domain); centroids are undefined");
  }
  const double d = s - p;  // x - p = sigma z + d
  const ShiftedMoments moments = ShiftMoments(z_moment, sigma, d);
  const double m1 = moments.w[1], m2 = moments.w[2], m3 = moments.w[3], m4 = moments.w[4];

  ReducedGameEvaluation out;
  out.mass = i0;
  out.centroid_p = s + sigma * i1 / i0;
  out.mass_hat = m2;
  out.H = m2;
  out.centroid_s = p + m3 / m2;

  // H_s = (1/sigma^2) \int (x-p)^2 (x-s) phi dx = (1/sigma) \int w^2 z psi dz.
  const double w2_z = sigma * sigma * i3 + 2.0 * sigma * d * i2 + d * d * i1;
  out.gradient << -2.0 * m1, w2_z / sigma;
  out.field << k_p * (out.centroid_p - p), k_s * (out.centroid_s - s);

  const double mean_z = i1 / i0;
  out.dcp_dp = 0.0;                        // c^p depends on s only
  out.dcp_ds = i2 / i0 - mean_z * mean_z;  // Var_phi(x) / sigma^2
  const double mean_w_hat = m3 / m2;
  out.dcs_ds = (m4 / m2 - mean_w_hat * mean_w_hat) / (sigma * sigma);
  out.dcs_dp = 2.0 * (m1 * m3 - m2 * m2) / (m2 * m2);

  out.jacobian << -k_p, k_p * out.dcp_ds, k_s * out.dcs_dp, k_s * (out.dcs_ds - 1.0);

  // H_ps = -(2/sigma) \int w z psi dz;
  // H_ss = (1/sigma^2) \int w^2 (z^2 - 1) psi dz.
  const double h_pp = 2.0 * i0;
  const double h_ps = -2.0 * (sigma * i2 + d * i1) / sigma;
  const double h_ss =
      (sigma * sigma * (i4 - i2) + 2.0 * sigma * d * (i3 - i1) + d * d * (i2 - i0)) /
      (sigma * sigma);
  out.hessian << h_pp, h_ps, h_ps, h_ss;
  return out;
}

ReducedDelayCrossings ReducedGameDelayCrossings(
    double a, double b, double sigma, double k_p, double k_s, int count) {
  if (count < 1) {
    throw std::invalid_argument("ReducedGameDelayCrossings: count must be >= 1, got " +
                                std::to_string(count));
  }
  const ReducedGameMidpoint midpoint = AnalyzeReducedGame(a, b, sigma, k_p, k_s);
  ReducedDelayCrossings out;
  out.gamma = midpoint.gamma;
  out.delta = midpoint.gamma_hopf;
  out.coupling = 2.0 * midpoint.mu2 / midpoint.mu0;
  out.stable_without_delay = midpoint.trace < 0.0 && midpoint.det > 0.0;
  const double delta = out.delta;
  const double D = out.coupling;
  if (std::abs(delta) < D) {
    // u^2 + B u + C = 0 with C < 0: the positive root -2C / (B + sqrt(B^2 - 4C)),
    // free of the cancellation in (-B + sqrt(B^2 - 4C)) / 2.
    const double kp2 = k_p * k_p;
    const double ksd = k_s * delta;
    const double B = kp2 + ksd * ksd;
    const double C = kp2 * k_s * k_s * (delta - D) * (delta + D);
    const double u = -2.0 * C / (B + std::sqrt(B * B - 4.0 * C));
    const double omega = std::sqrt(u);
    const double scale = k_p * k_s * D;
    const double cosine = (u + k_p * ksd) / scale;
    const double sine = omega * (k_p - ksd) / scale;
    const double two_pi = 2.0 * std::acos(-1.0);
    double theta = std::atan2(sine, cosine);
    if (theta < 0.0) theta += two_pi;
    out.omega = omega;
    out.theta = theta;
    for (int n = 0; n < count; ++n) out.tau.push_back((theta + two_pi * n) / omega);
  }
  if (!out.stable_without_delay) {
    out.critical_delay = 0.0;
  } else if (out.omega) {
    out.critical_delay = out.tau.front();
  } else {
    out.critical_delay = std::numeric_limits<double>::infinity();
  }
  return out;
}

int ReducedGameUnstableRoots(const ReducedDelayCrossings& crossings, double tau) {
  int roots = crossings.stable_without_delay ? 0 : 2;
  if (!crossings.omega) return roots;
  const double period = 2.0 * std::acos(-1.0) / *crossings.omega;
  // tau_n < tau  <=>  n < (tau - tau_0) / period.
  const double tau_0 = crossings.theta / *crossings.omega;
  if (tau > tau_0) roots += 2 * static_cast<int>(std::ceil((tau - tau_0) / period));
  return roots;
}

std::complex<double> ReducedGameCharacteristic(const ReducedGameMidpoint& midpoint,
                                               double k_p,
                                               double k_s,
                                               double tau,
                                               std::complex<double> lambda,
                                               std::complex<double>* derivative) {
  const double delta = midpoint.gamma_hopf;
  const double coupling = k_p * k_s * 2.0 * midpoint.mu2 / midpoint.mu0;
  const std::complex<double> e = std::exp(-lambda * tau);
  if (derivative != nullptr) {
    *derivative = 2.0 * lambda + k_p - k_s * delta - tau * coupling * e;
  }
  return (lambda + k_p) * (lambda - k_s * delta) + coupling * e;
}

}  // namespace covgame
