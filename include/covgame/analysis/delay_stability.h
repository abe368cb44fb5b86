// Linear stability of an equilibrium of the delayed games (docs/delay.md):
// the rightmost roots of the characteristic equation
//
//   det Delta(lambda) = 0,
//   Delta(lambda) = lambda I - A_0 - A_p e^{-lambda tau_p} - A_s e^{-lambda tau_s},
//
// where A_0 + A_p + A_s = FieldJacobian at the equilibrium and A_p (A_s)
// holds the columns that the agents' (adversaries') block reads with delay
// (docs/derivations.md, "Delayed information"):
//   A_0 = [[J_pp, 0], [0, J_ss]],  A_p = [[0, J_ps], [0, 0]],
//   A_s = [[0, 0], [J_sp, 0]].
// By the Schur complement, det Delta depends on e^{-lambda tau_p} and
// e^{-lambda tau_s} only through their product: the roots depend on the
// total delay tau_p + tau_s alone.
//
// Method: pseudospectral collocation of the infinitesimal generator of the
// solution semigroup on C([-tau_max, 0]) at the n + 1 Chebyshev points
// theta_j = tau_max (cos(j pi / n) - 1) / 2 (Breda, Maset, Vermiglio, SIAM
// J. Sci. Comput. 27 (2005) 482-495): the rows j >= 1 differentiate the
// interpolant (Chebyshev differentiation matrix), row 0 is the equation
// itself, u_0' = A_0 u_0 + A_p u(-tau_p) + A_s u(-tau_s) with the delayed
// values interpolated. Its rightmost eigenvalues converge spectrally to the
// rightmost roots; each is then refined by Newton's method on det Delta,
// lambda <- lambda - 1 / tr(Delta^{-1} Delta'), Delta' = I + tau_p A_p
// e^{-lambda tau_p} + tau_s A_s e^{-lambda tau_s}, until the step is below
// DelayRootOptions::newton_tol (1 + |lambda|).
#pragma once

#include <Eigen/Core>
#include <complex>
#include <functional>
#include <vector>

#include "covgame/game/game.h"

namespace covgame {

struct DelayBlocks {
  Eigen::MatrixXd A0;  // undelayed columns
  Eigen::MatrixXd Ap;  // read tau_p late (the agents' rows, the adversaries' columns)
  Eigen::MatrixXd As;  // read tau_s late (the adversaries' rows, the agents' columns)
};

// Splits a Jacobian whose first `agent_dims` coordinates are the agents'
// (2M for the 2-D game, 1 for the reduced game). Throws
// std::invalid_argument for a non-square J or agent_dims outside [0, rows].
DelayBlocks SplitJacobianByDelay(const Eigen::MatrixXd& J, int agent_dims);

// The blocks of the 2-D game at `state` (FieldJacobian, derivatives.h).
DelayBlocks GameDelayBlocks(const GameParameters& params, const GameState& state);

struct DelayRootOptions {
  // Chebyshev degree n of the collocation (matrix order d (n + 1)). The
  // rightmost roots of the paper's cases converge to 1e-13 by n = 16-24
  // (tests/analysis/delay_stability_test.cc); Newton does the rest.
  int chebyshev_degree = 20;
  int count = 6;              // rightmost roots returned (upper half-plane, Im >= 0)
  double newton_tol = 1e-12;  // relative Newton step at convergence
  int newton_iterations = 30;
};

struct CharacteristicRoot {
  std::complex<double> lambda;
  std::complex<double> generator_estimate;  // the collocation eigenvalue Newton started from
  double newton_step = 0.0;                 // |last Newton step|
  bool converged = false;                   // newton_step <= newton_tol (1 + |lambda|)
};

// det Delta(lambda) (as a complex number; for Newton, see above).
std::complex<double> CharacteristicDeterminant(const DelayBlocks& blocks,
                                               double tau_p,
                                               double tau_s,
                                               std::complex<double> lambda);

// The rightmost roots with Im >= 0, by decreasing real part, distinct; only
// roots where Newton converged are returned (a start that does not converge
// approximates no root).
// tau_p = tau_s = 0: the eigenvalues of A_0 + A_p + A_s, refined the same
// way. Throws std::invalid_argument for negative or non-finite delays,
// mismatched block sizes, chebyshev_degree < 2 or count < 1.
std::vector<CharacteristicRoot> RightmostCharacteristicRoots(const DelayBlocks& blocks,
                                                             double tau_p,
                                                             double tau_s,
                                                             const DelayRootOptions& options = {});

// ---- scan over the total delay ----

struct DelayLocus {
  double tau = 0.0;  // total delay tau_p + tau_s
  std::vector<CharacteristicRoot> roots;
};

// A crossing of the rightmost root through Re lambda = 0 between two grid
// points, located by bisection on tau to DelayScanOptions::tau_tol.
struct DelayCrossing {
  double tau = 0.0;
  double omega = 0.0;         // Im lambda of the crossing root (0: a real root)
  bool destabilising = true;  // Re lambda > 0 above tau
};

struct DelayScan {
  std::vector<DelayLocus> loci;  // on the grid, increasing tau
  std::vector<DelayCrossing> crossings;
  bool cancelled = false;  // DelayScanOptions::cancel stopped the scan; loci/crossings partial
};

struct DelayScanOptions {
  DelayRootOptions roots;
  double tau_tol = 1e-10;  // bisection width, relative to 1 + tau
  // Polled before each root computation (e.g. for SIGINT); when it returns
  // true the scan stops at once and returns what it has, with
  // DelayScan::cancelled set. Empty: never cancelled.
  std::function<bool()> cancel;
};

// The rightmost roots at `points` >= 2 total delays evenly spaced over
// [tau_lo, tau_hi] (0 <= tau_lo < tau_hi), computed with the whole delay on
// the agents (tau_p = tau, tau_s = 0; the roots depend on the sum only), and
// every sign change of the rightmost real part. Throws std::invalid_argument
// for a bad range or point count.
DelayScan ScanTotalDelay(const DelayBlocks& blocks,
                         double tau_lo,
                         double tau_hi,
                         int points,
                         const DelayScanOptions& options = {});

}  // namespace covgame
