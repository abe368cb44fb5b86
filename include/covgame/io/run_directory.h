// Output writers: the JSON form of a game evaluation, trajectory CSV,
// summary.json, and atomic writes of a set of files into a directory.
//
// Numbers are written with full precision: JSON through nlohmann_json's
// shortest round-trip formatting, CSV with "%.17g". A non-finite number in
// JSON is written as null; the only one the game produces is
// lyapunov_ratio = +inf (agents exactly centroidal, adversaries not), so a
// null lyapunov_ratio means +inf. In CSV it is written as "inf".
#pragma once

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "covgame/dynamics/cycle_detection.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/game/game.h"
#include "covgame/io/scenario.h"

namespace covgame {

// An output directory or file could not be written. The message is one line
// naming the path and the system's reason. Nothing partial is left behind.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// {"H": H, "lyapunov_ratio": gamma_c or null (= +inf),
//  "agents": [{"position": [x, y], "mass": m_i, "centroid": [x, y],
//              "velocity": [x, y]}, ...],                      // i = 1..M
//  "adversaries": [{"position": [x, y], "centroid": [x, y],
//                   "weighted_mass": sum_i m_hat_ij, "velocity": [x, y]}, ...]}
// Precondition: `evaluation` was computed at `state` (sizes are checked;
// throws std::invalid_argument on mismatch).
nlohmann::json EvalToJson(const GameState& state, const GameEvaluation& evaluation);

// Echo of the scenario parameters:
// {"source", "domain": {"vertices"}, "agents": {"positions", "gain"},
//  "adversaries": {"positions", "gain", "sigma": [one per adversary]},
//  "simulation": {"t_end", "output_dt", "rtol", "atol", "converge_tol"}}.
nlohmann::json ScenarioToJson(const Scenario& scenario);

// Trajectory CSV: header "t,H,lyapunov_ratio,p1x,p1y,...,pMx,pMy,s1x,s1y,...,sNx,sNy",
// then one row per sample, every number as "%.17g". Throws
// std::invalid_argument when a sample's state size is not 2(M + N).
std::string TrajectoryCsv(const std::vector<TrajectorySample>& samples, int M, int N);

// The detected cycle: {"period", "multiplicity", "amplitude": [one per state
// coordinate, half peak-to-peak], "H_min", "H_max", "section_coordinate",
// "section_level", "t_section", "section_point", "return_residual",
// "period_residual", "crossings"} (fields of DetectedCycle, cycle_detection.h).
nlohmann::json CycleToJson(const DetectedCycle& orbit);

// summary.json:
// {"status": "converged" | "t_end" | "failed" | "interrupted" | "periodic",
//  "period": T or null (not periodic), "cycle": CycleToJson or null, "reason",
//  "t_final", "field_evaluations", "steps_accepted", "samples",
//  "lyapunov_ratio_max_tail": LyapunovRatioMaxTail(samples) (null = +inf, or
//           no samples),
//  "final": EvalToJson at result.final_state, or null when `final_evaluation`
//           is null (the final state has no evaluation, e.g. after a failure),
//  "scenario": ScenarioToJson(scenario)}.
// The tail of a trajectory for lyapunov_ratio_max_tail: the last
// ceil(n / kLyapunovTailDivisor) of the n output samples (the last 10%, at
// least one; integer arithmetic, so 30 samples give exactly 3). With the
// uniform output grid this is the last 10% of the simulated time, long after
// the transient for the runs that converge or cycle.
inline constexpr std::size_t kLyapunovTailDivisor = 10;

// sup of lyapunov_ratio (eq. gammac; GameEvaluation::lyapunov_ratio) over the
// tail samples; +inf if any tail sample has +inf; NaN for no samples.
double LyapunovRatioMaxTail(const std::vector<TrajectorySample>& samples);

nlohmann::json SummaryToJson(const Scenario& scenario,
                             const SimulationResult& result,
                             const GameEvaluation* final_evaluation);

// Writes every (file name, contents) pair into `directory`, creating it (and
// its parents) if missing. Each file is first written to DIR/.NAME.tmp; only
// when all temporaries are complete are they renamed into place. On any
// failure the temporaries are removed, files already renamed by this call are
// removed, a directory created by this call is removed if empty, and
// OutputError is thrown. File names must be plain names (no '/').
void WriteFilesAtomically(const std::string& directory,
                          const std::vector<std::pair<std::string, std::string>>& files);

// Writes DIR/trajectory.csv and DIR/summary.json atomically (see above).
void WriteSimulationOutputs(const std::string& directory,
                            const Scenario& scenario,
                            const SimulationResult& result,
                            const GameEvaluation* final_evaluation);

}  // namespace covgame
