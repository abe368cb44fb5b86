// Analytic first derivatives of the closed-loop field and second derivatives
// of the payoff H (paper, Appendices B and C, re-derived; the differences from
// the paper are listed in docs/derivations-jacobian.md).
//
// Flat layout as GameState::Flatten(): x = [p_1; ...; p_M; s_1; ...; s_N].
//
// Field (eqs. up, us):  f(x) = [k_p (C^p - P); k_s (C^s - S)].
// Payoff (eq. H):       H = sum_i \int_{V_i} |q - p_i|^2 phibar dq.
//
// Both are assembled from exact closed forms: central Gaussian moments of
// orders 0..3 over each cell (GaussianPolygonMoments), fourth moments
// \int (q-s)(q-s)^T |q-s|^2 phi derived from them by the divergence theorem,
// and line integrals along the cell edges (GaussianSegmentIntegrals) for the
// moving Voronoi boundaries (Leibniz/Reynolds transport terms). No numerical
// differentiation and no quadrature.
//
// Where the result is a derivative. The formulas differentiate H and f on the
// open set of states where the combinatorial structure of the clipped Voronoi
// partition (eq. Voronoi) is constant; there f and H are real-analytic.
// Topology changes -- four or more sites on a common circle whose centre lies
// in Omega (a Voronoi vertex of degree 4), or a Voronoi vertex crossing the
// boundary of Omega / a domain vertex -- happen where a cell edge has length
// zero, so the edge terms vanish continuously from both sides: f stays C^1
// and H stays C^2, but the second derivatives of f (third of H) jump there,
// and finite differences whose step straddles such a state converge only at
// first order. Coincident sites (p_i = p_k) are outside the domain of
// definition: the bisector and the factor 1 / |p_k - p_i| of the boundary
// velocity are undefined, and ComputeClippedVoronoi throws.
//
// Negligible pairs: exactly the (cell, adversary) pairs that EvaluateGame
// integrates are differentiated (GameEvaluation::pairs), so the result is the
// derivative of the computed field up to the kPairSkipRatio bound.
// Underflow: a cell with m_i = 0 (or an adversary with sum_i m_hat_ij = 0) has
// its velocity set to zero by EvaluateGame, so its Jacobian rows are zero.
#pragma once

#include <Eigen/Core>

#include "covgame/game/game.h"

namespace covgame {

// df/dx, (2M + 2N) x (2M + 2N). With b_i = c^p_i - p_i, d_ik = |p_k - p_i|,
// n_ik = (p_k - p_i) / d_ik and e_ik the edge of V_i shared with V_k:
//   dc^p_i/dp_i = (1/m_i) sum_k \int_{e_ik} (q - c^p_i)(q - p_i)^T phibar dl / d_ik,
//   dc^p_i/dp_k = (1/m_i)       \int_{e_ik} (q - c^p_i)(p_k - q)^T phibar dl / d_ik,
//   dc^p_i/ds_j = (1/(m_i sigma_j^2)) \int_{V_i} (q - c^p_i)(q - s_j)^T phi_j,
//   dc^s_j/dp_k = -(2/W_j) \int_{V_k} (q - c^s_j)(q - p_k)^T phi_j,
//   dc^s_j/ds_j = (1/(W_j sigma_j^2)) sum_i \int_{V_i} |q-p_i|^2 (q - c^s_j)(q - s_j)^T phi_j,
//   dc^s_j/ds_l = 0 (l != j),          W_j = sum_i m_hat_ij,
// and df/dx = [k_p (dC^p/dP - I), k_p dC^p/dS; k_s dC^s/dP, k_s (dC^s/dS - I)].
// With per-member gains the rows of agent i (adversary j) use k_p w^p_i
// (k_s w^s_j); with a speed limit a saturated member's two rows are
// multiplied by d sat / du = (u_max / |u|) (I - uhat uhat^T) at its
// unsaturated velocity u (the identity at or inside the limit); with an
// importance density phibar includes it in m_i, c^p_i and the edge integrals
// (docs/derivations.md, sections 8-10).
// With a covariance Sigma_j (GameParameters::covariance) every 1/sigma_j^2
// becomes Sigma_j^{-1}, multiplied on the right of the integral
// (docs/derivations.md, "Anisotropic covariances").
// Same errors as EvaluateGame.
Eigen::MatrixXd FieldJacobian(const GameParameters& params, const GameState& state);

// The Hessian of H (eq. hessian), (2M + 2N) x (2M + 2N), symmetric:
//   [H_pp]_ii = 2 m_i I - 2 sum_k \int_{e_ik} (q - p_i)(q - p_i)^T phibar dl / d_ik,
//   [H_pp]_ik = -2 \int_{e_ik} (q - p_i)(p_k - q)^T phibar dl / d_ik      (k != i),
//   [H_ps]_ij = -(2/sigma_j^2) \int_{V_i} (q - p_i)(q - s_j)^T phi_j = [H_sp]_ji^T,
//   [H_ss]_jj = (1/sigma_j^2) ( sum_i \int_{V_i} |q-p_i|^2 (q-s_j)(q-s_j)^T phi_j / sigma_j^2
//                               - W_j I ),
//   [H_ss]_jl = 0 (l != j).
// With a covariance Sigma_j, P = Sigma_j^{-1}:
//   [H_ps]_ij = -2 \int_{V_i} (q - p_i)(q - s_j)^T phi_j P,
//   [H_ss]_jj = P (sum_i \int_{V_i} |q-p_i|^2 (q-s_j)(q-s_j)^T phi_j) P - W_j P.
// Same errors as EvaluateGame.
Eigen::MatrixXd HessianH(const GameParameters& params, const GameState& state);

}  // namespace covgame
