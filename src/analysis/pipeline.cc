// The `covgame analyze` pipeline; see include/covgame/analysis/pipeline.h.
#include "covgame/analysis/pipeline.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "covgame/dynamics/autonomous_system.h"

namespace covgame {
namespace {

std::string FormatDouble(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

// The options every study shares, checked, applied to the diagram's base.
void ApplyStudyOptions(const BifurcationStudyOptions& o, BifurcationOptions& diagram) {
  if (!(o.gamma_lo > 0.0 && o.gamma_lo < o.gamma_hi) || !std::isfinite(o.gamma_hi)) {
    throw std::invalid_argument("bifurcation: need 0 < gamma_lo < gamma_hi, finite");
  }
  if (o.gamma_points < 2) throw std::invalid_argument("bifurcation: gamma_points must be >= 2");
  if (o.cycle_steps < 1) throw std::invalid_argument("bifurcation: cycle_steps must be >= 1");
  if (!(o.cycle_span > 0.0 && o.cycle_span < 1.0)) {
    throw std::invalid_argument("bifurcation: cycle_span must be in (0, 1)");
  }
  if (!(o.cycle_max_period > 1.0) || !std::isfinite(o.cycle_max_period)) {
    throw std::invalid_argument("bifurcation: cycle_max_period must be > 1");
  }
  if (o.seed_points < 1) throw std::invalid_argument("bifurcation: seed_points must be >= 1");
  if (o.seed_gamma < 0.0 ||
      (o.seed_gamma > 0.0 && !(o.gamma_lo < o.seed_gamma && o.seed_gamma < o.gamma_hi))) {
    throw std::invalid_argument("bifurcation: seed_gamma must lie inside (gamma_lo, gamma_hi)");
  }
  diagram.gamma_points = o.gamma_points;
  diagram.cycle_points = o.cycle_steps;
  diagram.cycle_max_period_factor = o.cycle_max_period;
  diagram.cycle_relative_span = o.cycle_span;
  diagram.continuation.on_point = o.on_point;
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
  NewtonOptions newton_options = options.newton;
  if (options.cancel) newton_options.cancel = options.cancel;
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
    result.newton = SolveEquilibrium(params, result.start, newton_options);
  } else {
    SimulationOptions presolve = simulation;
    presolve.convergence_tol = options.presolve_tol;
    presolve.progress = false;
    presolve.path_tolerance = 0.0;  // nothing draws the presolve
    SimulationResult run = Simulate(params, initial, presolve, options.cancel);
    const std::string run_line =
        std::string("simulation ") + ToString(run.status) + " at t = " + FormatDouble(run.t_final);
    if (run.status == SimulationStatus::kInterrupted) {
      // Cancelled during the pre-simulation: no Newton.
      result.start_kind = StartKind::kSimulationNotConverged;
      result.start = run.final_state;
      result.start_description = run_line + "; cancelled before Newton";
      result.newton.status = NewtonStatus::kCancelled;
      result.newton.reason = "cancelled during the pre-simulation";
      result.newton.state = run.final_state;
      result.newton.residual = std::numeric_limits<double>::infinity();
    } else if (run.status == SimulationStatus::kConverged) {
      result.start_kind = StartKind::kSimulationConverged;
      result.start = run.final_state;
      result.start_description = run_line + " (||f|| < " + FormatDouble(options.presolve_tol) +
                                 "); Newton from its final state";
      result.newton = SolveEquilibrium(params, result.start, newton_options);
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
      result.newton = SolveEquilibrium(params, result.start, newton_options);
      if (result.newton.status != NewtonStatus::kConverged &&
          result.newton.status != NewtonStatus::kCancelled) {
        NewtonResult from_last = SolveEquilibrium(params, run.final_state, newton_options);
        if (from_last.status == NewtonStatus::kConverged) {
          result.start = run.final_state;
          result.start_description =
              run_line + ", not converged; Newton from the tail average failed (" +
              ToString(result.newton.status) + "), from the last state it converged";
          result.newton = std::move(from_last);
        } else if (from_last.status == NewtonStatus::kCancelled) {
          result.newton = std::move(from_last);
        }
      }
    }
    // The samples are kept: `covgame analyze` writes them as trajectory.csv
    // so that plot, animate and view work on an analyze directory.
    result.simulation = std::move(run);
  }
  result.gamma = params.k_p / params.k_s;
  result.cancelled = result.newton.status == NewtonStatus::kCancelled;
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

BifurcationStudy StudyGameBifurcation(const GameParameters& params,
                                      const GameState& initial,
                                      const SimulationOptions& simulation,
                                      const BifurcationStudyOptions& options) {
  if (!(options.cycle_rtol > 0.0 && options.cycle_rtol < 1e-4)) {
    throw std::invalid_argument("bifurcation: cycle_rtol must be in (0, 1e-4)");
  }
  BifurcationOptions diagram_options = GameBifurcationOptions(params, options.cycle_rtol);
  ApplyStudyOptions(options, diagram_options);
  BifurcationStudy study;
  AnalysisOptions analysis_options;
  analysis_options.gamma_lo = options.gamma_lo;
  analysis_options.gamma_hi = options.gamma_hi;
  study.analysis = AnalyzeGame(params, initial, simulation, std::nullopt, analysis_options);
  const int M = initial.M(), N = initial.N();
  study.payoff = [params, M, N](const Eigen::VectorXd& x) {
    return EvaluateGame(params, GameState::Unflatten(x, M, N)).H;
  };
  if (study.analysis->newton.status != NewtonStatus::kConverged) return study;
  study.equilibrium_found = true;
  const SystemFamily family = GameGammaFamily(params, M, N);
  study.diagram = ComputeBifurcationDiagram(family,
                                            study.analysis->newton.state.Flatten(),
                                            options.gamma_lo,
                                            options.gamma_hi,
                                            diagram_options);
  if (options.seed_gamma > 0.0) {
    const SimulationResult run = SimulateSeedCycle(params, initial, simulation, options.seed_gamma);
    study.seed_status = run.status;
    if (run.cycle) {
      study.seed_period = run.cycle->period;
      study.seeded = ContinueSeededBranch(family,
                                          *run.cycle,
                                          options.seed_gamma,
                                          options.gamma_lo,
                                          options.gamma_hi,
                                          diagram_options.lyapunov.length_scale,
                                          options.cycle_max_period,
                                          options.seed_points,
                                          diagram_options.continuation);
    }
  }
  return study;
}

BifurcationStudy StudyReducedGameBifurcation(
    double a, double b, double sigma, double k_s, const BifurcationStudyOptions& options) {
  if (!(a < b) || !std::isfinite(a) || !std::isfinite(b)) {
    throw std::invalid_argument("bifurcation: the 1-D game needs an interval a < b");
  }
  if (!(sigma > 0.0) || !(k_s > 0.0) || !std::isfinite(sigma) || !std::isfinite(k_s)) {
    throw std::invalid_argument("bifurcation: the 1-D game needs sigma > 0 and k_s > 0");
  }
  if (options.seed_gamma > 0.0) {
    throw std::invalid_argument("bifurcation: a seeded branch needs a 2-D scenario");
  }
  BifurcationOptions diagram_options = ReducedGameBifurcationOptions(sigma);
  ApplyStudyOptions(options, diagram_options);
  BifurcationStudy study;
  study.midpoint = AnalyzeReducedGame(a, b, sigma, k_s, k_s);
  study.payoff = [=](const Eigen::VectorXd& x) {
    return EvaluateReducedGame(a, b, sigma, k_s, k_s, x[0], x[1]).H;
  };
  study.equilibrium_found = true;  // the midpoint, for every gamma
  study.diagram = ComputeBifurcationDiagram(ReducedGameGammaFamily(a, b, sigma, k_s),
                                            Eigen::Vector2d::Constant(0.5 * (a + b)),
                                            options.gamma_lo,
                                            options.gamma_hi,
                                            diagram_options);
  return study;
}

}  // namespace covgame
