// The whole `covgame analyze` pipeline: a pre-simulation to a Newton start,
// Newton (equilibrium.h), and at the equilibrium the Nash test, the
// eigenvalues at the scenario's gains and the gamma scan (stability.h).
//
// Every outcome of the numerics is a status value, never an exception.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>

#include "covgame/analysis/bifurcation.h"
#include "covgame/analysis/equilibrium.h"
#include "covgame/analysis/stability.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/game/game.h"
#include "covgame/game/reduced_game.h"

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
  // Polled by the pre-simulation (Simulate's cancel, after every step) and
  // by Newton (NewtonOptions::cancel, which it replaces when set); true
  // stops the analysis with AnalysisResult::cancelled. Empty: never.
  std::function<bool()> cancel;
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
  // AnalysisOptions::cancel stopped the analysis: the pre-simulation was
  // interrupted (Newton not run, newton.status kCancelled) or Newton was
  // cancelled; nothing after it was computed.
  bool cancelled = false;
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

// The whole `covgame bifurcate` study against gamma = k_p / k_s: the
// equilibrium (for a 2-D scenario by AnalyzeGame), the diagram of
// ComputeBifurcationDiagram (equilibrium branch, Hopf points with l1, cycle
// branches), and optionally a branch continued both ways from the cycle that
// a simulation at seed_gamma settles on (ContinueSeededBranch).
struct BifurcationStudyOptions {
  double gamma_lo = 0.3;
  double gamma_hi = 3.0;
  int gamma_points = 200;         // equilibrium-branch samples
  int cycle_steps = 60;           // max cycle-branch points (folds included)
  double cycle_span = 0.5;        // stop where |gamma - gamma_H| / gamma_H exceeds this
  double cycle_max_period = 3.0;  // stop where T exceeds this multiple of 2 pi / omega
  double seed_gamma = 0.0;        // 2-D only; 0: no seeded branch
  int seed_points = 30;           // max orbits of the seeded branch each way
  double cycle_rtol = 1e-9;       // 2-D only: the cycle shooting's flow tolerance
  std::function<void(const ContinuationPoint&)> on_point;  // progress, per orbit
};

struct BifurcationStudy {
  // 2-D: the analysis that found the equilibrium. The diagram is computed
  // only when analysis->newton converged (equilibrium_found).
  std::optional<AnalysisResult> analysis;
  // 1-D: the closed forms at the midpoint (epsilon, gamma_hopf = mu4/mu2 - 1).
  std::optional<ReducedGameMidpoint> midpoint;
  bool equilibrium_found = false;
  BifurcationDiagram diagram;
  // The payoff H at a state of the system (for the cycle branches' H range).
  std::function<double(const Eigen::VectorXd&)> payoff;
  // The seed simulation's outcome (when seed_gamma > 0) and, when it
  // settled on a cycle, the branch continued from it.
  std::optional<SimulationStatus> seed_status;
  std::optional<double> seed_period;
  std::optional<SeededBranch> seeded;
};

// The study of a 2-D scenario. Throws std::invalid_argument for invalid
// options (the messages name the option and its range); an equilibrium that
// Newton does not find is an outcome (equilibrium_found = false).
BifurcationStudy StudyGameBifurcation(const GameParameters& params,
                                      const GameState& initial,
                                      const SimulationOptions& simulation,
                                      const BifurcationStudyOptions& options);

// The study of the reduced 1-D game on [a, b] with Gaussian width sigma and
// adversary gain k_s (seed_gamma and cycle_rtol do not apply). Same errors,
// plus a < b, sigma > 0, k_s > 0.
BifurcationStudy StudyReducedGameBifurcation(
    double a, double b, double sigma, double k_s, const BifurcationStudyOptions& options);

}  // namespace covgame
