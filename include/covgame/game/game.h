// The adversarial coverage game at one state (P, S): Voronoi cells, the
// payoff H, masses and centroids, the gradient descent-ascent field and the
// Lyapunov decomposition of dH/dt (paper, Sections 2-3).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <vector>

#include "covgame/geometry/clipped_voronoi.h"
#include "covgame/geometry/convex_polygon.h"
#include "covgame/geometry/types.h"

namespace covgame {

// A static importance density iota(q) = w0 + sum_l omega_l phi_l(q) on the
// domain, phi_l the isotropic Gaussian of centre mu_l and spread sigma_l
// (eq. phij's form). It does not move. The agents cover
// phibar = sum_j phi_j + iota; the adversaries still ascend only their own
// risk terms (docs/derivations.md, "Static importance density").
struct ImportanceDensity {
  double uniform = 0.0;         // w0 >= 0
  Points centers;               // mu_l
  std::vector<double> weights;  // omega_l > 0
  std::vector<double> sigma;    // sigma_l, in the accepted sigma range of the domain

  bool empty() const { return uniform == 0.0 && centers.empty(); }
};

// Parameters of the game that do not change along a trajectory.
struct GameParameters {
  ConvexPolygon domain;
  double k_p = 1.0;           // agents' gain (eq. up)
  double k_s = 1.0;           // adversaries' gain (eq. us)
  std::vector<double> sigma;  // sigma_j, Sigma_j = sigma_j^2 I; one per adversary
  // (The members below have default initialisers, so brace-initialising the
  // four above leaves them at "none".)
  // Per-agent and per-adversary gain weights w^p_i, w^s_j: agent i moves with
  // gain k_p w^p_i and adversary j with k_s w^s_j. Empty means every weight
  // is 1; otherwise one positive weight per agent (adversary). k_p and k_s
  // stay the common factors, so gamma = k_p / k_s scans (analyze, bifurcate,
  // sweeps) scale every agent's gain by the same factor.
  std::vector<double> agent_gain_weight = {};
  std::vector<double> adversary_gain_weight = {};
  // Speed limits u^p_max, u^s_max: each velocity u is saturated to
  // min(1, u_max / |u|) u. +inf (the default) means no limit.
  double agent_max_speed = std::numeric_limits<double>::infinity();
  double adversary_max_speed = std::numeric_limits<double>::infinity();
  // The static importance density the agents cover with the threat (none by
  // default).
  ImportanceDensity importance = {};

  // Optional full covariances Sigma_j (eq. phij), one SPD 2x2 matrix per
  // adversary. Empty: Sigma_j = sigma_j^2 I, computed exactly as without this
  // field. Non-empty: the game uses Sigma_j and not sigma (which then holds
  // only a display scale, by convention (det Sigma_j)^{1/4}, and may be
  // empty); the checks of EvaluateGame apply to the eigenvalues of Sigma_j.
  std::vector<Eigen::Matrix2d> covariance = {};

  // The gain of agent i, k_p w^p_i, and of adversary j, k_s w^s_j.
  double AgentGain(int i) const {
    return agent_gain_weight.empty() ? k_p : k_p * agent_gain_weight[static_cast<size_t>(i)];
  }
  double AdversaryGain(int j) const {
    return adversary_gain_weight.empty() ? k_s
                                         : k_s * adversary_gain_weight[static_cast<size_t>(j)];
  }
  bool HasSpeedLimit() const {
    return agent_max_speed < std::numeric_limits<double>::infinity() ||
           adversary_max_speed < std::numeric_limits<double>::infinity();
  }
};

// The saturation of a velocity u to the speed limit u_max (eq. of the speed
// limit in docs/derivations.md): min(1, u_max / |u|) u. Continuous in u,
// with a kink (a jump of its derivative) on the sphere |u| = u_max.
Vec2 SaturateVelocity(const Vec2& u, double max_speed);

// The accepted range of sigma_j, relative to the domain's diameter D. The
// closed forms (gaussian_moments.h) work in the frame z = (q - s) / sigma,
// and the adversaries' blocks of the derivatives (derivatives.h) are
// differences of terms larger than themselves by (D / sigma)^2 (small sigma)
// or (sigma / D)^2 (large sigma), so they lose about eps (D / sigma)^2 or
// eps (sigma / D)^2 of relative accuracy. Over [1e-4, 1e4] D the field
// and the analytic Jacobian agree with central differences to 4e-8 relative;
// at 1e5 D the Jacobian is off by 6e-6 and at 1e7 D by 4 %, and far beyond
// (sigma^2 underflowing or (D / sigma)^2 overflowing, near 1e-150 D and 1e65 D)
// masses and velocities are zero, NaN or wrong. The paper's cases have
// sigma ~ 0.1 D.
inline constexpr double kMinSigmaToDiameter = 1e-4;
inline constexpr double kMaxSigmaToDiameter = 1e4;
// A covariance Sigma_j must have sqrt(lambda_min) and sqrt(lambda_max) in the
// same range, and a condition number at most kMaxCovarianceCondition
// (anisotropic_gaussian.h).

// The accepted range of the gains k_p and k_s. The gains only scale the
// field, its Jacobian and dH/dt (which is k m |c - p|^2, up to N D^2 k),
// so any gain is exact until a product overflows or underflows; with
// coordinates up to kMaxCoordinate (lengths cubed up to 1e300), 1e+-100
// keeps every product of a gain and lengths within double range.
inline constexpr double kMinGain = 1e-100;
inline constexpr double kMaxGain = 1e100;

// Largest accepted |coordinate| of a domain vertex: the third moments of the
// Gaussians (gaussian_moments.h) scale as length^3, which stays below 1e300.
inline constexpr double kMaxCoordinate = 1e100;

// State x = [P; S].
struct GameState {
  Points p;  // p_i, i = 1..M
  Points s;  // s_j, j = 1..N

