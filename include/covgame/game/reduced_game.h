// The reduced one-dimensional game of the paper's Section 4 ("Nash Equilibria
// and Bifurcation Analysis"): one agent p and one adversary s on [a, b],
//
//   H(p, s) = \int_a^b (x - p)^2 phi(x; s) dx,                    (eq. H2d)
//   phi(x; s) = exp(-(x - s)^2 / (2 sigma^2)) / (sqrt(2 pi) sigma),
//
// with the gradient dynamics                                        (eq. 2d)
//
//   pdot = k_p (c^p(s) - p),      c^p = \int x phi / \int phi,
//   sdot = k_s (c^s(p, s) - s),   c^s = \int x (x-p)^2 phi / \int (x-p)^2 phi.
//
// Everything here is closed form: Gaussian moments over an interval are
// regularized incomplete gamma functions (integrals/interval_moments.h), so
// there is no quadrature and no grid. The derivations, how each formula was checked, and
// where the paper's formulas are wrong are in docs/derivations.md (section 6)
// and tests/game/reduced_game_test.cc.
//
// Symbols (paper -> code): epsilon = (b - a) / (2 sigma) -> epsilon;
// mu_k (eq. muk) -> TruncatedNormalMoment(k, epsilon); m -> mass;
// c^p -> centroid_p; \hat m -> mass_hat; c^s -> centroid_s;
// gamma = k_p / k_s -> gamma; the Hopf threshold mu_4/mu_2 - 1 (the paper
// reuses the name gamma_c of eq. gammac for it) -> gamma_hopf.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <optional>
#include <vector>

#include "covgame/integrals/interval_moments.h"

