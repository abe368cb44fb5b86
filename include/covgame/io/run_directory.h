// The run directory written by `covgame simulate --out DIR` (and by
// `covgame analyze`, whose pre-simulation is a run): DIR/trajectory.csv and
// DIR/summary.json. The writer and the reader of the format live here
// together; the reader accepts exactly what the writer writes.
//
// Numbers are written as their shortest round-trip decimal, so a run read
// back holds the same doubles as the run written. JSON has no inf or NaN: a
// non-finite number is written as null; the only one the game produces is
// lyapunov_ratio = +inf (agents exactly centroidal, adversaries not), so a
// null lyapunov_ratio means +inf. In CSV it is written as "inf".
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "covgame/dynamics/simulation.h"
#include "covgame/game/game.h"
#include "covgame/io/atomic_write.h"
#include "covgame/io/scenario.h"

namespace covgame {

// ---- writing ----

// The game quantities at `state` as JSON text (indented by 2, no final
// newline), the output of `covgame eval`:
// {"H": H, "lyapunov_ratio": gamma_c or null (= +inf),
//  "agents": [{"position": [x, y], "mass": m_i, "centroid": [x, y],
//              "velocity": [x, y]}, ...],                      // i = 1..M
//  "adversaries": [{"position": [x, y], "centroid": [x, y],
//                   "weighted_mass": sum_i m_hat_ij, "velocity": [x, y]}, ...]}
// Precondition: `evaluation` was computed at `state` (sizes are checked;
// throws std::invalid_argument on mismatch).
std::string EvalJson(const GameState& state, const GameEvaluation& evaluation);

// The same, describing the model evaluated: when `params` has full
// covariances Sigma_j (eq. phij; GameParameters::covariance), each
// adversary's object also has "covariance": [[a, b], [b, c]], the Sigma_j
// the game used (sigma_j is then only a display scale). Isotropic
// adversaries: equal to EvalJson(state, evaluation). Throws
// std::invalid_argument as above, or when the covariances are not one per
// adversary.
std::string EvalJson(const GameParameters& params,
                     const GameState& state,
                     const GameEvaluation& evaluation);

// trajectory.csv: header "t,H,lyapunov_ratio,p1x,p1y,...,pMx,pMy,s1x,s1y,...,sNx,sNy",
// then one row per sample. Throws std::invalid_argument when a sample's
// state size is not 2(M + N).
std::string TrajectoryCsv(const std::vector<TrajectorySample>& samples, int M, int N);

// path.csv: the header t,p1x,p1y,...,sNx,sNy, then one row per point of
// SimulationResult::path (none when the run kept no path).
std::string PathCsv(const std::vector<TrajectorySample>& path, int M, int N);

// The tail of a trajectory for lyapunov_ratio_max_tail: the last
// ceil(n / kLyapunovTailDivisor) of the n output samples (the last 10%, at
// least one; integer arithmetic, so 30 samples give exactly 3). With the
// uniform output grid this is the last 10% of the simulated time, long after
// the transient for the runs that converge or cycle.
inline constexpr std::size_t kLyapunovTailDivisor = 10;

// sup of lyapunov_ratio (eq. gammac; GameEvaluation::lyapunov_ratio) over the
// tail samples; +inf if any tail sample has +inf; NaN for no samples.
double LyapunovRatioMaxTail(const std::vector<TrajectorySample>& samples);

// summary.json as text (indented by 2, no final newline):
// {"status": "converged" | "t_end" | "failed" | "interrupted" | "periodic",
//  "period": T or null (not periodic),
//  "cycle": null, or the fields of DetectedCycle (cycle_detection.h):
//           {"period", "multiplicity", "amplitude": [one per state
//            coordinate, half peak-to-peak], "H_min", "H_max",
//            "section_coordinate", "section_level", "t_section",
//            "section_point", "return_residual", "period_residual",
//            "crossings"},
//  "reason", "t_final", "field_evaluations", "steps_accepted", "samples",
//  "lyapunov_ratio_max_tail": LyapunovRatioMaxTail(samples) (null = +inf, or
//           no samples),
//  "final": the EvalJson(scenario.params, ...) object at
//           result.final_state (so each adversary has its "covariance"
//           when the scenario has full covariances), or null when
//           `final_evaluation` is null (the final state has no evaluation,
//           e.g. after a failure),
//  "scenario": {"source", "domain": {"vertices"}, "agents": {"positions",
//               "gain"}, "adversaries": {"positions", "gain", "sigma": [one
//               per adversary]}, "simulation": {"t_end", "output_dt",
//               "rtol", "atol", "converge_tol", and for a run from a given
//               initial history (SimulationOptions::history) "history":
//               {"file": the file it was read from or null, "t0": that
//               file's time at the run's t = 0}}}}.
std::string SummaryJson(const Scenario& scenario,
                        const SimulationResult& result,
                        const GameEvaluation* final_evaluation);

// EvaluateGame at result.final_state, or nullopt when that state has no
// evaluation (no partition: an agent left the domain, two agents coincide),
// which summary.json records as "final": null.
std::optional<GameEvaluation> FinalEvaluation(const GameParameters& params,
                                              const SimulationResult& result);

// Writes DIR/trajectory.csv, DIR/path.csv and DIR/summary.json together with
// WriteFilesAtomically
// (atomic_write.h; throws OutputError).
void WriteSimulationOutputs(const std::string& directory,
                            const Scenario& scenario,
                            const SimulationResult& result,
                            const GameEvaluation* final_evaluation);

// ---- reading ----

// A covgame output directory that cannot be read (a run directory here; an
// analysis directory in analysis_directory.h): missing file, malformed
// CSV/JSON, inconsistent sizes. The message names the file and what is
// wrong; the CLI prints it and exits with code 2.
class RunDirError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A run as stored on disk: the game parameters from summary.json and one
// sample per row of trajectory.csv.
struct RunData {
  std::filesystem::path run_dir;
  std::string status;  // summary.json "status" ("converged", "t_end", ...)
  std::string reason;  // summary.json "reason"
  GameParameters params;
  std::vector<double> t;               // sample times, non-decreasing
  std::vector<double> H;               // H(t) as written by the simulator
  std::vector<double> lyapunov_ratio;  // as written (may hold inf)
  std::vector<GameState> states;       // (P, S) at each sample
  // The drawn path (path.csv, SimulationResult::path): times and states of
  // a polyline within the run's simulation.path_tolerance of the solution.
  // Empty when the run has none.
  std::vector<double> path_t;
  std::vector<GameState> path_states;
  // The integrator tolerances of the run (summary.json scenario.simulation
  // rtol and atol), 0 when the summary does not record them.
  double rtol = 0.0;
  double atol = 0.0;

