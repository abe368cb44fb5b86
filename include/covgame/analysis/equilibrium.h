// Equilibria of the gradient descent-ascent dynamics and their analysis
// (paper, Sections 3-5): Newton's method on f(x) = 0, the local Nash test
// (eq. "Nash condition"), the linear stability of the equilibrium as a
// function of the gain ratio gamma = k_p / k_s, and the gammas where an
// eigenvalue crosses the imaginary axis (Hopf candidates, paper Fig.
// "Eigenvalues").
//
// Flat layout as GameState::Flatten(): x = [p_1; ...; p_M; s_1; ...; s_N].
//
// Every outcome of the numerics (no convergence, a singular Jacobian, an
// iterate leaving the domain) is a status value, never an exception.
// Exceptions are reserved for invalid arguments (documented per function).
#pragma once

#include <Eigen/Core>
#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "covgame/dynamics/simulation.h"
#include "covgame/game/game.h"

namespace covgame {

// ---------------------------------------------------------------- Newton ----

enum class NewtonStatus {
  kConverged,         // ||f(x)||_inf <= residual_tol
  kMaxIterations,     // max_iterations Newton steps without converging
  kSingularJacobian,  // the Jacobian's reciprocal condition number < kSingularRcond
  kLeftDomain,        // every trial point of a line search (or the start) had no
                      // partition: an agent outside Omega or coincident agents
  kLineSearchFailed,  // no step length >= min_step_length decreased ||f||^2
};

// "converged", "max_iterations", "singular_jacobian", "left_domain",
// "line_search_failed".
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

// -------------------------------------------------- stability vs gamma -----

// The gamma-independent part of the Jacobian: D = d(C - X)/dx, the
// FieldJacobian with k_p = k_s = 1. The field's Jacobian is
//   J(k_p, k_s) = diag(k_p I_{2M}, k_s I_{2N}) D.
Eigen::MatrixXd CentroidOffsetJacobian(const GameParameters& params, const GameState& state);

// Eigenvalues of J(gamma) = k_s diag(gamma I_n, I) D (units 1/time for the
// given k_s), n = agent_coordinates (the agents' rows of D: 2M in the plane,
// 1 for the 1-D game), ordered by decreasing real part, then decreasing
// imaginary part. Scaling: the scan holds k_s fixed and sets k_p = gamma k_s,
// so with k_s = 1 (all paper scenarios) the eigenvalues are those of
// diag(gamma I, I) D; for another k_s they are k_s times those.
Eigen::VectorXcd JacobianEigenvaluesAtGamma(const Eigen::MatrixXd& D,
                                            int agent_coordinates,
                                            double gamma,
                                            double k_s);

// One sample of the eigenvalue loci.
struct EigenvalueLociPoint {
  double gamma = 0.0;
  Eigen::VectorXcd eigenvalues;  // ordered as JacobianEigenvaluesAtGamma
};

// A gamma where an eigenvalue of J(gamma) crosses the imaginary axis.
struct Bifurcation {
  // "hopf": a complex pair crosses (|omega| > kRealEigenvalueImagTolerance
  // times the spectral radius); "real": a real eigenvalue crosses 0
  // (det J = 0).
  std::string type;
  double gamma = 0.0;
  double omega = 0.0;  // |Im lambda| of the crossing eigenvalue (0 for "real")
  // Re of the crossing eigenvalue at `gamma` (should be ~0: a check).
  double real_part = 0.0;
  // Eigenvalues with Re > 0 just below and just above `gamma`.
  int unstable_below = 0;
  int unstable_above = 0;
  // "stable_to_unstable_as_gamma_decreases" when unstable_below >
  // unstable_above, "stable_to_unstable_as_gamma_increases" otherwise.
  // ("stable" here means "one more stable pair", not necessarily all stable.)
  std::string direction;
};

// An eigenvalue with |Im| <= this times the spectral radius is real.
inline constexpr double kRealEigenvalueImagTolerance = 1e-9;

// Crossings are located to |gamma - gamma*| <= this (absolute, in gamma).
inline constexpr double kBifurcationGammaTolerance = 1e-10;

struct GammaScan {
  std::vector<EigenvalueLociPoint> loci;  // the grid
  std::vector<Bifurcation> bifurcations;  // increasing gamma
};

// Scans gamma over `gamma_grid` (increasing, > 0) and locates every crossing.
//
// Root finder. Let r_1(gamma) >= r_2(gamma) >= ... be the real parts of the
// eigenvalues of J(gamma), sorted with multiplicity. Each r_k is a continuous
// function of gamma (eigenvalues are continuous and sorting a multiset is
// continuous), unlike "the real part of eigenvalue number k" in the order an
// eigensolver returns. If the number n of eigenvalues with Re > 0 differs
// between two neighbouring grid points, n_lo != n_hi, then r_k with
// k = min(n_lo, n_hi) + 1 changes sign on that interval; TOMS 748
// (boost::math::tools::toms748_solve) brackets its root to
// kBifurcationGammaTolerance. The crossing eigenvalue is the one whose real
// part is r_k there: a complex pair (Hopf candidate, omega = |Im|) or a real
// eigenvalue. A change by more than 2 inside one grid interval (two crossings
// closer than the grid spacing) is split by refining the interval.
// Note det J(gamma) = gamma^n k_s^{dim} det D never changes sign for
// gamma > 0, so a real eigenvalue can only cross when det D = 0.
// Throws std::invalid_argument for a grid that is not increasing or not > 0.
GammaScan ScanGamma(const Eigen::MatrixXd& D,
                    int agent_coordinates,
                    double k_s,
                    const std::vector<double>& gamma_grid);

// gamma_points values log-spaced over [lo, hi] (0 < lo < hi, points >= 2).
std::vector<double> LogGammaGrid(double lo, double hi, int points);

// loci.csv of an analysis directory: the header "gamma,index,re,im" and one
// record per eigenvalue per grid point, numbers in shortest round-trip form.
std::string LociCsv(const std::vector<EigenvalueLociPoint>& loci);

// ------------------------------------------------------- whole pipeline ---

struct AnalysisOptions {
  double gamma_lo = 0.1;
  double gamma_hi = 10.0;
  int gamma_points = 400;
  // Pre-simulation: integrate from the initial state until ||f||_inf is below
  // this (then Newton polishes). 1e-3: inside the basin of quadratic
  // convergence on the paper's cases and reached in a fraction of the time
  // needed for 1e-9.
  double presolve_tol = 1e-3;
  NewtonOptions newton;
};

// Fraction of the pre-simulation's samples, at its end, averaged into the
// Newton start when the run did not converge (TrajectoryTailMean,
// simulation.h). For a limit cycle the mean is (close to) the centre of the
// orbit, which near a Hopf point is O(amplitude^2) from the equilibrium,
// closer than any point on the orbit; the last quarter holds several periods
// on the paper's cases. Sweeps of task "analyze" use the same start.
inline constexpr double kNewtonStartTailFraction = 0.25;

// How the Newton start was obtained.
enum class StartKind {
  kGivenState,              // AnalyzeScenario's `start`
  kSimulationConverged,     // simulation reached presolve_tol
  kSimulationNotConverged,  // t_end (cycle or slow) or failure: Newton from the
                            // tail average of the trajectory (the centre of a
                            // cycle), then from the last state if that fails
};

struct AnalysisResult {
  StartKind start_kind = StartKind::kGivenState;
  std::string start_description;               // one line for the summary
  GameState start;                             // the Newton start actually used
  std::optional<SimulationResult> simulation;  // the pre-simulation, with its samples
  NewtonResult newton;
  // Set iff newton.status == kConverged.
  std::optional<GameEvaluation> evaluation;
  std::optional<NashClassification> nash;
  double gamma = 0.0;            // the scenario's k_p / k_s
  Eigen::VectorXcd eigenvalues;  // of J at the scenario's gains
  bool stable = false;           // all Re < 0
  GammaScan scan;
};

// The whole `covgame analyze` pipeline: pre-simulation (unless `start` is
// given), Newton, and at a converged equilibrium the Nash test, the
// eigenvalues at the scenario's gains and the gamma scan.
// Throws std::invalid_argument for invalid options or a `start` of the wrong
// size; outcomes are in the result.
AnalysisResult AnalyzeGame(const GameParameters& params,
                           const GameState& initial,
                           const SimulationOptions& simulation,
                           const std::optional<GameState>& start,
                           const AnalysisOptions& options = {});

}  // namespace covgame
