// The whole `covgame analyze` pipeline: a pre-simulation to a Newton start,
// Newton (equilibrium.h), and at the equilibrium the Nash test, the
// eigenvalues at the scenario's gains and the gamma scan (stability.h).
//
// Every outcome of the numerics is a status value, never an exception.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "covgame/analysis/equilibrium.h"
#include "covgame/analysis/stability.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/game/game.h"

namespace covgame {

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
// size; outcomes are in the result. Contract on any state and parameters
// (tests/experiments/contract_test.cc): never a crash; a degenerate state
// (coincident agents, a site outside the domain, NaN coordinates, M = 0,
// N = 0, sigma or gains outside the ranges of game.h) gives a failed
// pre-simulation and a Newton status other than kConverged, or
// std::invalid_argument from the evaluation of the start; `evaluation` is
// set, and finite, only when Newton converged.
AnalysisResult AnalyzeGame(const GameParameters& params,
                           const GameState& initial,
                           const SimulationOptions& simulation,
                           const std::optional<GameState>& start,
                           const AnalysisOptions& options = {});

}  // namespace covgame
