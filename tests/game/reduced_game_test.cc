// Tests of the reduced 1-D game (include/covgame/game/reduced_game.h). Every
// closed form is checked against a property that defines it: an independent
// high-precision or quadrature evaluation of the defining integral, a
// central finite difference of the quantity it differentiates, a root's sign
// change, or the behaviour of trajectories of the ODE it linearizes.
#include "covgame/game/reduced_game.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <boost/math/constants/constants.hpp>
#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <boost/math/special_functions/erf.hpp>
#include <boost/multiprecision/cpp_bin_float.hpp>
#include <cmath>
#include <complex>
#include <functional>
#include <random>
#include <stdexcept>
#include <vector>

namespace covgame {
namespace {

using Big = boost::multiprecision::cpp_bin_float_100;

// ---- tolerances -----------------------------------------------------------
// Closed form vs a 100-digit or quadrature reference: Boost's incomplete gamma
// is accurate to a few ulp; 1e-14 (~45 ulp) leaves room for the products with
// (k-1)!! and the final rounding without hiding a wrong formula (a wrong term
// shows up at 1e-3 or worse).
constexpr double kReference = 1e-14;
// Two closed-form paths that should agree to rounding (e.g. the general
// evaluation and the midpoint formulas): a few dozen ulp of the largest entry.
constexpr double kExact = 1e-12;
// Central differences with step h = kFdRelativeStep * length_scale: truncation
// error ~ (h/L)^2 |f'''| L^3/6 ~ 2e-11 and rounding ~ eps |f| / h ~ 2e-11,
// relative to the matrix's largest entry; 1e-8 is a 100-500x margin.
constexpr double kFdRelativeStep = 1e-5;
constexpr double kFiniteDifference = 1e-8;
// That rounding estimate takes |f| ~ |f'| L. Where the domain is offset from
// the origin it is not: on [10, 10.5] with sigma = 2 the centroids are ~10.4
// while their Jacobian's largest entry is 0.016 and L = 0.5, so a central
// difference with h = 1e-5 L rounds to ~ eps |f| / h = 4.6e-10, 2.8e-8 of the
// largest entry (measured: 3.4e-8 in the clang -O1 build, while gcc's
// rounding happened to land within 1e-8). The full Jacobians are therefore
// checked by Richardson extrapolation, D = (4 D(h/2) - D(h)) / 3 of central
// differences D, whose truncation is h^4 |f^(5)| / 480, with the larger step
// h = kRichardsonRelativeStep L. Truncation: (h/L)^4 / 480 = 2e-15 times
// |f^(5)| L^4 / |f'|, which is up to ~2e4 here (measured: the error was
// 2.7e-9 at h = 3e-3 L), so <= 4e-11. Rounding: 3 delta / h for f rounded by
// delta <= 4 eps |f|, i.e. 12 eps |f| / (1e-3 L), 3.4e-9 of the largest entry
// at the worst |f| / (L max|f'|) = 1300 above. Measured over all points: below
// 2e-10, so kFiniteDifference keeps a margin of 3x over the bound and 50x over
// the measurement, and a 1e-7 relative error in one entry (dc^s/dp) fails it.
constexpr double kRichardsonRelativeStep = 1e-3;

// ---- matrix comparison (relative to the largest entry, or absolute) ------
enum class Compare { kAbsolute, kRelativeToMax };

::testing::AssertionResult MatricesNear(const Eigen::MatrixXd& actual,
                                        const Eigen::MatrixXd& expected,
                                        double tolerance,
                                        Compare mode) {
  if (actual.rows() != expected.rows() || actual.cols() != expected.cols()) {
    return ::testing::AssertionFailure() << "shape mismatch";
  }
  if (!actual.allFinite() || !expected.allFinite()) {
    return ::testing::AssertionFailure() << "non-finite entry\nactual:\n"
                                         << actual << "\nexpected:\n"
                                         << expected;
  }
  const double scale =
      mode == Compare::kAbsolute ? 1.0 : std::max(expected.cwiseAbs().maxCoeff(), 1e-300);
  const double error = (actual - expected).cwiseAbs().maxCoeff();
  if (error <= tolerance * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "max |actual - expected| = " << error << " > "
                                       << tolerance << " * " << scale << "\nactual:\n"
                                       << actual << "\nexpected:\n"
                                       << expected;
}

::testing::AssertionResult RelativelyNear(double actual, double expected, double tolerance) {
  if (!std::isfinite(actual) || !std::isfinite(expected)) {
    return ::testing::AssertionFailure() << "non-finite: " << actual << " vs " << expected;
  }
  const double error = std::abs(actual - expected);
  if (error <= tolerance * std::abs(expected)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << actual << " vs " << expected << ": relative error "
                                       << error / std::abs(expected) << " > " << tolerance;
}

// ---- the reusable finite-difference checker ------------------------------
// Central-difference Jacobian of f: R^2 -> R^Rows at x with step h in both
// coordinates. Column j is (f(x + h e_j) - f(x - h e_j)) / (2h).
template <int Rows>
Eigen::Matrix<double, Rows, 2> CentralDifferenceJacobian(
    const std::function<Eigen::Matrix<double, Rows, 1>(const Eigen::Vector2d&)>& f,
    const Eigen::Vector2d& x,
    double h) {
  Eigen::Matrix<double, Rows, 2> jacobian;
  for (int j = 0; j < 2; ++j) {
    Eigen::Vector2d forward = x, backward = x;
    forward[j] += h;
    backward[j] -= h;
    jacobian.col(j) = (f(forward) - f(backward)) / (2.0 * h);
  }
  return jacobian;
}

// Richardson extrapolation of CentralDifferenceJacobian: (4 D(h/2) - D(h)) / 3
// cancels the h^2 term of the central difference's truncation.
template <int Rows>
Eigen::Matrix<double, Rows, 2> RichardsonJacobian(
    const std::function<Eigen::Matrix<double, Rows, 1>(const Eigen::Vector2d&)>& f,
    const Eigen::Vector2d& x,
    double h) {
  return (4.0 * CentralDifferenceJacobian<Rows>(f, x, 0.5 * h) -
          CentralDifferenceJacobian<Rows>(f, x, h)) /
         3.0;
}

double CentralDifference(const std::function<double(double)>& f, double x, double h) {
  return (f(x + h) - f(x - h)) / (2.0 * h);
}

// ---- independent references ----------------------------------------------
// mu_k in 100-digit arithmetic by the integration-by-parts recurrence (eq. mu)
// from mu_0 = erf(epsilon/sqrt 2): a different algorithm from the incomplete
// gamma function used by the library; its cancellation at epsilon = 1e-4
// (~35 digits for k = 8) is harmless at 100 digits.
Big ReferenceMoment(int k, double epsilon_double) {
  if (k % 2 == 1) return Big(0);
  const Big e(epsilon_double);
  const Big psi = exp(-e * e / 2) / sqrt(2 * boost::math::constants::pi<Big>());
  Big mu = boost::math::erf(e / sqrt(Big(2)));
  for (int j = 2; j <= k; j += 2) mu = (j - 1) * mu - 2 * pow(e, j - 1) * psi;
  return mu;
}

// mu_k by adaptive Gauss-Kronrod quadrature in long double (relative
// tolerance 1e-15: above the ~5e-17 floor of Boost's error estimate in long
// double, which a 1e-17 request never met, bisecting to max depth).
double QuadratureMoment(int k, double epsilon) {
  auto integrand = [k](long double z) {
    return std::pow(z, static_cast<long double>(k)) * std::exp(-z * z / 2) /
           std::sqrt(2 * boost::math::constants::pi<long double>());
  };
  const long double half = boost::math::quadrature::gauss_kronrod<long double, 61>::integrate(
      integrand, 0.0L, static_cast<long double>(epsilon), 15, 1e-15L);
  return static_cast<double>(2 * half);  // even k: the integrand is even
}

std::vector<double> LogSpace(double lo, double hi, int count) {
  std::vector<double> out;
  for (int i = 0; i < count; ++i) {
    out.push_back(lo * std::pow(hi / lo, static_cast<double>(i) / (count - 1)));
  }
  return out;
}

// A test configuration of the game: [a, b], sigma.
struct Domain {
  double a, b, sigma;
};
// epsilon = 2 (the bifurcation example), 1.47, 0.125 (wide Gaussian) and 10
// (narrow Gaussian, stiff tails).
const std::vector<Domain> kDomains = {
    {0.0, 1.0, 0.25}, {-2.0, 3.0, 1.7}, {10.0, 10.5, 2.0}, {0.0, 1.0, 0.05}};
constexpr double kP = 1.3;  // gains used where their values do not matter
constexpr double kS = 0.7;

// ===========================================================================
// Truncated moments mu_k (eq. muk)
// ===========================================================================

TEST(TruncatedNormalMoment, MatchesHundredDigitReference) {
  for (double epsilon : LogSpace(1e-4, 40.0, 61)) {
    for (int k = 0; k <= kMaxTruncatedMomentOrder; k += 2) {
      const double expected = static_cast<double>(ReferenceMoment(k, epsilon));
      EXPECT_TRUE(RelativelyNear(TruncatedNormalMoment(k, epsilon), expected, kReference))
          << "k = " << k << ", epsilon = " << epsilon;
    }
  }
}

TEST(TruncatedNormalMoment, MatchesGaussKronrodQuadrature) {
  for (double epsilon : {1e-3, 0.3, 1.0, 1.37, 2.0, 5.0, 12.0, 40.0}) {
    for (int k = 0; k <= kMaxTruncatedMomentOrder; k += 2) {
      EXPECT_TRUE(RelativelyNear(
          TruncatedNormalMoment(k, epsilon), QuadratureMoment(k, epsilon), kReference))
          << "k = " << k << ", epsilon = " << epsilon;
    }
  }
}

TEST(TruncatedNormalMoment, OddMomentsVanishAndBadInputThrows) {
  for (int k = 1; k <= kMaxTruncatedMomentOrder; k += 2) {
    EXPECT_EQ(TruncatedNormalMoment(k, 1.7), 0.0);
  }
  EXPECT_EQ(TruncatedNormalMoment(0, 0.0), 0.0);
  EXPECT_THROW(TruncatedNormalMoment(-1, 1.0), std::invalid_argument);
  EXPECT_THROW(TruncatedNormalMoment(kMaxTruncatedMomentOrder + 1, 1.0), std::invalid_argument);
  EXPECT_THROW(TruncatedNormalMoment(2, -0.1), std::invalid_argument);
  EXPECT_THROW(TruncatedNormalMoment(2, std::nan("")), std::invalid_argument);
}

// d mu_k / d epsilon = 2 epsilon^k psi(epsilon) (fundamental theorem of
// calculus on the symmetric interval).
TEST(TruncatedNormalMoment, DerivativeIsTwiceTheIntegrandAtTheEdge) {
  for (double epsilon : {0.05, 0.5, 1.0, 2.0, 4.0}) {
    for (int k = 0; k <= kMaxTruncatedMomentOrder; k += 2) {
      const double h = kFdRelativeStep * epsilon;
      const double fd =
          CentralDifference([k](double e) { return TruncatedNormalMoment(k, e); }, epsilon, h);
      const double expected = 2.0 * std::pow(epsilon, k) * StandardNormalDensity(epsilon);
      EXPECT_TRUE(RelativelyNear(fd, expected, kFiniteDifference))
          << "k = " << k << ", epsilon = " << epsilon;
    }
  }
}

TEST(TruncatedNormalMoment, TendsToTheFullLineMoments) {
  const double full_line[] = {1.0, 1.0, 3.0, 15.0, 105.0};  // (k-1)!!
  for (int k = 0; k <= kMaxTruncatedMomentOrder; k += 2) {
    // The missing tail at epsilon = 40 is ~40^{k-1} e^{-800}: far below 1 ulp.
    EXPECT_TRUE(RelativelyNear(TruncatedNormalMoment(k, 40.0), full_line[k / 2], 1e-15));
  }
}

// The paper's eq. mu (integration by parts) is correct. In double precision
// it cancels: the bound below is 4 ulp of the sum of the magnitudes of the
// terms, the honest error bound of the right-hand side.
TEST(TruncatedNormalMoment, PaperIntegrationByPartsFormulasHold) {
  constexpr double kUlp = std::numeric_limits<double>::epsilon();
  for (double e : LogSpace(1e-2, 40.0, 40)) {
    const double mu0 = TruncatedNormalMoment(0, e);
    const double psi = StandardNormalDensity(e);
    const double rhs2 = -2.0 * e * psi + mu0;
    const double rhs4 = -2.0 * e * (e * e + 3.0) * psi + 3.0 * mu0;
    EXPECT_NEAR(TruncatedNormalMoment(2, e), rhs2, 4 * kUlp * (2 * e * psi + mu0)) << e;
    EXPECT_NEAR(TruncatedNormalMoment(4, e), rhs4, 4 * kUlp * (2 * e * (e * e + 3) * psi + 3 * mu0))
        << e;
  }
}

// ===========================================================================
// epsilon_c and H_ss(epsilon) = mu4 - mu2
// ===========================================================================

// 100-digit bisection of H_ss on [1, 2], an independent root of the same
// definition (erf + recurrence instead of incomplete gamma + TOMS 748).
double ReferenceEpsilonCritical() {
  double lo = 1.0, hi = 2.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    const Big h_ss = ReferenceMoment(4, mid) - ReferenceMoment(2, mid);
    (h_ss < 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(EpsilonCritical, IsTheRootOfMu4MinusMu2) {
  const double epsilon_c = EpsilonCritical();
  EXPECT_GT(epsilon_c, 1.3);
  EXPECT_LT(epsilon_c, 1.45);
  const double mu2 = TruncatedNormalMoment(2, epsilon_c);
  EXPECT_LE(std::abs(TruncatedNormalMoment(4, epsilon_c) - mu2), 1e-13 * mu2);
  // Sign change across the root: dH_ss/depsilon ~ 0.5 at epsilon_c, so a 1e-12
  // shift changes H_ss by ~7e-13, well above its ~1e-16 rounding.
  EXPECT_LT(MidpointHessianSS(epsilon_c - 1e-12), 0.0);
  EXPECT_GT(MidpointHessianSS(epsilon_c + 1e-12), 0.0);
  EXPECT_NEAR(epsilon_c, ReferenceEpsilonCritical(), 1e-14);
}

TEST(MidpointHessianSS, ShapeClaimedByThePaper) {
  // Strictly decreasing on (0, 1), strictly increasing on (1, 6]. Beyond ~6 the
  // increments 2 e^2 (e^2 - 1) psi(e) de fall below one ulp of H_ss ~ 2.
  double previous = MidpointHessianSS(1e-3);
  for (double e = 2e-3; e < 1.0; e += 1e-3) {
    const double current = MidpointHessianSS(e);
    EXPECT_LT(current, previous) << e;
    previous = current;
  }
  previous = MidpointHessianSS(1.0);
  for (double e = 1.001; e <= 6.0; e += 1e-3) {
    const double current = MidpointHessianSS(e);
    EXPECT_GT(current, previous) << e;
    previous = current;
  }
  EXPECT_NEAR(MidpointHessianSS(40.0), 2.0, 1e-15);     // 3 - 1
  EXPECT_LT(std::abs(MidpointHessianSS(1e-4)), 1e-12);  // H_ss(0) = 0
  // dH_ss/depsilon = 2 e^2 (e^2 - 1) psi(e) (paper's remark; correct).
  for (double e : {0.2, 0.9, 1.1, 1.37, 2.5, 4.0}) {
    const double fd = CentralDifference(MidpointHessianSS, e, kFdRelativeStep * e);
    EXPECT_TRUE(
        RelativelyNear(fd, 2 * e * e * (e * e - 1) * StandardNormalDensity(e), kFiniteDifference))
        << e;
  }
}

// ===========================================================================
// General (p, s): closed forms vs the defining integrals, FD of derivatives
// ===========================================================================

// Adaptive Gauss-Kronrod in long double. The tolerance must stay above the
// floor of Boost's QUADPACK-style error estimate (~500 ulp per panel,
// measured ~1e-13 in double): below it the routine bisects to max depth.
// 1e-15 in long double (~1e4 ulp) is attainable and 1000x below kExact.
double Integrate(const std::function<double(double)>& f, double a, double b) {
  const auto g = [&](long double x) { return static_cast<long double>(f(static_cast<double>(x))); };
  return static_cast<double>(boost::math::quadrature::gauss_kronrod<long double, 61>::integrate(
      g, static_cast<long double>(a), static_cast<long double>(b), 12, 1e-15L));
}

std::vector<Eigen::Vector2d> SamplePoints(const Domain& domain, int count, unsigned seed) {
  std::mt19937 rng(seed);
  // Also slightly outside [a, b]: the formulas hold for any (p, s).
  const double margin = 0.1 * (domain.b - domain.a);
  std::uniform_real_distribution<double> u(domain.a - margin, domain.b + margin);
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < count; ++i) points.emplace_back(u(rng), u(rng));
  return points;
}

TEST(EvaluateReducedGame, MatchesQuadratureOfTheDefinitions) {
  for (const Domain& dom : kDomains) {
    for (const Eigen::Vector2d& ps : SamplePoints(dom, 10, 7)) {
      const double p = ps[0], s = ps[1];
      const auto phi = [&](double x) {
        return StandardNormalDensity((x - s) / dom.sigma) / dom.sigma;
      };
      const double m = Integrate(phi, dom.a, dom.b);
      const double xm = Integrate([&](double x) { return x * phi(x); }, dom.a, dom.b);
      const double mhat =
          Integrate([&](double x) { return (x - p) * (x - p) * phi(x); }, dom.a, dom.b);
      const double xmhat =
          Integrate([&](double x) { return x * (x - p) * (x - p) * phi(x); }, dom.a, dom.b);
      const double h_s =
          Integrate([&](double x) { return (x - p) * (x - p) * (x - s) * phi(x); }, dom.a, dom.b) /
          (dom.sigma * dom.sigma);
      const ReducedGameEvaluation ev = EvaluateReducedGame(dom.a, dom.b, dom.sigma, kP, kS, p, s);
      EXPECT_TRUE(RelativelyNear(ev.mass, m, kExact));
      EXPECT_TRUE(RelativelyNear(ev.centroid_p, xm / m, kExact));
      EXPECT_TRUE(RelativelyNear(ev.mass_hat, mhat, kExact));
      EXPECT_TRUE(RelativelyNear(ev.H, mhat, kExact));
      EXPECT_TRUE(RelativelyNear(ev.centroid_s, xmhat / mhat, kExact));
      // Gradient (eq. gradH2d1) and its rewritten form in m, c^p, \hat m, c^s.
      const double scale = dom.b - dom.a;  // gradients are lengths
      EXPECT_NEAR(ev.gradient[1], h_s, kExact * scale);
      EXPECT_NEAR(ev.gradient[0], -2 * ev.mass * (ev.centroid_p - p), kExact * scale);
      EXPECT_NEAR(ev.gradient[1],
                  ev.mass_hat * (ev.centroid_s - s) / (dom.sigma * dom.sigma),
                  kExact * scale);
      EXPECT_NEAR(ev.field[0], kP * (ev.centroid_p - p), kExact * scale);
      EXPECT_NEAR(ev.field[1], kS * (ev.centroid_s - s), kExact * scale);
    }
  }
}

TEST(EvaluateReducedGame, DerivativesMatchCentralDifferences) {
  for (const Domain& dom : kDomains) {
    const double h = kRichardsonRelativeStep * std::min(dom.sigma, dom.b - dom.a);
    const auto eval = [&](const Eigen::Vector2d& x) {
      return EvaluateReducedGame(dom.a, dom.b, dom.sigma, kP, kS, x[0], x[1]);
    };
    const std::function<Eigen::Matrix<double, 1, 1>(const Eigen::Vector2d&)> h_of =
        [&](const Eigen::Vector2d& x) { return Eigen::Matrix<double, 1, 1>(eval(x).H); };
    const std::function<Eigen::Vector2d(const Eigen::Vector2d&)> gradient_of =
        [&](const Eigen::Vector2d& x) { return eval(x).gradient; };
    const std::function<Eigen::Vector2d(const Eigen::Vector2d&)> field_of =
        [&](const Eigen::Vector2d& x) { return eval(x).field; };
    const std::function<Eigen::Vector2d(const Eigen::Vector2d&)> centroids_of =
        [&](const Eigen::Vector2d& x) {
          const ReducedGameEvaluation ev = eval(x);
          return Eigen::Vector2d(ev.centroid_p, ev.centroid_s);
        };
    std::vector<Eigen::Vector2d> points = SamplePoints(dom, 12, 11);
    points.emplace_back(0.5 * (dom.a + dom.b), 0.5 * (dom.a + dom.b));  // the fixed point
    for (const Eigen::Vector2d& x : points) {
      const ReducedGameEvaluation ev = eval(x);
      EXPECT_TRUE(MatricesNear(ev.gradient.transpose(),
                               RichardsonJacobian<1>(h_of, x, h),
                               kFiniteDifference,
                               Compare::kRelativeToMax))
          << "gradient at " << x.transpose();
      EXPECT_TRUE(MatricesNear(ev.hessian,
                               RichardsonJacobian<2>(gradient_of, x, h),
                               kFiniteDifference,
                               Compare::kRelativeToMax))
          << "Hessian at " << x.transpose();
      EXPECT_TRUE(MatricesNear(ev.jacobian,
                               RichardsonJacobian<2>(field_of, x, h),
                               kFiniteDifference,
                               Compare::kRelativeToMax))
          << "field Jacobian at " << x.transpose();
      Eigen::Matrix2d centroid_jacobian;
      centroid_jacobian << ev.dcp_dp, ev.dcp_ds, ev.dcs_dp, ev.dcs_ds;
      EXPECT_TRUE(MatricesNear(centroid_jacobian,
                               RichardsonJacobian<2>(centroids_of, x, h),
                               kFiniteDifference,
                               Compare::kRelativeToMax))
          << "centroid Jacobian at " << x.transpose();
      EXPECT_TRUE(MatricesNear(ev.hessian, ev.hessian.transpose(), 0.0, Compare::kAbsolute));
    }
  }
}

// The paper's eq. HessianH, [[-2m(dc^p/dp - 1), -2m dc^p/ds],
// [(mhat/sigma^2) dc^s/dp, (mhat/sigma^2)(dc^s/ds - 1)]], drops the terms
// m_s (c^p - p), mhat_p (c^s - s), mhat_s (c^s - s): it is right at the fixed
// point only. With those terms restored it is the true Hessian everywhere.
TEST(EvaluateReducedGame, PaperHessianFormulaHoldsOnlyAtTheFixedPoint) {
  const Domain dom = kDomains[0];
  const double s2 = dom.sigma * dom.sigma;
  const auto paper_hessian = [&](const ReducedGameEvaluation& ev) {
    Eigen::Matrix2d hp;
    hp << -2 * ev.mass * (ev.dcp_dp - 1), -2 * ev.mass * ev.dcp_ds, ev.mass_hat / s2 * ev.dcs_dp,
        ev.mass_hat / s2 * (ev.dcs_ds - 1);
    return hp;
  };
  const double mid = 0.5 * (dom.a + dom.b);
  const ReducedGameEvaluation at_fixed_point =
      EvaluateReducedGame(dom.a, dom.b, dom.sigma, kP, kS, mid, mid);
  EXPECT_TRUE(MatricesNear(
      paper_hessian(at_fixed_point), at_fixed_point.hessian, kExact, Compare::kRelativeToMax));

  const double p = 0.3, s = 0.8;
  const auto eval = [&](double pp, double ss) {
    return EvaluateReducedGame(dom.a, dom.b, dom.sigma, kP, kS, pp, ss);
  };
  const ReducedGameEvaluation ev = eval(p, s);
  EXPECT_FALSE(MatricesNear(paper_hessian(ev), ev.hessian, 1e-2, Compare::kRelativeToMax));
  // Restore the dropped product-rule terms, with m_s, mhat_p, mhat_s by FD.
  const double h = kFdRelativeStep * dom.sigma;
  const double m_s = (eval(p, s + h).mass - eval(p, s - h).mass) / (2 * h);
  const double mhat_p = (eval(p + h, s).mass_hat - eval(p - h, s).mass_hat) / (2 * h);
  const double mhat_s = (eval(p, s + h).mass_hat - eval(p, s - h).mass_hat) / (2 * h);
  Eigen::Matrix2d corrected = paper_hessian(ev);
  corrected(0, 1) += -2 * m_s * (ev.centroid_p - p);
  corrected(1, 0) += mhat_p / s2 * (ev.centroid_s - s);
  corrected(1, 1) += mhat_s / s2 * (ev.centroid_s - s);
  EXPECT_TRUE(MatricesNear(corrected, ev.hessian, kFiniteDifference, Compare::kRelativeToMax));
}

TEST(EvaluateReducedGame, BadInputThrows) {
  EXPECT_THROW(EvaluateReducedGame(1, 0, 0.2, 1, 1, 0.5, 0.5), std::invalid_argument);
  EXPECT_THROW(EvaluateReducedGame(0, 1, 0.0, 1, 1, 0.5, 0.5), std::invalid_argument);
  EXPECT_THROW(EvaluateReducedGame(0, 1, 0.2, -1, 1, 0.5, 0.5), std::invalid_argument);
  EXPECT_THROW(EvaluateReducedGame(0, 1, 0.2, 1, 1, std::nan(""), 0.5), std::invalid_argument);
  // s 100 sigma away from [a, b]: the mass e^{-5000} underflows.
  EXPECT_THROW(EvaluateReducedGame(0, 1, 0.01, 1, 1, 0.5, 2.0), std::domain_error);
  EXPECT_THROW(AnalyzeReducedGame(0, 1, 0.2, 1, 0), std::invalid_argument);
}

// ===========================================================================
// The midpoint fixed point (eq. HessianH2, Jacobian2, trdet)
// ===========================================================================

TEST(AnalyzeReducedGame, MidpointClosedFormsEqualTheGeneralEvaluation) {
  for (const Domain& dom : kDomains) {
    const double mid = 0.5 * (dom.a + dom.b);
    const ReducedGameMidpoint mp = AnalyzeReducedGame(dom.a, dom.b, dom.sigma, kP, kS);
    const ReducedGameEvaluation ev = EvaluateReducedGame(dom.a, dom.b, dom.sigma, kP, kS, mid, mid);
    EXPECT_DOUBLE_EQ(mp.epsilon, (dom.b - dom.a) / (2 * dom.sigma));
    EXPECT_TRUE(MatricesNear(mp.hessian, ev.hessian, kExact, Compare::kRelativeToMax));
    EXPECT_TRUE(MatricesNear(mp.jacobian, ev.jacobian, kExact, Compare::kRelativeToMax));
    // The midpoint is a fixed point (eq. gradH2d2), c^p = c^s = mid.
    EXPECT_NEAR(ev.field.norm(), 0.0, kExact * (dom.b - dom.a));
    EXPECT_NEAR(ev.gradient.norm(), 0.0, kExact * (dom.b - dom.a));
    // The centroid derivatives the paper lists after eq. muk.
    EXPECT_NEAR(ev.dcp_dp, 0.0, kExact);
    EXPECT_TRUE(RelativelyNear(ev.dcp_ds, mp.mu2 / mp.mu0, kExact));
    EXPECT_TRUE(RelativelyNear(ev.dcs_ds, mp.mu4 / mp.mu2, kExact));
    EXPECT_TRUE(RelativelyNear(ev.dcs_dp, -2.0, kExact));
    EXPECT_TRUE(RelativelyNear(ev.mass, mp.mu0, kExact));
    EXPECT_TRUE(RelativelyNear(ev.mass_hat, dom.sigma * dom.sigma * mp.mu2, kExact));
  }
}

TEST(AnalyzeReducedGame, TraceDeterminantAndTheirCancellationFreeForms) {
  constexpr double kUlp = std::numeric_limits<double>::epsilon();
  for (double e : LogSpace(1e-3, 6.0, 40)) {
    const double k_p = 0.8, k_s = 1.9;
    const ReducedGameMidpoint mp = AnalyzeReducedGame(0.0, 2.0 * e, 1.0, k_p, k_s);
    ASSERT_NEAR(mp.epsilon, e, 1e-15 * e);
    EXPECT_NEAR(mp.trace, mp.jacobian.trace(), kExact * (k_p + k_s));
    // Direct determinants cancel; bound their rounding by a few ulp of the
    // magnitudes of their products.
    const Eigen::Matrix2d& J = mp.jacobian;
    const double det_j_scale = std::abs(J(0, 0) * J(1, 1)) + std::abs(J(0, 1) * J(1, 0));
    EXPECT_NEAR(mp.det, J.determinant(), 8 * kUlp * det_j_scale) << e;
    const Eigen::Matrix2d& Hm = mp.hessian;
    const double det_h_scale = std::abs(Hm(0, 0) * Hm(1, 1)) + Hm(0, 1) * Hm(0, 1);
    EXPECT_NEAR(mp.det_hessian, Hm.determinant(), 8 * kUlp * det_h_scale) << e;
    // eq. detJ: det J = gamma k_s^2 (1 + 2 mu2/mu0 - mu4/mu2), and the
    // identity det J = -k_p k_s det(Hess H) / (2 mu0 mu2).
    const double naive = 1 + 2 * mp.mu2 / mp.mu0 - mp.mu4 / mp.mu2;
    EXPECT_NEAR(mp.det_factor, naive, 8 * kUlp * (1 + 2 * mp.mu2 / mp.mu0 + mp.mu4 / mp.mu2));
    EXPECT_TRUE(
        RelativelyNear(mp.det, -k_p * k_s * mp.det_hessian / (2 * mp.mu0 * mp.mu2), kExact));
    EXPECT_TRUE(RelativelyNear(mp.trace, k_s * (mp.mu4 / mp.mu2 - 1 - k_p / k_s), kExact)) << e;
  }
}

// The paper's eq. detJrewrite is right (checked in 100 digits); det J > 0
// for every epsilon > 0 because N = epsilon^2 mu0 - 2 mu2 > 0 and mu0, mu2 > 0.
TEST(AnalyzeReducedGame, DetJacobianPositiveForAllEpsilon) {
  for (double e : LogSpace(1e-4, 40.0, 200)) {
    const ReducedGameMidpoint mp = AnalyzeReducedGame(0.0, 2.0 * e, 1.0, 1.0, 1.0);
    EXPECT_GT(e * e * mp.mu0 - 2 * mp.mu2, 0.0) << e;  // N(epsilon), no underflow
    EXPECT_GT(mp.mu2, 0.0) << e;
    EXPECT_LE(mp.det_hessian, 0.0) << e;  // 0 only by underflow of psi(e)
    // exp(-e^2/2) is a normal double for e < 37.5.
    if (e < 37.5) {
      EXPECT_GT(mp.det_factor, 0.0) << e;
      EXPECT_LT(mp.det_hessian, 0.0) << e;
    }
  }
  for (double e : {1e-3, 0.5, 2.0, 5.0, 10.0, 15.0}) {
    // 100-digit evaluation of eq. detJ (the naive form) and eq. detJrewrite.
    const Big mu0 = ReferenceMoment(0, e), mu2 = ReferenceMoment(2, e), mu4 = ReferenceMoment(4, e);
    const Big be(e);
    const Big psi = exp(-be * be / 2) / sqrt(2 * boost::math::constants::pi<Big>());
    const Big naive = 1 + 2 * mu2 / mu0 - mu4 / mu2;
    const Big rewrite =
        2 * be * psi * (mu0 * (be * be - 2) + 4 * be * psi) / (mu0 * (mu0 - 2 * be * psi));
    // 1e-40, not 1e-100: at e = 1e-3 the moment recursion and the naive
    // form each cancel O(1) terms down to O(e^4) ones (det_factor ~ e^4/45),
    // spending ~45 of the 100 digits (measured 1.8e-55). An algebra error in
    // either form would show as an O(1) relative difference.
    EXPECT_LT(static_cast<double>(abs(naive - rewrite) / naive), 1e-40) << e;
    const ReducedGameMidpoint mp = AnalyzeReducedGame(0.0, 2.0 * e, 1.0, 1.0, 1.0);
    EXPECT_TRUE(RelativelyNear(mp.det_factor, static_cast<double>(naive), kExact)) << e;
  }
}

// Paper, saddle-point proof: "det Hess H <= -mu0 (1 + epsilon^2)". False for
// every epsilon: det Hess H = -4 e psi(e) N(e) in (-1.1, 0) tends to 0, while
// the bound tends to -infinity. The conclusion det < 0 (a saddle) is right.
TEST(AnalyzeReducedGame, PaperDeterminantBoundIsViolated) {
  for (double e : LogSpace(1e-4, 40.0, 100)) {
    const ReducedGameMidpoint mp = AnalyzeReducedGame(0.0, 2.0 * e, 1.0, 1.0, 1.0);
    EXPECT_GT(mp.det_hessian, -mp.mu0 * (1 + e * e)) << e;
    EXPECT_LE(mp.det_hessian, 0.0) << e;
  }
}

TEST(AnalyzeReducedGame, LocalNashIffEpsilonBelowCritical) {
  const double epsilon_c = EpsilonCritical();
  for (double e : LogSpace(1e-3, 40.0, 300)) {
    if (std::abs(e - epsilon_c) < 1e-9) continue;
    const ReducedGameMidpoint mp = AnalyzeReducedGame(0.0, 2.0 * e, 1.0, 1.0, 1.0);
    EXPECT_GT(mp.hessian(0, 0), 0.0);
    EXPECT_EQ(mp.local_nash, e < epsilon_c) << e;
    EXPECT_EQ(mp.gamma_hopf > 0.0, e > epsilon_c) << e;
    EXPECT_EQ(mp.hopf_angular_frequency.has_value(), e > epsilon_c) << e;
  }
}

std::vector<std::complex<double>> Eigenvalues(const Eigen::Matrix2d& m) {
  Eigen::EigenSolver<Eigen::Matrix2d> solver(m);
  return {solver.eigenvalues()[0], solver.eigenvalues()[1]};
}

TEST(AnalyzeReducedGame, EigenvaluesCrossTheImaginaryAxisAtGammaHopf) {
  constexpr double k_s = 1.3;
  for (double e : {1.5, 2.0, 3.0}) {
    const double sigma = 0.5;
    const double b = 2 * e * sigma;
    const ReducedGameMidpoint base = AnalyzeReducedGame(0.0, b, sigma, 1.0, k_s);
    ASSERT_GT(base.gamma_hopf, 0.0);
    const double gamma_h = base.gamma_hopf;
    for (double relative : {-1e-3, 1e-3}) {
      const double gamma = gamma_h * (1 + relative);
      const ReducedGameMidpoint mp = AnalyzeReducedGame(0.0, b, sigma, gamma * k_s, k_s);
      for (const std::complex<double>& lambda : Eigenvalues(mp.jacobian)) {
        // Re lambda = tr J / 2 = -k_s gamma_h relative / 2.
        EXPECT_EQ(lambda.real() > 0.0, relative < 0.0) << "epsilon " << e << " gamma " << gamma;
        EXPECT_NEAR(lambda.real(), -0.5 * k_s * gamma_h * relative, 1e-12);
        EXPECT_GT(std::abs(lambda.imag()), 0.0);  // a complex pair crosses
      }
    }
    // At gamma_hopf: lambda = +- i omega (the paper's "1/2 sqrt(-4 det J)"
    // misses the +-).
    const ReducedGameMidpoint at = AnalyzeReducedGame(0.0, b, sigma, gamma_h * k_s, k_s);
    ASSERT_TRUE(at.hopf_angular_frequency.has_value());
    EXPECT_NEAR(at.trace, 0.0, kExact * k_s);
    for (const std::complex<double>& lambda : Eigenvalues(at.jacobian)) {
      EXPECT_NEAR(lambda.real(), 0.0, kExact * k_s);
      EXPECT_TRUE(RelativelyNear(std::abs(lambda.imag()), *at.hopf_angular_frequency, 1e-10));
    }
    EXPECT_TRUE(RelativelyNear(*at.hopf_angular_frequency, std::sqrt(at.det), kExact));
    // The paper's typo gamma = mu4/mu0 - 1 does not zero the trace.
    const double typo_gamma = base.mu4 / base.mu0 - 1;
    EXPECT_GT(std::abs(k_s * (base.gamma_hopf - typo_gamma)), 1e-2);
  }
}

TEST(AnalyzeReducedGame, StableForEveryGammaBelowEpsilonCritical) {
  constexpr double k_s = 0.9;
  for (double e : {0.05, 0.3, 1.0, 1.3, 1.36}) {
    for (double gamma : LogSpace(1e-3, 1e3, 61)) {
      const ReducedGameMidpoint mp = AnalyzeReducedGame(-e, e, 1.0, gamma * k_s, k_s);
      for (const std::complex<double>& lambda : Eigenvalues(mp.jacobian)) {
        EXPECT_LT(lambda.real(), 0.0) << "epsilon " << e << " gamma " << gamma;
      }
    }
  }
}

// ===========================================================================
// Trajectories of eq. 2d: convergence above gamma_hopf, sustained oscillation
// below it (epsilon = 2: [0, 1], sigma = 0.25).
// ===========================================================================

struct TrajectorySummary {
  double final_distance;          // |x(T) - x*|
  double window_max_distance[2];  // max |x - x*| over [T - 2W, T - W], [T - W, T]
  double window_min_distance[2];
  bool stayed_in_domain;
};

TrajectorySummary IntegrateRk4(
    double gamma, double k_s, const Eigen::Vector2d& start, double t_end, double window) {
  constexpr double a = 0.0, b = 1.0, sigma = 0.25;
  // Step 0.01 against |lambda| ~ k_s: RK4's local error ~ (0.01)^5 is far
  // below the 1e-8 convergence threshold used below.
  constexpr double dt = 0.01;
  const Eigen::Vector2d fixed_point(0.5, 0.5);
  const auto f = [&](const Eigen::Vector2d& x) {
    return EvaluateReducedGame(a, b, sigma, gamma * k_s, k_s, x[0], x[1]).field;
  };
  TrajectorySummary out{0.0, {0.0, 0.0}, {1e300, 1e300}, true};
  Eigen::Vector2d x = start;
  const int steps = static_cast<int>(std::lround(t_end / dt));
  for (int i = 1; i <= steps; ++i) {
    const Eigen::Vector2d k1 = f(x);
    const Eigen::Vector2d k2 = f(x + 0.5 * dt * k1);
    const Eigen::Vector2d k3 = f(x + 0.5 * dt * k2);
    const Eigen::Vector2d k4 = f(x + dt * k3);
    x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    const double t = i * dt;
    if ((x.array() < a).any() || (x.array() > b).any()) out.stayed_in_domain = false;
    const double distance = (x - fixed_point).norm();
    for (int w = 0; w < 2; ++w) {
      const double lo = t_end - (2 - w) * window;
      if (t > lo && t <= lo + window) {
        out.window_max_distance[w] = std::max(out.window_max_distance[w], distance);
        out.window_min_distance[w] = std::min(out.window_min_distance[w], distance);
      }
    }
  }
  out.final_distance = (x - Eigen::Vector2d(0.5, 0.5)).norm();
  return out;
}

TEST(ReducedGameDynamics, ConvergesAboveAndOscillatesBelowGammaHopf) {
  constexpr double k_s = 1.0;
  const ReducedGameMidpoint mp = AnalyzeReducedGame(0.0, 1.0, 0.25, 1.0, k_s);
  ASSERT_DOUBLE_EQ(mp.epsilon, 2.0);
  ASSERT_GT(mp.gamma_hopf, 0.0);
  const Eigen::Vector2d start(0.52, 0.49);  // perturbation of size ~0.022
  const double start_distance = (start - Eigen::Vector2d(0.5, 0.5)).norm();
  constexpr double kTEnd = 400.0;
  constexpr double kWindow = 50.0;  // > 2 periods 2 pi / omega at these gammas

  // gamma = 1.25 gamma_hopf: the decay rate k_s (gamma - gamma_hopf)/2 ~ 0.1
  // shrinks the perturbation by e^{-40} over the run; 1e-8 is generous.
  const TrajectorySummary stable = IntegrateRk4(1.25 * mp.gamma_hopf, k_s, start, kTEnd, kWindow);
  EXPECT_TRUE(stable.stayed_in_domain);
  EXPECT_LT(stable.final_distance, 1e-8);

  // gamma = 0.75 gamma_hopf: the fixed point repels, the square [a, b]^2 is
  // forward invariant (c^p, c^s are averages over [a, b]), so the orbit must
  // settle on a periodic orbit: distance bounded away from 0 and above the
  // initial perturbation, with the same band in two consecutive windows.
  const TrajectorySummary cycle = IntegrateRk4(0.75 * mp.gamma_hopf, k_s, start, kTEnd, kWindow);
  EXPECT_TRUE(cycle.stayed_in_domain);
  for (int w = 0; w < 2; ++w) {
    EXPECT_GT(cycle.window_min_distance[w], start_distance) << "window " << w;
  }
  EXPECT_NEAR(cycle.window_max_distance[1],
              cycle.window_max_distance[0],
              0.01 * cycle.window_max_distance[0]);
  EXPECT_NEAR(cycle.window_min_distance[1],
              cycle.window_min_distance[0],
              0.01 * cycle.window_max_distance[0]);
}

}  // namespace
}  // namespace covgame
