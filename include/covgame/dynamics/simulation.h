// Time integration of the games' gradient descent-ascent dynamics: the 2-D
// game (paper, eqs. up, us: x' = f(x), x = [P; S]) and the reduced 1-D game
// (eq. 2d: x = (p, s)), by one integrator (IntegrateDormandPrince,
// ode_integrator.h) with one set of stopping rules, optional on-line cycle
// detection (cycle_detection.h) and the payoff sampled along the trajectory.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "covgame/dynamics/autonomous_system.h"
#include "covgame/dynamics/cycle_detection.h"
#include "covgame/dynamics/dde_integrator.h"
#include "covgame/game/game.h"

namespace covgame {

enum class SimulationStatus {
  kConverged,    // ||f(x)||_inf < convergence_tol
  kTEnd,         // reached t_end
  kFailed,       // integration could not continue (reason says why)
  kInterrupted,  // stopped by the caller's cancel flag (e.g. SIGINT)
  kPeriodic,     // converged to a periodic orbit (detect_cycles; cycle_detection.h)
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
  // Feed the output samples to a CycleDetector (cycle_detection.h) and stop
  // with kPeriodic once a cycle is confirmed. Off by default in the library;
  // the CLI turns it on.
  bool detect_cycles = false;
  CycleDetectorOptions cycle;
  // Evaluate the payoff H and lyapunov_ratio at every output sample. When
  // false, samples carry t and x only (H = NaN, lyapunov_ratio = 0), which
  // saves one game evaluation per sample; a detected cycle still gets its H
  // range, from H evaluated on the samples the detector reads. Everything
  // else (trajectory, status, period) is the same either way.
  bool sample_payoff = true;
  // Information delays (docs/delay.md), >= 0, units of time: the agents see
  // the adversaries tau_p late and the adversaries see the agents tau_s late,
  //   p_i' = k_p (c^p_i(P(t), S(t - tau_p)) - p_i(t)),
  //   s_j' = k_s (c^s_j(P(t - tau_s), S(t)) - s_j(t)),
  // with the constant initial history x(t) = x0 for t <= 0. Both 0 (the
  // default): the ODE of eqs. up, us, integrated exactly as without delays.
  double tau_p = 0.0;
  double tau_s = 0.0;
  // The initial history of a delayed run (dde_integrator.h), when set:
  // x(t) = history.value(t) for t <= 0 in place of the constant x0, e.g. the
  // past of an earlier run (SampledDelayHistory, sampled_history.h). The run
  // still starts from the x0 given to Simulate, which must equal
  // history.value(0) exactly (build both from the same history; throws
  // std::invalid_argument otherwise). Without delays only that start state
  // matters: the ODE run is the same with or without the history.
  DelayHistory history;
  // Where `history` came from, for the record (summary.json
  // scenario.simulation.history, io/run_directory.h): the file and its time
  // that is the run's t = 0. Not read by the simulation.
  std::string history_file;
  double history_t0 = 0.0;
  // The drawn path (SimulationResult::path), for a state of 2-D points
  // (x, y pairs: the game's agents and adversaries). When > 0, in length
  // units: the path is a polyline through the solution, taken from the
  // integrator's dense output, whose every point's chord deviates from the
  // solution by at most this much -- dense where the trajectories bend,
  // sparse where they run straight or rest. 0 (the default): no path.
  double path_tolerance = 0.0;
};

// The reduced game's defaults: its closed-form field is cheap, so a longer
// run (t_end 1000), a finer output grid (0.1) and tighter tolerances (1e-10).
SimulationOptions ReducedGameSimulationOptions();

// One output sample.
struct TrajectorySample {
  double t = 0.0;
  Eigen::VectorXd x;  // flat state
  double H = 0.0;
  double lyapunov_ratio = 0.0;  // 0 for the reduced game, which has none
};

struct SimulationResult {
  SimulationStatus status = SimulationStatus::kFailed;
  std::string reason;
  double t_final = 0.0;
  std::vector<TrajectorySample> samples;  // at t = 0, output_dt, 2 output_dt, ..., t_final
  Eigen::VectorXd x_final;                // flat state at t_final
  GameState final_state;                  // x_final unflattened (2-D game only; else empty)
  long field_evaluations = 0;
  long steps_accepted = 0;
  // Set when status is kPeriodic: the detected orbit (period, amplitudes,
  // H range over the last period).
  std::optional<DetectedCycle> cycle;
  // With SimulationOptions::path_tolerance > 0: the drawn path, from t = 0
  // to t_final (t and x only; H is NaN). Every point of the solution lies
  // within path_tolerance of the polyline: between consecutive path points
  // each 2-D point of the state stays that close to its chord, checked at
  // the integrator's steps and, by halving, inside them. Empty otherwise.
  std::vector<TrajectorySample> path;
};

// The payoff at a flat state, for TrajectorySample::H and lyapunov_ratio.
// May throw std::invalid_argument for a state outside the game's domain.
struct PayoffSample {
  double H = 0.0;
  double lyapunov_ratio = 0.0;
};
using PayoffFunction = std::function<PayoffSample(const Eigen::VectorXd& x)>;

// Integrates x' = system.field(x) from x0 (t = 0) under `options`, sampling
// `payoff` as the options say. Never throws for an outcome of the dynamics:
// a field that throws std::invalid_argument or std::domain_error (a state
// outside its domain) ends the run with kFailed and a reason. `cancel`, if
// given, is polled between steps. Throws std::invalid_argument for invalid
// options (ode_integrator.h) and std::logic_error for a field of the wrong
// size. final_state stays empty (the game overloads set it).
SimulationResult SimulateSystem(const AutonomousSystem& system,
                                const PayoffFunction& payoff,
                                const Eigen::VectorXd& x0,
                                const SimulationOptions& options,
                                const std::function<bool()>& cancel = nullptr);

// A field with delayed arguments, F(x(t), x(t - tau_p), x(t - tau_s)) (the
// delays of SimulationOptions). Same exception contract as
// AutonomousSystem::field.
using DelayedSystemField = std::function<Eigen::VectorXd(
    const Eigen::VectorXd& x, const Eigen::VectorXd& x_tau_p, const Eigen::VectorXd& x_tau_s)>;

// SimulateSystem for a delay equation x' = F(x(t), x(t - tau_p), x(t - tau_s))
// with the constant initial history x0, or options.history when set
// (IntegrateDelayed, dde_integrator.h): same samples, stopping rules, cycle
// detection and errors. With tau_p = tau_s = 0 it integrates x' = F(x, x, x)
// as an ODE. Throws std::invalid_argument for a negative or non-finite
// delay, and for an options.history whose value at 0 is not x0.
SimulationResult SimulateDelayedSystem(const DelayedSystemField& field,
                                       const PayoffFunction& payoff,
                                       const Eigen::VectorXd& x0,
                                       const SimulationOptions& options,
                                       const std::function<bool()>& cancel = nullptr);

// The delayed fields of the two games (docs/derivations.md, "Delayed
// information"): the agents' block is the undelayed field's at
// (P(t), S(t - tau_p)), the adversaries' block at (P(t - tau_s), S(t)).
DelayedSystemField DelayedGameField(const GameParameters& params, int M, int N);
DelayedSystemField DelayedReducedGameField(const ReducedGameParameters& params);

// The 2-D game from `initial` under `params`: F = GameField, H and
// lyapunov_ratio from EvaluateGame. An agent leaving the domain or
// coincident agents end the run with kFailed.
// Contract on any input (tests/experiments/contract_test.cc): throws only
// std::invalid_argument, for invalid options (including more than
// kMaxOutputSamples samples, ode_integrator.h); a state or parameters that
// EvaluateGame rejects (coincident agents, a site outside the domain, a NaN
// coordinate, M = 0, N = 0, sigma or a gain outside the accepted ranges of
// game.h) end the run with kFailed and a reason. kConverged, kTEnd and
// kPeriodic carry finite samples only: a NaN field fails the run.
// options.tau_p, tau_s > 0: the delayed game (SimulateDelayedSystem on
// DelayedGameField); a negative or non-finite delay throws
// std::invalid_argument.
SimulationResult Simulate(const GameParameters& params,
                          const GameState& initial,
                          const SimulationOptions& options,
                          const std::function<bool()>& cancel = nullptr);

// The reduced 1-D game from (p0, s0): F = EvaluateReducedGame(...).field, H
// its payoff. The Gaussian mass in [a, b] underflowing (s ~37 sigma outside)
// ends the run with kFailed. Throws std::invalid_argument for invalid
// parameters, before integrating. Delays as for the 2-D game
// (DelayedReducedGameField).
SimulationResult Simulate(const ReducedGameParameters& params,
                          double p0,
                          double s0,
                          const SimulationOptions& options = ReducedGameSimulationOptions(),
                          const std::function<bool()>& cancel = nullptr);

// The mean of the flat states x over the last `fraction` (in (0, 1]) of the
// samples: the last max(1, floor(fraction * samples.size())) of them, summed
// in order and divided by their count. For a trajectory on a limit cycle
// this is close to the centre of the orbit. nullopt when there are no
// samples.
std::optional<Eigen::VectorXd> TrajectoryTailMean(const std::vector<TrajectorySample>& samples,
                                                  double fraction);

// Half the peak-to-peak range of each coordinate over the samples with
// t >= run.t_final - time_fraction * run.t_final (the runs start at t = 0):
// ~0 for a converged run, a cycle's amplitude for a run on a limit cycle.
// Zero when no sample is in the tail.
Eigen::VectorXd TrajectoryTailHalfRange(const SimulationResult& run, double time_fraction);

}  // namespace covgame
