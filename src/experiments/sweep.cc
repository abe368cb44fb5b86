// Parameter sweeps (sweep.h): the three tasks of a run, and the runs of a
// sweep on the thread pool.
#include "covgame/experiments/sweep.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <mutex>
#include <stdexcept>

#include "covgame/analysis/equilibrium.h"
#include "covgame/analysis/pipeline.h"
#include "covgame/analysis/stability.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/game/reduced_game.h"
#include "covgame/io/run_directory.h"
#include "internal/number_format.h"
#include "internal/parallel_for.h"
#include "internal/progress_line.h"
#include "internal/sweep_progress.h"

namespace covgame {

// ------------------------------------------------------------------- runs --

namespace {

// Task "analyze": the equilibrium the run points at, its Nash class and the
// first Hopf crossing of the gamma scan (equilibrium.h). The Newton start is
// the final state of a converged run; otherwise the tail mean of the
// trajectory, then the final state. The gamma scan uses AnalysisOptions'
// default range. An equilibrium that Newton does not find leaves nash_class
// and hopf_gamma empty and says why in `reason`.
void AnalyzeRun(const Scenario& scenario, const SimulationResult& run, SweepRunResult& result) {
  const int M = scenario.initial.M();
  const int N = scenario.initial.N();
  std::vector<GameState> starts;
  if (run.status != SimulationStatus::kConverged) {
    if (const std::optional<Eigen::VectorXd> mean =
            TrajectoryTailMean(run.samples, kNewtonStartTailFraction)) {
      starts.push_back(GameState::Unflatten(*mean, M, N));
    }
  }
  starts.push_back(run.final_state);
  AnalysisResult analysis;
  try {
    for (const GameState& start : starts) {
      analysis = AnalyzeGame(scenario.params, scenario.initial, scenario.simulation, start);
      if (analysis.newton.status == NewtonStatus::kConverged) break;
    }
  } catch (const std::invalid_argument& error) {  // e.g. a start without a partition
    const std::string why = std::string("analysis: ") + error.what();
    result.reason = result.reason.empty() ? why : result.reason + "; " + why;
    return;
  }
  if (analysis.newton.status != NewtonStatus::kConverged || !analysis.nash) {
    const std::string why = std::string("analysis: Newton ") + ToString(analysis.newton.status) +
                            (analysis.newton.reason.empty() ? "" : ": " + analysis.newton.reason);
    result.reason = result.reason.empty() ? why : result.reason + "; " + why;
    return;
  }
  result.nash_class = ToString(analysis.nash->nash);
  for (const Bifurcation& crossing : analysis.scan.bifurcations) {
    if (crossing.type == "hopf") {
      result.hopf_gamma = crossing.gamma;
      break;
    }
  }
}

// A converged reduced run farther than this fraction of the interval from
// the midpoint has found another equilibrium than the one nash_class and
// hopf_gamma describe; `reason` says so. (At converge_tol 1e-9 the distance
// is ~1e-8; this only catches a different fixed point.)
constexpr double kMidpointDistanceFraction = 1e-3;

void AppendReason(SweepRunResult& result, const std::string& why) {
  result.reason = result.reason.empty() ? why : result.reason + "; " + why;
}

// Task "reduced": the 1-D game integrated by Simulate (its reduced-game
// overload, with cycle detection as the sweep file says), then the
// closed-form midpoint analysis (AnalyzeReducedGame).
std::optional<SweepRunResult> RunReducedRun(const SweepSpec& spec,
                                            int index,
                                            const std::function<bool()>& cancel) {
  SweepRunResult result;
  result.index = index;
  ReducedRun run;
  try {
    run = BuildReducedRun(spec, index);
  } catch (const ScenarioError& error) {
    result.status = "invalid";
    result.reason = error.what();
    return result;
  }
  const ReducedGameParameters& params = run.params;
  SimulationOptions options = run.simulation;
  options.path_tolerance = 0.0;  // a sweep row keeps no trajectory to draw
  options.progress = false;
  options.detect_cycles = spec.detect_cycles;
  options.sample_payoff = false;  // H only where the cycle detector reads it
  const SimulationResult simulation = Simulate(params, run.p0, run.s0, options, cancel);
  const SimulationStatus status = simulation.status;
  if (status == SimulationStatus::kInterrupted) return std::nullopt;
  result.status = ToString(status);
  result.reason = simulation.reason;
  result.t_final = simulation.t_final;
  result.field_evaluations = simulation.field_evaluations;
  if (status == SimulationStatus::kPeriodic && simulation.cycle) {
    const DetectedCycle& orbit = *simulation.cycle;
    result.period = orbit.period;
    result.amplitude_max = orbit.amplitude.maxCoeff();
    result.H_min = orbit.H_min;
    result.H_max = orbit.H_max;
  }
  const auto payoff = [&params](double p, double s) {
    return EvaluateReducedGame(params.a, params.b, params.sigma, params.k_p, params.k_s, p, s).H;
  };
  const double p = simulation.x_final[0];
  const double s = simulation.x_final[1];
  try {
    result.final_H = payoff(p, s);
  } catch (const std::exception&) {
    result.final_H.reset();  // the Gaussian mass in [a, b] underflowed (status failed)
  }
  const ReducedGameMidpoint midpoint =
      AnalyzeReducedGame(params.a, params.b, params.sigma, params.k_p, params.k_s);
  const double h_ss = midpoint.hessian(1, 1);
  result.nash_class = h_ss < 0.0 ? "local_nash" : (h_ss > 0.0 ? "not_nash" : "degenerate");
  if (midpoint.gamma_hopf > 0.0) result.hopf_gamma = midpoint.gamma_hopf;
  const double middle = 0.5 * (params.a + params.b);
  const double distance = std::max(std::abs(p - middle), std::abs(s - middle));
  if (status == SimulationStatus::kConverged &&
      distance > kMidpointDistanceFraction * (params.b - params.a)) {
    AppendReason(result,
                 "converged at (" + internal::FormatShortest(p) + ", " +
                     internal::FormatShortest(s) +
                     "), not at the midpoint that nash_class and hopf_gamma describe");
  }
  return result;
}

}  // namespace

std::string SweepRunDirectory(const std::string& sweep_directory,
                              const SweepSpec& spec,
                              int index) {
  const std::string last = std::to_string(std::max(0, spec.size() - 1));
  std::string name = std::to_string(index);
  if (name.size() < last.size()) name.insert(0, last.size() - name.size(), '0');
  return (std::filesystem::path(sweep_directory) / "runs" / name).string();
}

std::optional<SweepRunResult> RunSweepRun(const SweepSpec& spec,
                                          int index,
                                          const std::function<bool()>& cancel,
                                          const std::string& run_directory) {
  if (spec.task == SweepTask::kReduced) return RunReducedRun(spec, index, cancel);
  SweepRunResult result;
  result.index = index;
  std::optional<Scenario> built;
  try {
    built = BuildRunScenario(spec, index);
  } catch (const ScenarioError& error) {
    result.status = "invalid";
    result.reason = error.what();
    return result;
  }
  const Scenario& scenario = *built;
  SimulationOptions options = scenario.simulation;
  options.progress = false;
  options.detect_cycles = spec.detect_cycles;
  const bool keep = spec.keep_runs && !run_directory.empty();
  if (!keep) {
    options.sample_payoff = false;  // rows need H only on a detected cycle
    options.path_tolerance = 0.0;   // and no drawn path
  }
  const SimulationResult run = Simulate(scenario.params, scenario.initial, options, cancel);
  if (run.status == SimulationStatus::kInterrupted) return std::nullopt;
  std::optional<GameEvaluation> final_evaluation;
  try {
    final_evaluation = EvaluateGame(scenario.params, run.final_state);
  } catch (const std::invalid_argument&) {
    // no evaluation at the final state, e.g. it left the domain (status failed)
  }
  if (keep) {
    WriteSimulationOutputs(
        run_directory, scenario, run, final_evaluation ? &*final_evaluation : nullptr);
  }
  result.status = ToString(run.status);
  result.reason = run.reason;
  result.t_final = run.t_final;
  result.field_evaluations = run.field_evaluations;
  if (run.cycle) {
    result.period = run.cycle->period;
    result.amplitude_max = run.cycle->amplitude.maxCoeff();
    result.H_min = run.cycle->H_min;
    result.H_max = run.cycle->H_max;
  }
  if (final_evaluation) result.final_H = final_evaluation->H;
  if (spec.task == SweepTask::kAnalyze) AnalyzeRun(scenario, run, result);
  return result;
}

// -------------------------------------------------------------- the runs --

std::string internal::SweepProgressText(int done, int total, int done_now, double elapsed_seconds) {
  const double rate = elapsed_seconds > 0.0 ? done_now / elapsed_seconds : 0.0;
  char text[96];
  std::snprintf(
      text,
      sizeof(text),
      "%d/%d runs  %.2f runs/s  ETA %s",
      done,
      total,
      rate,
      internal::ProgressLine::FormatEta(rate > 0.0 ? (total - done) / rate : -1.0).c_str());
  return text;
}

SweepSummary RunSweep(const SweepSpec& spec,
                      const std::string& directory,
                      const SweepOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  SweepResultsFile file(directory, spec, options.resume);
  SweepSummary summary;
  summary.total = spec.size();
  summary.skipped = file.done_count();
  const std::vector<int> pending = file.Pending();

  // One run per chunk, claimed in index order by ThreadCount() threads; the
  // runs' own passes are serial (a ParallelFor inside a ParallelFor body).
  // After a failure, or when options.cancel says so, no run starts and the
  // running ones are abandoned (not recorded).
  std::mutex mutex;  // guards file and completed
  int completed = 0;
  std::atomic<bool> stop{false};
  const auto cancelled = [&] { return stop.load() || (options.cancel && options.cancel()); };
  internal::ProgressLine progress(options.progress);
  internal::ParallelFor(static_cast<int>(pending.size()), 1, 1, [&](int begin, int end) {
    for (int slot = begin; slot < end && !cancelled(); ++slot) {
      try {
        const int index = pending[slot];
        const std::optional<SweepRunResult> result =
            RunSweepRun(spec, index, cancelled, SweepRunDirectory(directory, spec, index));
        if (!result) return;  // cancelled mid-run: not recorded
        const std::string row = SweepCsvRow(spec, *result);
        std::lock_guard<std::mutex> lock(mutex);
        file.Append(result->index, row);
        ++completed;
        const int done = summary.skipped + completed;
        progress.Update(
            summary.total > 0 ? static_cast<double>(done) / summary.total : 1.0,
            internal::SweepProgressText(done, summary.total, completed, progress.ElapsedSeconds()));
      } catch (...) {
        stop = true;
        throw;
      }
    }
  });
  progress.Clear();

  summary.completed = completed;
  summary.sorted = file.FinishSorted();
  summary.interrupted = !summary.sorted;
  summary.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace covgame
