// Linear stability of an equilibrium as a function of the gain ratio
// gamma = k_p / k_s (paper, Sections 4-5): the eigenvalues of the field's
// Jacobian J(gamma), their loci over a gamma grid, and the gammas where an
// eigenvalue crosses the imaginary axis (Hopf candidates, paper Fig.
// "Eigenvalues").
//
// Flat layout as GameState::Flatten(): x = [p_1; ...; p_M; s_1; ...; s_N].
#pragma once

#include <Eigen/Core>
#include <complex>
#include <functional>
#include <string>
#include <vector>

#include "covgame/game/game.h"

namespace covgame {

// The gamma-independent part of the Jacobian: D = d(C - X)/dx, the
// FieldJacobian with k_p = k_s = 1. The field's Jacobian is
//   J(k_p, k_s) = diag(k_p I_{2M}, k_s I_{2N}) D.
Eigen::MatrixXd CentroidOffsetJacobian(const GameParameters& params, const GameState& state);

// Eigenvalues of J ordered by decreasing real part, then decreasing imaginary
// part (the order every spectrum in this header uses).
Eigen::VectorXcd SortedEigenvalues(const Eigen::MatrixXd& J);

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
  // CrossingDirection(unstable_below, unstable_above).
  std::string direction;
};

// How the count of unstable eigenvalues changes across a crossing:
// "stable_to_unstable_as_gamma_decreases" (or "_increases") when one side is
// stable (no eigenvalue with Re > 0) and the count grows as gamma decreases
// (increases); "more_unstable_as_gamma_decreases" (or "_increases") when
// both sides are unstable (a saddle) and only the count changes.
std::string CrossingDirection(int unstable_below, int unstable_above);

// An eigenvalue with |Im| <= this times the spectral radius is real.
inline constexpr double kRealEigenvalueImagTolerance = 1e-9;

// Crossings are located to |gamma - gamma*| <= this (absolute, in gamma).
inline constexpr double kBifurcationGammaTolerance = 1e-10;

struct GammaScan {
  std::vector<EigenvalueLociPoint> loci;  // the grid
  std::vector<Bifurcation> bifurcations;  // increasing gamma
};

// The spectrum of J(gamma) as a function of gamma, ordered as
// SortedEigenvalues (for the games: JacobianEigenvaluesAtGamma; for any
// family of fields: the sorted eigenvalues of its Jacobian at the equilibrium).
using GammaSpectrum = std::function<Eigen::VectorXcd(double gamma)>;

// Locates every crossing of the imaginary axis between consecutive samples of
// `loci` (increasing gamma > 0, eigenvalues as `spectrum` returns them),
// returned in increasing gamma.
//
// Root finder. Let r_1(gamma) >= r_2(gamma) >= ... be the real parts of the
// eigenvalues of J(gamma), sorted with multiplicity. Each r_k is a continuous
// function of gamma (eigenvalues are continuous and sorting a multiset is
// continuous), unlike "the real part of eigenvalue number k" in the order an
// eigensolver returns. If the number n of eigenvalues with Re > 0 differs
// between two neighbouring samples, n_lo != n_hi, then r_k with
// k = min(n_lo, n_hi) + 1 changes sign on that interval; TOMS 748
// (boost::math::tools::toms748_solve) brackets its root to a width of
// gamma_tolerance. The crossing eigenvalue is the one whose real part is r_k
// there: a complex pair (Hopf candidate, omega = |Im|) or a real eigenvalue.
// A change that one crossing does not account for (two crossings closer than
// the sample spacing) is split by refining the interval.
// Throws std::invalid_argument for samples that are not increasing and > 0,
// or gamma_tolerance <= 0.
std::vector<Bifurcation> LocateCrossings(const GammaSpectrum& spectrum,
                                         const std::vector<EigenvalueLociPoint>& loci,
                                         double gamma_tolerance = kBifurcationGammaTolerance);

// Scans gamma over `gamma_grid` (increasing, > 0): the loci of
// JacobianEigenvaluesAtGamma(D, agent_coordinates, gamma, k_s) and their
// crossings by LocateCrossings.
// Note det J(gamma) = gamma^n k_s^{dim} det D never changes sign for
// gamma > 0, so a real eigenvalue can only cross when det D = 0.
// Throws std::invalid_argument for a grid that is not increasing or not > 0.
GammaScan ScanGamma(const Eigen::MatrixXd& D,
                    int agent_coordinates,
                    double k_s,
                    const std::vector<double>& gamma_grid);

// gamma_points values log-spaced over [lo, hi] (0 < lo < hi, points >= 2).
std::vector<double> LogGammaGrid(double lo, double hi, int points);

}  // namespace covgame
