// Time integration of the gradient descent-ascent dynamics (paper, eqs.
// integrators, up, us): x' = f(x), x = [P; S].
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "covgame/dynamics/cycle_detection.h"
#include "covgame/game/game.h"

namespace covgame {

enum class SimulationStatus {
  kConverged,    // ||f(x)||_inf < convergence_tol
  kTEnd,         // reached t_end
  kFailed,       // integration could not continue (reason says why)
  kInterrupted,  // stopped by the caller's cancel flag (e.g. SIGINT)
  kPeriodic,     // converged to a periodic orbit (detect_cycles; see periodic.h)
};

// "converged", "t_end", "failed", "interrupted", "periodic".
const char* ToString(SimulationStatus status);

struct SimulationOptions {
  double t_end = 300.0;
  double output_dt = 0.5;  // dense-output interval
  double rtol = 1e-8;      // Dormand-Prince 5(4) relative tolerance
  double atol = 1e-8;      // absolute tolerance (length units)
  // Stop with kConverged when the field's max-norm falls below this
  // (length / time units). 0 disables the test.
  double convergence_tol = 1e-9;
  bool progress = false;  // progress indicator on stderr
  // Feed the output samples to a CycleDetector (periodic.h) and stop with
  // kPeriodic once a cycle is confirmed. Off by default in the library; the
  // CLI turns it on.
  bool detect_cycles = false;
  CycleDetectorOptions cycle;
  // Evaluate the payoff H and lyapunov_ratio at every output sample. When
  // false, samples carry t and x only (H = NaN, lyapunov_ratio = 0), which
  // saves one game evaluation per sample; a detected cycle still gets its H
  // range, from H evaluated on the samples the detector reads. Everything
  // else (trajectory, status, period) is the same either way.
  bool sample_payoff = true;
};

// One output sample.
struct TrajectorySample {
  double t = 0.0;
  Eigen::VectorXd x;  // flat state
  double H = 0.0;
  double lyapunov_ratio = 0.0;
};

struct SimulationResult {
  SimulationStatus status = SimulationStatus::kFailed;
  std::string reason;
  double t_final = 0.0;
  std::vector<TrajectorySample> samples;  // at t = 0, output_dt, 2 output_dt, ..., t_final
  GameState final_state;
  long field_evaluations = 0;
  long steps_accepted = 0;
  // Set when status is kPeriodic: the detected orbit (period, amplitudes,
  // H range over the last period).
  std::optional<PeriodicOrbit> cycle;
};

// Integrates from `initial` under `params`. Never throws for an outcome of the
// dynamics (a state leaving the domain, coincident agents): those end with
// kFailed and a reason. `cancel`, if given, is polled between steps.
SimulationResult Simulate(const GameParameters& params,
                          const GameState& initial,
                          const SimulationOptions& options,
                          const std::function<bool()>& cancel = nullptr);

// The mean of the flat states x over the last `fraction` (in (0, 1]) of the
// samples: the last max(1, floor(fraction * samples.size())) of them, summed
// in order and divided by their count. For a trajectory on a limit cycle
// this is close to the centre of the orbit. nullopt when there are no
// samples.
std::optional<Eigen::VectorXd> TrajectoryTailMean(const std::vector<TrajectorySample>& samples,
                                                  double fraction);

}  // namespace covgame
