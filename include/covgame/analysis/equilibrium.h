// Equilibria of the gradient descent-ascent dynamics (paper, Sections 3-5):
// Newton's method on f(x) = 0 and the local Nash test (eq. "Nash
// condition"). Their linear stability against gamma is stability.h, the
// whole `covgame analyze` pipeline pipeline.h.
//
// Flat layout as GameState::Flatten(): x = [p_1; ...; p_M; s_1; ...; s_N].
//
// Every outcome of the numerics (no convergence, a singular Jacobian, an
// iterate leaving the domain) is a status value, never an exception.
// Exceptions are reserved for invalid arguments (documented per function).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "covgame/game/game.h"

namespace covgame {

// ---------------------------------------------------------------- Newton ----

enum class NewtonStatus {
  kConverged,         // ||f(x)||_inf <= residual_tol
  kMaxIterations,     // max_iterations Newton steps without converging
  kSingularJacobian,  // the Jacobian's reciprocal condition number < kSingularRcond
  kLeftDomain,        // every trial point of a line search (or the start) had no
                      // partition: an agent outside Omega or coincident agents
                      // (also a NaN start, or parameters EvaluateGame rejects)
  kLineSearchFailed,  // no step length >= min_step_length decreased ||f||^2
  kCancelled,         // NewtonOptions::cancel returned true (e.g. Ctrl-C)
};

// "converged", "max_iterations", "singular_jacobian", "left_domain",
// "line_search_failed", "cancelled".
const char* ToString(NewtonStatus status);

// A Jacobian whose reciprocal condition number (1-norm estimate of LU) is
// below this is treated as singular: the Newton step would carry no correct
// digit (rcond ~ 1e-14 means a relative error ~1e-2 in the step at the
// field's ~1e-16 relative rounding).
inline constexpr double kSingularRcond = 1e-14;

struct NewtonOptions {
  // Stop when ||f(x)||_inf <= residual_tol (units length/time). The field is
  // computed to ~1e-14 relative of the positions (~1e2 in the paper's
  // scenarios) times the gains, so ~1e-12 is the attainable floor; 1e-10
  // leaves two digits of margin.
  double residual_tol = 1e-10;
  int max_iterations = 50;
  // Armijo constant c of the sufficient-decrease test
  //   phi(x + t d) <= (1 - 2 c t) phi(x),  phi = ||f||_2^2 / 2,
  // for the Newton direction d (phi'(0) = -2 phi(x)). 1e-4: the customary
  // value (Nocedal-Wright, Sec. 3.1), accepts any step that gives a
  // decrease proportional to the model's.
  double armijo = 1e-4;
  // Backtracking halves t; it gives up below this step length.
  double min_step_length = 1e-10;
  // Polled before every Newton step (one Jacobian and its LU) and every
  // trial point of the line search (one field evaluation), so a request is
  // seen within one of those (~1 ms for 3-vs-3); true ends the solve with
  // kCancelled and the last accepted iterate. Empty: never cancelled.
  std::function<bool()> cancel;
};

struct NewtonResult {
  NewtonStatus status = NewtonStatus::kMaxIterations;
  std::string reason;     // empty when converged
  GameState state;        // final iterate (the start if no step was taken)
  double residual = 0.0;  // ||f(state)||_inf (+inf if the start has no partition)
  int iterations = 0;     // Newton steps taken
  // ||f||_inf at the start and after each step (size iterations + 1).
  std::vector<double> residual_history;
};

// Newton's method with backtracking line search on ||f||^2 (Nocedal-Wright,
// Algorithm 3.1 with the Newton direction, Sec. 11.2):
//   J(x_n) d_n = -f(x_n),   x_{n+1} = x_n + t_n d_n,
// t_n the first of 1, 1/2, 1/4, ... satisfying the Armijo test. J is the
// analytic FieldJacobian (derivatives.h); near a regular root the iteration
// converges quadratically with t_n = 1. A trial point without a Voronoi
// partition counts as a failed trial (its phi is +inf).
// Throws std::invalid_argument for invalid options or sizes.
NewtonResult SolveEquilibrium(const GameParameters& params,
                              const GameState& start,
                              const NewtonOptions& options = {});

// ---------------------------------------------------- Nash classification ---

enum class NashClass {
  kLocalNash,   // H_pp > 0 and H_ss < 0 (strict, beyond tolerance)
  kNotNash,     // some eigenvalue has the wrong sign beyond tolerance
  kDegenerate,  // no wrong sign beyond tolerance, but some eigenvalue within it of 0
};

// "local_nash", "not_nash", "degenerate".
const char* ToString(NashClass nash);

// Relative tolerance of the Nash test. An eigenvalue lambda of a block B is
// "zero" when |lambda| <= kNashRelativeTolerance * max_k |lambda_k(B)|.
// Why 1e-8: at a Newton-polished equilibrium (residual ~1e-12 relative to the
// positions) the Hessian, a smooth function of the state, is accurate to
// ~1e-10 relative to its largest entry; 1e-8 is two digits above that, so a
// reported sign is never an artefact of the equilibrium's position error,
// while an eigenvalue 1e-8 of the largest is treated as a genuine zero.
inline constexpr double kNashRelativeTolerance = 1e-8;

struct NashClassification {
  NashClass nash = NashClass::kDegenerate;
  // Eigenvalues (ascending) of H_pp = d^2H/dP^2 (2M x 2M) and
  // H_ss = d^2H/dS^2 (2N x 2N), the diagonal blocks of HessianH.
  Eigen::VectorXd pp_eigenvalues;
  Eigen::VectorXd ss_eigenvalues;
  double pp_tolerance = 0.0;  // kNashRelativeTolerance * max |pp eigenvalue|
  double ss_tolerance = 0.0;
};

// Second-order local Nash test (eq. "Nash condition") at `state`, meaningful
// at an equilibrium: local_nash when every eigenvalue of H_pp is > pp_tol and
// every eigenvalue of H_ss is < -ss_tol; not_nash when some eigenvalue of H_pp
// is < -pp_tol or some eigenvalue of H_ss is > ss_tol; degenerate otherwise.
// Same errors as EvaluateGame.
NashClassification ClassifyNash(const GameParameters& params, const GameState& state);

}  // namespace covgame
