// The (gamma, tau) stability chart of an equilibrium of the delayed 2-D
// game (docs/delay.md): for each gain ratio gamma = k_p / k_s (at fixed k_s)
// the critical total delay tau_p + tau_s at which the equilibrium first
// loses stability. The equilibrium does not depend on the gains (f = 0 iff
// C^p = P and C^s = S), so one equilibrium serves the whole chart; only the
// blocks A_0, A_p, A_s (delay_stability.h) scale with gamma.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "covgame/analysis/delay_stability.h"
#include "covgame/game/game.h"

namespace covgame {

struct DelayChartColumn {
  double gamma = 0.0;
  double re_without_delay = 0.0;  // max Re lambda at tau = 0
  // The first destabilising crossing in the scanned delays (ScanTotalDelay):
  // the critical delay and its frequency. Empty when the equilibrium is
  // unstable without delay or stays stable over the whole range.
  std::optional<DelayCrossing> critical;
  std::vector<DelayCrossing> crossings;  // all crossings found in the range
};

// One column per gamma: ScanTotalDelay over [tau_lo, tau_hi] at tau_points
// points with params.k_p = gamma params.k_s. Throws std::invalid_argument
// for a non-positive gamma and as ScanTotalDelay / FieldJacobian. When
// options.cancel stops a scan, returns the columns finished before it
// (fewer than gammas.size()).
std::vector<DelayChartColumn> GameDelayChart(const GameParameters& params,
                                             const GameState& equilibrium,
                                             const std::vector<double>& gammas,
                                             double tau_lo,
                                             double tau_hi,
                                             int tau_points,
                                             const DelayScanOptions& options = {});

// ---- the boundary by continuation ----
//
// On the boundary a pair of roots sits on the imaginary axis: lambda = i
// omega solves det Delta(i omega; gamma, tau) = 0, two real equations in
// (omega, tau) at each gamma, whose solutions form smooth branches
// (omega(gamma), tau(gamma)). A branch is continued from a seed crossing
// across the gamma grid, predicting each point by the secant of the last
// two and correcting by Newton on log det Delta:
//   [Re t_w  Re t_t] [d omega]   [-1]
//   [Im t_w  Im t_t] [d tau  ] = [ 0],   t_x = tr(Delta^{-1} dDelta/dx),
//   dDelta/d omega = i (I + tau A_p e^{-i omega tau}),
//   dDelta/d tau   = i omega A_p e^{-i omega tau}
// (the whole delay on A_p, as ScanTotalDelay: the roots depend on the total
// delay only), until the step is below DelayBoundaryOptions::newton_tol.
// The boundary tau_c(gamma) is the smallest tau of all branches at gamma
// where the equilibrium is stable without delay: the first crossing from a
// stable state is destabilising, and where two branches cross the boundary
// has a corner (a different pair becomes critical).

struct DelayBoundaryOptions {
  double newton_tol = 1e-13;  // Newton step, relative to 1 + |(omega, tau)|
  int newton_iterations = 30;
  int max_halvings = 12;  // gamma-step halvings before a branch is ended (a fold)
};

struct DelayBranchPoint {
  double gamma = 0.0;
  double tau = 0.0;    // total delay of the crossing
  double omega = 0.0;  // crossing frequency
};

struct DelayBoundary {
  // Each branch by increasing gamma; a branch ends where it leaves tau >= 0,
  // folds in gamma, or stops converging.
  std::vector<std::vector<DelayBranchPoint>> branches;
  // One point per gamma of the grid where the equilibrium is stable without
  // delay and some branch exists there: the critical delay, its frequency,
  // and which branch gives it.
  std::vector<DelayBranchPoint> boundary;
  std::vector<int> boundary_branch;
};

// Solves det Delta(i omega; blocks, tau) = 0 for (omega, tau) by Newton
// from (omega0, tau0), as above. Returns false if it does not converge (or
// leaves omega > 0, tau >= 0).
bool RefineDelayCrossing(const DelayBlocks& blocks,
                         double& omega,
                         double& tau,
                         const DelayBoundaryOptions& options = {});

// Continues every seed crossing (gamma in `gammas`, tau, omega; e.g. the
// critical crossings of GameDelayChart on a coarser grid contained in
// `gammas`) over the increasing grid `gammas`, both ways, skipping seeds
// that lie on a branch already traced (within 1e-8 (1 + tau)), and forms
// the boundary. `blocks_at(gamma)` gives the delay blocks at gamma and
// `stable_without_delay(gamma)` whether the equilibrium is stable at tau =
// 0. Throws std::invalid_argument for an empty or non-increasing grid or a
// seed whose gamma is not on it.
DelayBoundary TraceDelayBoundary(const std::function<DelayBlocks(double gamma)>& blocks_at,
                                 const std::function<bool(double gamma)>& stable_without_delay,
                                 const std::vector<double>& gammas,
                                 const std::vector<DelayBranchPoint>& seeds,
                                 const DelayBoundaryOptions& options = {});

// The boundary of the 2-D game's equilibrium: GameDelayChart at
// `coarse_gammas` (the seeds), then TraceDelayBoundary over `fine_gammas`,
// which must contain every coarse gamma. The blocks at gamma are those at
// gamma = 1 with the agents' rows scaled by gamma (f_p = k_p (C^p - P) is
// proportional to k_p, k_s fixed). Fills `chart` with the coarse columns.
DelayBoundary GameDelayBoundary(const GameParameters& params,
                                const GameState& equilibrium,
                                const std::vector<double>& coarse_gammas,
                                const std::vector<double>& fine_gammas,
                                double tau_lo,
                                double tau_hi,
                                int tau_points,
                                std::vector<DelayChartColumn>& chart,
                                const DelayScanOptions& options = {});

}  // namespace covgame
