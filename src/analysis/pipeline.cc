// The `covgame analyze` pipeline; see include/covgame/analysis/pipeline.h.
#include "covgame/analysis/pipeline.h"

#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace covgame {
namespace {

std::string FormatDouble(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

}  // namespace

AnalysisResult AnalyzeGame(const GameParameters& params,
                           const GameState& initial,
                           const SimulationOptions& simulation,
                           const std::optional<GameState>& start,
                           const AnalysisOptions& options) {
  if (!(options.presolve_tol > 0.0)) {
    throw std::invalid_argument("AnalyzeGame: presolve_tol must be > 0");
  }
  const std::vector<double> grid =
      LogGammaGrid(options.gamma_lo, options.gamma_hi, options.gamma_points);
  AnalysisResult result;
  if (start) {
    if (start->M() != initial.M() || start->N() != initial.N()) {
      throw std::invalid_argument("AnalyzeGame: the start state has " + std::to_string(start->M()) +
                                  " agents and " + std::to_string(start->N()) +
                                  " adversaries; the scenario has " + std::to_string(initial.M()) +
                                  " and " + std::to_string(initial.N()));
    }
    result.start_kind = StartKind::kGivenState;
    result.start = *start;
    result.start_description = "Newton from the given state";
    result.newton = SolveEquilibrium(params, result.start, options.newton);
  } else {
    SimulationOptions presolve = simulation;
    presolve.convergence_tol = options.presolve_tol;
    presolve.progress = false;
    SimulationResult run = Simulate(params, initial, presolve);
    const std::string run_line =
        std::string("simulation ") + ToString(run.status) + " at t = " + FormatDouble(run.t_final);
    if (run.status == SimulationStatus::kConverged) {
      result.start_kind = StartKind::kSimulationConverged;
      result.start = run.final_state;
      result.start_description = run_line + " (||f|| < " + FormatDouble(options.presolve_tol) +
                                 "); Newton from its final state";
      result.newton = SolveEquilibrium(params, result.start, options.newton);
    } else {
      // Not converged: the trajectory cycles, is slow, or failed. Newton from
      // the centre of the tail, then from the last state.
      result.start_kind = StartKind::kSimulationNotConverged;
      const std::optional<Eigen::VectorXd> tail_mean =
          TrajectoryTailMean(run.samples, kNewtonStartTailFraction);
      result.start =
          tail_mean ? GameState::Unflatten(*tail_mean, initial.M(), initial.N()) : run.final_state;
      result.start_description =
          run_line +
          ", not converged (cycle or slow transient); Newton from the average over "
          "the last quarter of the trajectory";
      result.newton = SolveEquilibrium(params, result.start, options.newton);
      if (result.newton.status != NewtonStatus::kConverged) {
        NewtonResult from_last = SolveEquilibrium(params, run.final_state, options.newton);
        if (from_last.status == NewtonStatus::kConverged) {
          result.start = run.final_state;
          result.start_description =
              run_line + ", not converged; Newton from the tail average failed (" +
              ToString(result.newton.status) + "), from the last state it converged";
          result.newton = std::move(from_last);
        }
      }
    }
    // The samples are kept: `covgame analyze` writes them as trajectory.csv
    // so that plot, animate and view work on an analyze directory.
    result.simulation = std::move(run);
  }
  result.gamma = params.k_p / params.k_s;
  if (result.newton.status != NewtonStatus::kConverged) return result;

  const GameState& equilibrium = result.newton.state;
  result.evaluation = EvaluateGame(params, equilibrium);
  result.nash = ClassifyNash(params, equilibrium);
  const Eigen::MatrixXd D = CentroidOffsetJacobian(params, equilibrium);
  result.eigenvalues = JacobianEigenvaluesAtGamma(D, 2 * equilibrium.M(), result.gamma, params.k_s);
  result.stable = result.eigenvalues.real().maxCoeff() < 0.0;
  result.scan = ScanGamma(D, 2 * equilibrium.M(), params.k_s, grid);
  return result;
}

}  // namespace covgame
