// Parameter sweeps (sweep.h): the three tasks of a run, and the runs of a
// sweep on the thread pool.
#include "covgame/experiments/sweep.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <stdexcept>

#include "covgame/analysis/equilibrium.h"
#include "covgame/dynamics/cycle_detection.h"
#include "covgame/dynamics/ode_integrator.h"
#include "covgame/dynamics/reduced_game_simulation.h"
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

// Fraction of the trajectory's samples, at its end, averaged into the Newton
// start of a run that did not converge: the last quarter holds several
// periods of a cycle on the paper's cases, so the average sits near the
// cycle's centre, i.e. near the (unstable) equilibrium it surrounds.
constexpr double kTailFraction = 0.25;

std::optional<GameState> TailMean(const SimulationResult& run, int M, int N) {
  const std::size_t count = run.samples.size();
  if (count == 0) return std::nullopt;
  const std::size_t tail = std::max<std::size_t>(
      1, static_cast<std::size_t>(kTailFraction * static_cast<double>(count)));
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(run.final_state.Flatten().size());
  for (std::size_t k = count - tail; k < count; ++k) sum += run.samples[k].x;
  return GameState::Unflatten(sum / static_cast<double>(tail), M, N);
}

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
    if (std::optional<GameState> mean = TailMean(run, M, N)) starts.push_back(*mean);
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

// Task "reduced": the 1-D game integrated by Dormand-Prince (the same
// integrator and stopping rules as SimulateReducedGame and Simulate) with the
// samples fed to a CycleDetector, as Simulate does with detect_cycles; then
// the closed-form midpoint analysis (AnalyzeReducedGame).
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
  OdeOptions ode;
  ode.t_start = 0.0;
  ode.t_end = run.simulation.t_end;
  ode.output_dt = run.simulation.output_dt;
  ode.rtol = run.simulation.rtol;
  ode.atol = run.simulation.atol;
  ode.convergence_tol = run.simulation.convergence_tol;
  const OdeField field = [&params](double /*t*/, const OdeVector& x, OdeVector& dxdt) {
    Eigen::Vector2d f;
    try {
      f = ReducedGameField(params, x[0], x[1]);
    } catch (const std::domain_error& error) {  // mass underflow: s far outside [a, b]
      throw std::invalid_argument(error.what());
    }
    dxdt[0] = f[0];
    dxdt[1] = f[1];
  };
  const auto payoff = [&params](double p, double s) {
    return EvaluateReducedGame(params.a, params.b, params.sigma, params.k_p, params.k_s, p, s).H;
  };
  CycleDetector detector;
  bool cycle_confirmed = false;
  const OdeSampleObserver on_sample = [&](double t, const OdeVector& x) {
    if (!spec.detect_cycles || cycle_confirmed) return;
    double H = 0.0;
    try {
      H = payoff(x[0], x[1]);
    } catch (const std::domain_error& error) {
      throw std::invalid_argument(error.what());
    }
    cycle_confirmed = detector.Add(t, Eigen::Vector2d(x[0], x[1]), H);
  };
  const OdeStepObserver on_step = [&](double /*t*/) {
    return cycle_confirmed || (cancel && cancel());
  };
  const OdeSummary summary =
      IntegrateDormandPrince(field, OdeVector{run.p0, run.s0}, ode, on_sample, on_step);
  SimulationStatus status = SimulationStatus::kFailed;
  switch (summary.status) {
    case OdeStatus::kConverged:
      status = SimulationStatus::kConverged;
      break;
    case OdeStatus::kTEnd:
      status = SimulationStatus::kTEnd;
      break;
    case OdeStatus::kFailed:
      status = SimulationStatus::kFailed;
      break;
    case OdeStatus::kInterrupted:
      status = SimulationStatus::kInterrupted;
      break;
  }
  if (cycle_confirmed &&
      (summary.status == OdeStatus::kInterrupted || summary.status == OdeStatus::kTEnd)) {
    status = SimulationStatus::kPeriodic;  // as in Simulate
  }
  if (status == SimulationStatus::kInterrupted) return std::nullopt;
  result.status = ToString(status);
  result.reason = summary.reason;
  result.t_final = summary.t_final;
  result.field_evaluations = summary.field_evaluations;
  if (status == SimulationStatus::kPeriodic) {
    const PeriodicOrbit& orbit = *detector.orbit();
    result.period = orbit.period;
    result.amplitude_max = orbit.amplitude.maxCoeff();
    result.H_min = orbit.H_min;
    result.H_max = orbit.H_max;
  }
  const double p = summary.x_final.at(0);
  const double s = summary.x_final.at(1);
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

std::optional<SweepRunResult> RunSweepRun(const SweepSpec& spec,
                                          int index,
                                          const std::function<bool()>& cancel) {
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
  options.sample_payoff = false;  // rows need H only on a detected cycle
  const SimulationResult run = Simulate(scenario.params, scenario.initial, options, cancel);
  if (run.status == SimulationStatus::kInterrupted) return std::nullopt;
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
  try {
    result.final_H = EvaluateGame(scenario.params, run.final_state).H;
  } catch (const std::invalid_argument&) {
    result.final_H.reset();  // e.g. the state left the domain (status failed)
  }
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
        const std::optional<SweepRunResult> result = RunSweepRun(spec, pending[slot], cancelled);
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
