// The bifurcation diagram of a game against the gain ratio gamma = k_p / k_s
// (paper, Section 5): the equilibrium branch with its spectrum, the Hopf
// points located on it with their first Lyapunov coefficient (hopf.h), and
// the cycle branches continued from them by pseudo-arclength continuation
// (continuation.h), plus a branch continued both ways from a cycle that a
// simulation settles on.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "covgame/analysis/continuation.h"
#include "covgame/analysis/hopf.h"
#include "covgame/analysis/periodic_orbit.h"
#include "covgame/dynamics/cycle_detection.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/game/game.h"

namespace covgame {

// SystemFamily (periodic_orbit.h): the field at gain ratio gamma (for the
// games: k_p = gamma k_s, GameGammaFamily / ReducedGameGammaFamily).

// dDF(x)/dgamma by a central difference of the family's Jacobian. For the
// games DF = diag(k_p I, k_s I) D(x) is affine in gamma, so the difference is
// exact up to rounding for any step; 1e-4 relative keeps rounding ~1e-12.
Eigen::MatrixXd JacobianGammaDerivative(const SystemFamily& family,
                                        const Eigen::VectorXd& x,
                                        double gamma);

struct EquilibriumBranchPoint {
  double gamma = 0.0;
  Eigen::VectorXcd eigenvalues;  // of DF(x_eq; gamma), decreasing real part
  int unstable = 0;              // eigenvalues with Re > 0
};

struct HopfPoint {
  double gamma = 0.0;
  HopfAnalysis analysis;
};

// Pseudo-arclength continuation (periodic_orbit.h) of the cycle born at the
// Hopf point (gamma_H, x_eq). The first orbit solves (4) with
// z_pred = (x_eq + 2 r0 Re q, 2 pi / omega, gamma_pred) and the hyperplane
// normal to (Re q, 0, 0): an orbit whose projection on Re q is that of the
// seed, with gamma and T free. r0 = start_amplitude / (2 max_k |q_k|) makes
// the seed's largest coordinate half-range start_amplitude; gamma_pred =
// gamma_H + side (r0 / radius_coefficient)^2 from l1 (kept within
// 0.1 parameter_scale of gamma_H; it is only Newton's start). On a start
// failure r0 is divided by 4, at most 3 times. The branch then runs in the
// sense of growing amplitude.
// options.state_scale etc. are used as given (ComputeBifurcationDiagram sets
// l = the Lyapunov length scale, T_s = 2 pi / omega, gamma_s = gamma_H).
OrbitBranch ContinueCycleFromHopf(const SystemFamily& family,
                                  const Eigen::VectorXd& x_eq,
                                  double gamma_hopf,
                                  const HopfAnalysis& analysis,
                                  double start_amplitude,
                                  const OrbitContinuationOptions& options);

struct CyclePoint : ContinuationPoint {
  Eigen::VectorXd predicted_amplitude;  // PredictedAmplitude at gamma
};

struct CycleBranch {
  int hopf_index = 0;              // into BifurcationDiagram::hopf_points
  std::vector<CyclePoint> points;  // in arclength order from the Hopf point
  ContinuationStatus status = ContinuationStatus::kStartFailed;
  std::string stop_reason;             // why the continuation ended
  std::vector<int> folds;              // indices of located folds (points[i].fold)
  std::vector<int> stability_changes;  // indices where the stability changed
};

struct BifurcationOptions {
  int gamma_points = 200;  // equilibrium-branch samples, log-spaced on [lo, hi]
  // Hopf gammas are located by LocateCrossings (stability.h) to a bracket of
  // this width relative to gamma_lo (each step is one n x n eigenproblem).
  double hopf_gamma_rtol = 1e-12;
  LyapunovOptions lyapunov;
  // Cycle branch by pseudo-arclength continuation from the Hopf point
  // (ContinueCycleFromHopf): at most cycle_points branch points; stopped
  // where gamma leaves [lo, hi] or |gamma - gamma_H| > cycle_relative_span
  // gamma_H, or T > cycle_max_period_factor 2 pi / omega.
  int cycle_points = 60;
  double cycle_relative_span = 0.5;
  double cycle_max_period_factor = 3.0;
  // Half-range of the first orbit's largest coordinate, relative to
  // lyapunov.length_scale (0.05: small enough for the Hopf seed to be in
  // Newton's basin, large enough that the radial multiplier is not 1).
  double cycle_start_amplitude = 0.05;
  // Steps, tolerances, flow; the scales and bounds are set per Hopf point.
  OrbitContinuationOptions continuation;
  // Only the first max_cycle_branches Hopf points in decreasing gamma get a
  // continued cycle branch; the others are listed only.
  int max_cycle_branches = 1;
};

struct BifurcationDiagram {
  Eigen::VectorXd equilibrium;
  std::vector<EquilibriumBranchPoint> equilibrium_branch;
  std::vector<HopfPoint> hopf_points;  // decreasing gamma
  std::vector<CycleBranch> cycle_branches;
};

// Equilibrium branch, Hopf points with l1, and cycle branches continued from
// the Hopf points by pseudo-arclength continuation (ContinueCycleFromHopf),
// through folds, with Floquet multipliers and stability changes.
// Precondition: x_eq is an equilibrium for every gamma in [lo, hi] (true for
// the games, whose equilibria C(x) = x do not depend on the gains).
// Throws std::invalid_argument for 0 < lo < hi violated or bad options.
BifurcationDiagram ComputeBifurcationDiagram(const SystemFamily& family,
                                             const Eigen::VectorXd& x_eq,
                                             double gamma_lo,
                                             double gamma_hi,
                                             const BifurcationOptions& options = {});

// Options for a 2-D game's diagram: the Lyapunov length scale is the
// narrowest Gaussian width min_j sigma_j (the scale over which the field
// varies), and the cycle shooting integrates at rtol = atol = cycle_rtol.
// The shooting integrates n + n^2 + n components (168 for 3v3), so 1e-9
// instead of 1e-11 takes ~2.5x fewer steps; periods and multipliers then
// carry ~1e-7, so the corrector's residual and step tolerances follow the
// flow's at 10 cycle_rtol (floored at the defaults 1e-9 and 1e-8).
// Throws std::invalid_argument unless 0 < cycle_rtol < 1e-4.
BifurcationOptions GameBifurcationOptions(const GameParameters& params, double cycle_rtol);

// Options for the reduced 1-D game's diagram: length scale sigma; the flow
// keeps the default tolerances (1e-11: four components, cheap).
BifurcationOptions ReducedGameBifurcationOptions(double sigma);

// One direction of a seeded branch.
struct SeededBranchEnd {
  std::size_t orbits = 0;  // continued orbits in this direction (the seed included)
  ContinuationStatus status = ContinuationStatus::kStartFailed;
  std::string reason;
};

// A cycle branch continued both ways in gamma from an orbit that a
// simulation settled on, rather than from a Hopf point: it finds cycles that
// no Hopf point of [lo, hi] connects to (a branch beyond a fold, or one born
// outside the range).
struct SeededBranch {
  // Towards lower gamma reversed, then towards higher gamma (the seed once);
  // arclength negative on the lower side.
  std::vector<ContinuationPoint> points;
  SeededBranchEnd towards_lower;
  SeededBranchEnd towards_higher;
};

// Continues the cycle through cycle.section_point with period cycle.period
// at gamma_seed, both ways (direction -/+ gamma), with `options` as given
// except: state scale `state_scale`, period scale cycle.period, parameter
// scale gamma_seed, gamma kept in [gamma_lo, gamma_hi], at most max_points
// orbits each way, and T <= max_period_factor cycle.period.
// Throws std::invalid_argument for a seed outside (gamma_lo, gamma_hi), a
// non-positive period or scale, max_period_factor <= 1 or max_points < 1.
SeededBranch ContinueSeededBranch(const SystemFamily& family,
                                  const DetectedCycle& cycle,
                                  double gamma_seed,
                                  double gamma_lo,
                                  double gamma_hi,
                                  double state_scale,
                                  double max_period_factor,
                                  int max_points,
                                  const OrbitContinuationOptions& options);

// The simulation that seeds a branch: the scenario's run at
// k_p = gamma_seed k_s with cycle detection on and t_end at least
// kSeedSimulationMinDuration (in the time unit of the gains: the transient
// towards a chase cycle with k_s = 1 lasts hundreds of units, and the
// detector then needs several periods; a longer scenario t_end is kept).
// Throws std::invalid_argument for gamma_seed <= 0.
inline constexpr double kSeedSimulationMinDuration = 1000.0;
SimulationResult SimulateSeedCycle(const GameParameters& params,
                                   const GameState& initial,
                                   const SimulationOptions& simulation,
                                   double gamma_seed);

}  // namespace covgame