namespace covgame {

// epsilon_c: the unique positive root of H_ss(epsilon) = mu_4 - mu_2 (paper,
// remark after the local-Nash proposition, "epsilon_c ~ 1.37"). Computed once
// by TOMS 748 on the bracket [1, 2] (H_ss(1) < 0 < H_ss(2)) to an interval of
// relative width ~1e-15. For 0 < epsilon < epsilon_c, H_ss < 0 (local Nash);
// for epsilon > epsilon_c, H_ss > 0 and a Hopf bifurcation exists.
double EpsilonCritical();

// H_ss at the midpoint as a function of epsilon: mu_4(epsilon) - mu_2(epsilon)
// (eq. HessianH2, lower-right entry). Its derivative is
// 2 epsilon^2 (epsilon^2 - 1) psi(epsilon).
double MidpointHessianSS(double epsilon);

// Analysis of the reduced game at its symmetric fixed point
// p = s = (a + b)/2 (eq. "2d fixed point"). All matrices are ordered (p, s).
struct ReducedGameMidpoint {
  double epsilon = 0.0;                    // (b - a) / (2 sigma), dimensionless
  double mu0 = 0.0, mu2 = 0.0, mu4 = 0.0;  // eq. muk at epsilon
  double epsilon_c = 0.0;                  // EpsilonCritical()
  double gamma = 0.0;                      // k_p / k_s
  // mu_4/mu_2 - 1 = dc^s/ds - 1: tr J = 0 at gamma = gamma_hopf (eq. trJ).
  // Positive iff epsilon > epsilon_c. (The paper's "mu_4/mu_0 - 1" is a typo.)
  double gamma_hopf = 0.0;
  // Hessian of H (eq. HessianH2, verified):
  //   [[2 mu0, -2 mu2], [-2 mu2, mu4 - mu2]]   (dimensionless).
  Eigen::Matrix2d hessian = Eigen::Matrix2d::Zero();
  // det of `hessian`, in the cancellation-free form
  //   2 mu0 (mu4 - mu2) - 4 mu2^2 = -4 epsilon psi(epsilon) (epsilon^2 mu0 - 2 mu2)
  // (eq. detH), which is < 0 for all epsilon > 0 and -> 0^- as epsilon -> inf.
  double det_hessian = 0.0;
  // Jacobian of the field (eq. Jacobian2, verified), units 1/time:
  //   [[-k_p, k_p mu2/mu0], [-2 k_s, k_s (mu4/mu2 - 1)]].
  Eigen::Matrix2d jacobian = Eigen::Matrix2d::Zero();
  double trace = 0.0;  // tr J = k_s (gamma_hopf - gamma)   (eq. trJ)
  // det J = k_p k_s det_factor (eq. detJ, eq. detJrewrite), with
  //   det_factor = 1 + 2 mu2/mu0 - mu4/mu2
  //              = 2 epsilon psi(epsilon) (epsilon^2 mu0 - 2 mu2) / (mu0 mu2),
  // evaluated in the second (cancellation-free) form. It is > 0 for every
  // epsilon > 0 but decays like exp(-epsilon^2/2): ~1.5e-19 at epsilon = 10
  // and it underflows to 0 in double precision for epsilon > ~38.
  double det_factor = 0.0;
  double det = 0.0;
  // Strict second-order local Nash condition (eq. "Nash condition" with strict
  // inequalities): H_pp = 2 mu0 > 0 and H_ss = mu4 - mu2 < 0, which holds
  // iff epsilon < epsilon_c.
  bool local_nash = false;
  // Angular frequency omega = sqrt(det J) of the eigenvalues +-i omega at
  // gamma = gamma_hopf, i.e. k_s sqrt(gamma_hopf det_factor). Present iff
  // gamma_hopf > 0 (epsilon > epsilon_c); for epsilon <= epsilon_c there is no
  // positive gamma with tr J = 0 and the fixed point is stable for all gamma.
  std::optional<double> hopf_angular_frequency;
};

// Closed-form analysis of the midpoint for the game on [a, b] with Gaussian
// width sigma and gains k_p, k_s (units 1/time).
// Throws std::invalid_argument unless a < b (both finite), sigma > 0,
// k_p > 0, k_s > 0 (all finite).
ReducedGameMidpoint AnalyzeReducedGame(double a, double b, double sigma, double k_p, double k_s);

// ---- Delayed information (docs/delay.md, docs/derivations.md) ----
//
// With p' = k_p (c^p(s(t - tau_p)) - p(t)) and
// s' = k_s (c^s(p(t - tau_s), s(t)) - s(t)), the linearisation at the
// midpoint splits the Jacobian J above by which state is delayed:
//   A_0 = [[-k_p, 0], [0, k_s delta]],  A_p = [[0, k_p mu2/mu0], [0, 0]],
//   A_s = [[0, 0], [-2 k_s, 0]],        delta = gamma_hopf,
// and det(lambda I - A_0 - A_p e^{-lambda tau_p} - A_s e^{-lambda tau_s}) is
// the quasi-polynomial
//   Delta(lambda) = (lambda + k_p)(lambda - k_s delta) + k_p k_s D e^{-lambda tau},
// D = 2 mu2/mu0, tau = tau_p + tau_s: only the total delay enters.
// Delta(i omega) = 0 with omega > 0 (a Hopf crossing) needs
//   |i omega + k_p|^2 |i omega - k_s delta|^2 = (k_p k_s D)^2   (frequency eq.)
// i.e. omega^2 = u, u^2 + (k_p^2 + k_s^2 delta^2) u + k_p^2 k_s^2 (delta^2 - D^2) = 0,
// which has one positive root iff |delta| < D, and then
//   cos(omega tau) = (omega^2 + k_p k_s delta) / (k_p k_s D),
//   sin(omega tau) = omega (k_p - k_s delta) / (k_p k_s D),
// so tau_n = (theta + 2 pi n) / omega, theta in [0, 2 pi), n = 0, 1, ...
// Every crossing moves a pair of roots into Re lambda > 0 (the derivative of
// the frequency polynomial at u is 2u + k_p^2 + k_s^2 delta^2 > 0).
struct ReducedDelayCrossings {
  double gamma = 0.0;     // k_p / k_s
  double delta = 0.0;     // gamma_hopf = mu4/mu2 - 1
  double coupling = 0.0;  // D = 2 mu2/mu0
  // Without delay: tr J < 0 and det J > 0 (gamma > gamma_hopf; det J > 0
  // always).
  bool stable_without_delay = false;
  // Present iff |delta| < D: the crossing frequency (1/time) and phase
  // theta = omega tau_0 in [0, 2 pi).
  std::optional<double> omega;
  double theta = 0.0;
  // tau_0 < tau_1 < ...: the total delays tau_p + tau_s at which a pair of
  // roots crosses the imaginary axis (as many as asked for; empty without
  // omega).
  std::vector<double> tau;
  // The smallest total delay that destabilises: tau_0 when stable without
  // delay and omega exists; +inf when stable for every delay; 0 when
  // already unstable without delay.
  double critical_delay = 0.0;
};

// The crossings above for the game on [a, b]; `count` >= 1 delays tau_n.
// Throws std::invalid_argument as AnalyzeReducedGame, or for count < 1.
ReducedDelayCrossings ReducedGameDelayCrossings(
    double a, double b, double sigma, double k_p, double k_s, int count = 3);

// Number of characteristic roots with Re lambda > 0 at total delay tau >= 0
// (2 if unstable without delay, plus 2 per crossing tau_n < tau).
int ReducedGameUnstableRoots(const ReducedDelayCrossings& crossings, double tau);

// Delta(lambda) and Delta'(lambda) of the quasi-polynomial above at the
// midpoint of `midpoint` (AnalyzeReducedGame), total delay tau.
std::complex<double> ReducedGameCharacteristic(const ReducedGameMidpoint& midpoint,
                                               double k_p,
                                               double k_s,
                                               double tau,
                                               std::complex<double> lambda,
                                               std::complex<double>* derivative = nullptr);

// All game quantities at an arbitrary (p, s) (p and s may also lie outside
// [a, b]; the integration domain is always [a, b]). Ordering is (p, s).
struct ReducedGameEvaluation {
  double H = 0.0;           // \int (x-p)^2 phi                 (eq. H2d)
  double mass = 0.0;        // m = \int phi
  double centroid_p = 0.0;  // c^p = \int x phi / m
  double mass_hat = 0.0;    // \hat m = \int (x-p)^2 phi  (= H)
  double centroid_s = 0.0;  // c^s = \int x (x-p)^2 phi / \hat m
  // (H_p, H_s) = (-2 m (c^p - p), \hat m (c^s - s) / sigma^2)  (eq. gradH2d1)
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();
  // (pdot, sdot) = (k_p (c^p - p), k_s (c^s - s))                 (eq. 2d)
  Eigen::Vector2d field = Eigen::Vector2d::Zero();
  // Centroid derivatives (eq. gradients1; valid for every (p, s)):
  //   dc^p/dp = 0, dc^p/ds = Var_phi(x)/sigma^2,
  //   dc^s/ds = Var_{\hat phi}(x)/sigma^2,
  //   dc^s/dp = 2 (M1 M3 - \hat m^2) / \hat m^2, M_j = \int (x-p)^j phi.
  double dcp_dp = 0.0, dcp_ds = 0.0, dcs_dp = 0.0, dcs_ds = 0.0;
  // d(field)/d(p, s) = [[-k_p, k_p dcp_ds], [k_s dcs_dp, k_s (dcs_ds - 1)]]
  // (eq. Jacobian1, exact for every (p, s)).
  Eigen::Matrix2d jacobian = Eigen::Matrix2d::Zero();
  // Hessian of H, exact for every (p, s):
  //   H_pp = 2 m,
  //   H_ps = -(2/sigma^2) \int (x-p)(x-s) phi,
  //   H_ss = (1/sigma^2) \int (x-p)^2 ((x-s)^2/sigma^2 - 1) phi.
  // (The paper's eq. HessianH equals this only where c^p = p and c^s = s.)
  Eigen::Matrix2d hessian = Eigen::Matrix2d::Zero();
};

// Evaluates ReducedGameEvaluation at (p, s).
// Throws std::invalid_argument for a >= b, sigma <= 0, k_p <= 0, k_s <= 0 or
// non-finite input, and std::domain_error if the Gaussian mass in [a, b]
// underflows (|s - [a,b]| > ~37 sigma), where the centroids are undefined.
// Accuracy: ~1e-15 relative for the midpoint-like configurations; when s lies
// many sigma outside [a, b] the variances dc/ds lose digits to cancellation
// (about log10((distance/sigma)^2) of them).
ReducedGameEvaluation EvaluateReducedGame(
    double a, double b, double sigma, double k_p, double k_s, double p, double s);

}  // namespace covgame