  int M() const { return states.empty() ? 0 : states.front().M(); }
  int N() const { return states.empty() ? 0 : states.front().N(); }
  int size() const { return static_cast<int>(t.size()); }
};

// Reads RUN_DIR/trajectory.csv and RUN_DIR/summary.json as WriteSimulationOutputs
// writes them: the trajectory header for some M >= 1 and N >= 1, at least one
// row, t non-decreasing; summary.json's "status", "reason",
// "scenario.domain.vertices", "scenario.agents.gain",
// "scenario.adversaries.gain" and "scenario.adversaries.sigma" (one per
// adversary), and "final.agents" (when not null) with M entries.
// Throws RunDirError naming the file (and the line of a bad CSV row).
RunData LoadRunDir(const std::filesystem::path& run_dir);

// The state of one row of a trajectory.csv (as TrajectoryCsv writes it):
// the last row, or with `at` the row whose t is within kTrajectoryTimeSlack
// (relative to max(1, |at|)) of it. Throws RunDirError naming the file for
// a malformed file or when no row has that time (the message gives the
// range of t and the nearest row's time).
inline constexpr double kTrajectoryTimeSlack = 1e-12;
GameState LoadTrajectoryState(const std::filesystem::path& csv_path,
                              std::optional<double> at = std::nullopt);

// The times and states of every row of a trajectory.csv or a path.csv (told
// apart by the header: trajectory.csv's second column is H), as the writers
// write them: t non-decreasing, at least one row. Throws RunDirError naming
// the file (and the line of a bad row).
struct TrajectoryRows {
  std::vector<double> t;
  std::vector<GameState> states;
};
TrajectoryRows LoadTrajectoryRows(const std::filesystem::path& csv_path);

// The RunData that LoadRunDir returns for the directory that
// WriteSimulationOutputs(dir, scenario, result, ...) writes, without the
// round trip through files (run_dir empty).
RunData MakeRunData(const Scenario& scenario, const SimulationResult& result);

}  // namespace covgame