  int M() const { return static_cast<int>(p.size()); }
  int N() const { return static_cast<int>(s.size()); }
  // Flat layout [p1x, p1y, ..., pMx, pMy, s1x, s1y, ..., sNx, sNy].
  Eigen::VectorXd Flatten() const;
  static GameState Unflatten(const Eigen::VectorXd& x, int M, int N);
};

// Pairs whose contribution is provably below this fraction of both totals
// they enter (m_i and sum_i m_hat_ij) are skipped.
inline constexpr double kPairSkipRatio = 1e-16;

// Integrals of one (cell i, adversary j) pair.
struct PairQuantities {
  int i = 0;
  int j = 0;
  double m = 0.0;             // m_ij = \int_{V_i} phi_j
  double m_hat = 0.0;         // m_hat_ij = \int_{V_i} f(r_i) phi_j, f(r) = r^2 (eq. f)
  Vec2 c_hat = Vec2::Zero();  // c_hat_ij = \int_{V_i} q f(r_i) phi_j / m_hat_ij
};

// Everything the game defines at one state.
struct GameEvaluation {
  std::vector<VoronoiCell> cells;  // V_i (eq. Voronoi)
  double H = 0.0;                  // eq. H
  std::vector<double> mass_p;      // m_i = \int_{V_i} phibar
  Points centroid_p;               // c^p_i = \int_{V_i} q phibar / m_i
  // The (cell i, adversary j) pairs that were integrated, ordered by i then j.
  // Pairs not listed are provably negligible: their mass and weighted mass are
  // below kPairSkipRatio times the cell's mass m_i and below kPairSkipRatio
  // times the adversary's weighted mass sum_i m_hat_ij (see game.cc).
  std::vector<PairQuantities> pairs;
  std::vector<double> weighted_mass_s;  // sum_i m_hat(i, j)
  Points centroid_s;                    // c^s_j (eq. csj)
  // With gains k_p w^p_i, k_s w^s_j and the speed limits (GameParameters),
  //   u^p_i = sat(k_p w^p_i (c^p_i - p_i), u^p_max)                      (eq. up)
  //   u^s_j = sat(k_s w^s_j (c^s_j - s_j), u^s_max)                      (eq. us)
  // (sat = SaturateVelocity; without weights and limits u^p_i = k_p (c^p_i - p_i)).
  Points velocity_p;
  Points velocity_s;
  Points grad_H_p;  // dH/dp_i = -2 m_i (c^p_i - p_i)                       (eq. gradH)
  Points grad_H_s;  // dH/ds_j = Sigma_j^{-1} sum_i m_hat_ij (c^s_j - s_j)  (eq. gradHs3)
  // dH/dt = dHdt_agents + dHdt_adversaries along the field (eq. Hdots1):
  //   dHdt_agents      = sum_i dH/dp_i . u^p_i = -2 k_p sum_i w^p_i m_i |c^p_i - p_i|^2,
  //   dHdt_adversaries = sum_j dH/ds_j . u^s_j
  //                    =  k_s sum_j w^s_j (sum_i m_hat_ij) |c^s_j - s_j|^2_{Sigma_j^{-1}},
  // the second forms without speed limits (with them, the first forms hold);
  // |x|^2_{Sigma^{-1}} = x^T Sigma^{-1} x (|x|^2 / sigma_j^2 when isotropic).
  double dHdt_agents = 0.0;
  double dHdt_adversaries = 0.0;
  // The common-factor ratio gamma = k_p / k_s at which dH/dt = 0 at this
  // state, for the unsaturated field (a speed limit is ignored here):
  //   sum_j w^s_j (sum_i m_hat_ij)|c^s_j - s_j|^2_{Sigma_j^{-1}}
  //     / (2 sum_i w^p_i m_i |c^p_i - p_i|^2).
  // (eq. gammac of the paper without its missing factor 2, with the gain
  // weights; docs/derivations.md.)
  // +inf when the agents are exactly centroidal and the adversaries are not;
  // NaN-free: 0 when both sums vanish.
  double lyapunov_ratio = 0.0;
  // Cells whose mass underflowed to 0 (every adversary farther than about
  // 38 sigma): their centroid is set to the site and their velocity to 0.
  // Never with a uniform importance w0 > 0, where m_i >= w0 |V_i| > 0.
  int underflow_cells = 0;
};

// Evaluates the game. Throws std::invalid_argument for a state that has no
// partition (an agent outside the domain, coincident agents, a NaN
// coordinate), for M = 0 or N = 0, mismatched sizes (sigma.size() != N,
// covariance neither empty nor of size N, a non-empty gain weight list whose
// size is not M or N), a covariance that is not SPD or too ill-conditioned
// (GaussianCovariance::FromMatrix), a gain weight outside [kMinGain,
// kMaxGain], a speed limit that is not > 0 (NaN), an importance density with
// w0 < 0, mismatched sizes, a weight <= 0 or a sigma_l outside the accepted
// range of sigma_j, a sigma_j (or sqrt of an eigenvalue of Sigma_j) outside
// [kMinSigmaToDiameter, kMaxSigmaToDiameter] D or a gain outside [kMinGain,
// kMaxGain] (the messages give the range). Never returns a non-finite H,
// mass, centroid or velocity.
//
// EvaluateGame evaluates through a GameEvaluator of the calling thread (one
// per thread, created on the thread's first call, its buffers kept until
// the thread ends and as large as the largest game evaluated there), so
// that repeated calls reuse its buffers; only the returned GameEvaluation
// is allocated anew.
GameEvaluation EvaluateGame(const GameParameters& params, const GameState& state);

// Repeated evaluation of the game without per-evaluation allocations: the
// evaluator keeps the buffers of every pass (Voronoi scratch, shared-edge
// table and caches, pair lists) from one evaluation to the next, and
// Evaluate(params, state, out) overwrites every field of `out` in place, so
// that its vectors keep their capacity too. For a game whose sizes do not
// grow, a repeated evaluation allocates only: inside the pair integrals
// that build scratch polygons (an adversary with a covariance; a pair sent
// to the moments about the site, moments_about_point.h); for more than 10
// agents or adversaries (k-d trees; from 17 agents the Voronoi's too); and
// for passes split over threads (M > 128).
//
// Results are bitwise those of EvaluateGame, for any history of the
// evaluator and any thread count; errors are the same (after an error, `out`
// holds partial results and the evaluator stays usable). One evaluator must
// not be used by two threads at once.
class GameEvaluator {
 public:
  GameEvaluator();
  ~GameEvaluator();
  GameEvaluator(GameEvaluator&&) noexcept;
  GameEvaluator& operator=(GameEvaluator&&) noexcept;

  void Evaluate(const GameParameters& params, const GameState& state, GameEvaluation& out);
  GameEvaluation Evaluate(const GameParameters& params, const GameState& state);

 private:
  struct Workspace;
  std::unique_ptr<Workspace> workspace_;
};

// The closed-loop field f(x) = [k_p (C^p - P); k_s (C^s - S)] in the flat
// layout of GameState::Flatten(). Same errors as EvaluateGame. Evaluates
// into a GameEvaluation kept, with a GameEvaluator, per thread (the ODE
// integrators, Newton's method and the sweeps call it once per field
// evaluation), so a repeated call allocates only the returned vector.
Eigen::VectorXd GameField(const GameParameters& params, const GameState& state);

}  // namespace covgame
