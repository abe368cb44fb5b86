// The first Lyapunov coefficient l1 at a Hopf point of x' = F(x, gamma), its
// criticality, and the amplitude of the bifurcating cycle to leading order.
//
// At an equilibrium x0 where A = DF(x0) has a simple pair lambda = +- i omega
// (omega > 0) and no other eigenvalue on the imaginary axis, take
//   A q = i omega q,   A^T p = -i omega p,   <q, q> = 1,   <p, q> = 1,
// with <u, v> = conj(u)^T v, and the multilinear forms of the Taylor
// expansion F(x0 + y) = A y + B(y, y)/2 + C(y, y, y)/6 + O(|y|^4):
//   B(u, v)    = sum_jk d^2 F / dx_j dx_k u_j v_k,
//   C(u, v, w) = sum_jkl d^3 F / dx_j dx_k dx_l u_j v_k w_l.
// Then (Kuznetsov, "Elements of Applied Bifurcation Theory", 3rd ed.,
// Sec. 5.4, the coordinate-free n-dimensional form of l1(0))
//   l1 = 1/(2 omega) Re[ <p, C(q, q, conj q)>
//                        - 2 <p, B(q, A^{-1} B(q, conj q))>
//                        + <p, B(conj q, (2 i omega I - A)^{-1} B(q, q))> ].
// Convention: with <q, q> = 1 and x = x0 + z q + conj(z q), the restriction
// to the centre manifold has the normal form
//   z' = (alpha(gamma) + i omega) z + c1 z |z|^2,   l1 = Re(c1) / omega.
// For the Stuart-Landau field x' = mu x - omega y + a x r^2, y' = omega x +
// mu y + a y r^2 this gives l1 = 2 a / omega (z = (x + i y)/sqrt 2).
// l1 < 0: supercritical (a stable cycle is born where alpha > 0);
// l1 > 0: subcritical (an unstable cycle exists where alpha < 0).
//
// Leading-order cycle (same reference, Sec. 3.5): with alpha(gamma) = Re lambda
// and alpha' = d alpha / d gamma at gamma_H,
//   |z|^2 = -alpha(gamma) / (omega l1) ~ -alpha' (gamma - gamma_H) / (omega l1),
//   x(t) ~ x0 + 2 |z| Re(e^{i omega t} q),
// so the cycle exists on the side sign(gamma - gamma_H) = -sign(alpha' l1) and
// the half peak-to-peak range of coordinate k is
//   amplitude_k ~ 2 |q_k| sqrt(|alpha'| |gamma - gamma_H| / (omega |l1|)).
// The period is 2 pi / omega + O(gamma - gamma_H).
//
// Derivatives. B is the directional derivative of the analytic Jacobian,
// B(u, v) = d/de [DF(x0 + e u) v] at e = 0, and C(u, v, w) = d^2/de dd
// [DF(x0 + e u + d w) v], both by Richardson-extrapolated central differences
// along unit directions scaled by `length_scale` (see LyapunovOptions).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "covgame/analysis/periodic_orbit.h"

namespace covgame {

struct LyapunovOptions {
  // The length ell over which F varies (for the game: the Gaussian width
  // sigma). Directions have unit norm and the FD steps are h = rel * ell.
  double length_scale = 1.0;
  // B: Richardson central difference of DF (error (h/ell)^4 truncation plus
  // eps_J / h rounding, eps_J ~ 1e-14 the relative accuracy of the analytic
  // Jacobian): optimum h ~ eps_J^{1/5} ell ~ 2e-3 ell, error ~1e-11.
  double b_relative_step = 2e-3;
  // C: Richardson second cross-difference of DF (truncation (h/ell)^4,
  // rounding eps_J / h^2): optimum h ~ eps_J^{1/6} ell ~ 5e-3 ell, error ~1e-9.
  double c_relative_step = 5e-3;
};

struct HopfAnalysis {
  double omega = 0.0;          // Im lambda > 0 of the critical pair
  double real_part = 0.0;      // Re lambda at x0 (a check: ~0 at a Hopf point)
  Eigen::VectorXcd q;          // A q = lambda q, <q, q> = 1, q_k real for the largest |q_k|
  Eigen::VectorXcd p;          // A^T p = conj(lambda) p, <p, q> = 1
  double l1 = 0.0;             // first Lyapunov coefficient (convention above)
  bool supercritical = false;  // l1 < 0
  // d Re lambda / d gamma from the given dA/dgamma (first-order perturbation
  // theory: d lambda = <p, dA q>); NaN when no dA/dgamma was given.
  double alpha_prime = 0.0;
  // +1 or -1: the side of gamma_H where the cycle exists (0 if unknown).
  int cycle_side = 0;
  // |z| = radius_coefficient sqrt|gamma - gamma_H| on that side; the
  // amplitude of coordinate k is 2 |q_k| |z|. NaN without dA/dgamma.
  double radius_coefficient = 0.0;
};

// "supercritical" / "subcritical".
const char* CriticalityName(const HopfAnalysis& analysis);

// Analyses the Hopf point at x0 (F(x0) = 0 is the caller's precondition). The
// critical pair is the complex pair (Im > 0) with the smallest |Re|.
// dA_dgamma (optional, empty to skip) is dDF(x0)/dgamma at fixed x0.
// Throws std::invalid_argument when A has no complex pair or A (or
// 2 i omega I - A) is singular, i.e. no Hopf point of the required kind.
HopfAnalysis AnalyzeHopfPoint(const AutonomousSystem& system,
                              const Eigen::VectorXd& x0,
                              const Eigen::MatrixXd& dA_dgamma = {},
                              const LyapunovOptions& options = {});

// Predicted half peak-to-peak range of each coordinate at gamma (zero on the
// side without a cycle).
Eigen::VectorXd PredictedAmplitude(const HopfAnalysis& analysis, double gamma_hopf, double gamma);

}  // namespace covgame
