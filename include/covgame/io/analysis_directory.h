// The analysis directory written by `covgame analyze --out DIR`:
// DIR/analysis.json and DIR/loci.csv (format in docs/analysis.md), next to
// the run directory of the pre-simulation (run_directory.h). The writer and
// the reader of the format live here together; the reader accepts exactly
// what the writer writes. Also the reader of the Newton start of
// `covgame analyze --from-state FILE`, which takes these files as input.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "covgame/analysis/delay_chart.h"
#include "covgame/analysis/delay_stability.h"
#include "covgame/analysis/pipeline.h"
#include "covgame/game/game.h"
#include "covgame/io/run_directory.h"
#include "covgame/io/scenario.h"

namespace covgame {

inline constexpr const char* kAnalysisFileName = "analysis.json";
inline constexpr const char* kLociFileName = "loci.csv";

// ---- writing ----

// analysis.json as text (indented by 2, no final newline):
// {"start", "newton_status", "newton_reason", "newton_iterations",
//  "residual" (null when not finite), "residual_history",
//  "equilibrium": the EvalJson object at the equilibrium, or null when Newton
//                 did not converge; and when it converged
//  "hessian": {"pp_eigenvalues", "ss_eigenvalues", "pp_tolerance", "ss_tolerance"},
//  "nash": "local_nash" | "not_nash" | "degenerate",
//  "stability": {"gamma", "eigenvalues": [[re, im], ...], "stable"},
//  "bifurcations": [{"type", "gamma", "omega", "real_part", "unstable_below",
//                    "unstable_above", "direction"}, ...],
//  "gamma_range": [lo, hi], "loci": "loci.csv"}
// (hessian, nash, stability, bifurcations and loci are null otherwise, and
// gamma_range is absent).
std::string AnalysisJson(const AnalysisResult& result);

// The same, describing the game analysed: the equilibrium is the
// EvalJson(params, ...) object, so with full covariances each adversary
// also has its "covariance" (what WriteAnalysisOutputs writes).
std::string AnalysisJson(const GameParameters& params, const AnalysisResult& result);

// loci.csv: header "gamma,index,re,im", then one row per eigenvalue per grid
// point, in the order of `loci` and of each point's eigenvalues.
std::string EigenvalueLociCsv(const std::vector<EigenvalueLociPoint>& loci);

// ---- delayed information (docs/delay.md) ----

inline constexpr const char* kDelayLociFileName = "delay_loci.csv";
inline constexpr const char* kDelayChartFileName = "delay_chart.csv";

// delay_loci.csv of `covgame analyze --delay-range`: header "tau,root,re,im",
// then one row per rightmost characteristic root lambda (index `root`, by
// decreasing real part) per total delay tau = tau_p + tau_s of the scan;
// numbers as %.17g.
std::string DelayLociCsv(const DelayScan& scan);

// delay_chart.csv of `covgame delay-chart`: header
// "gamma,re_without_delay,critical_tau,omega", one row per column; a column
// without a critical delay has critical_tau "inf" (stable over the range)
// or "0" (unstable without delay) and an empty omega; numbers as %.17g.
std::string DelayChartCsv(const std::vector<DelayChartColumn>& chart);

// delay_boundary.csv of `covgame delay-chart`: header
// "gamma,critical_tau,omega,branch", one row per gamma of the continuation
// grid where the boundary exists (DelayBoundary::boundary, branch the index
// of the branch that gives it; a change of branch is a corner); %.17g.
inline constexpr const char* kDelayBoundaryFileName = "delay_boundary.csv";
std::string DelayBoundaryCsv(const DelayBoundary& boundary);

// Writes DIR/analysis.json, and DIR/loci.csv when Newton converged, with
// WriteFilesAtomically; then, when the analysis ran a pre-simulation with
// samples, its run directory (WriteSimulationOutputs: trajectory.csv and
// summary.json), so that plot, animate and view also work on DIR.
// Throws OutputError.
void WriteAnalysisOutputs(const std::string& directory,
                          const Scenario& scenario,
                          const AnalysisResult& result);

// ---- reading ----

// The parts of an analysis directory that are drawn.
struct AnalysisData {
  std::filesystem::path dir;
  std::string nash;                       // "local_nash" | "not_nash" | "degenerate"
  double gamma = 0.0;                     // the scenario's k_p / k_s
  Eigen::VectorXd pp_eigenvalues;         // of H_pp, ascending
  Eigen::VectorXd ss_eigenvalues;         // of H_ss, ascending
  std::vector<EigenvalueLociPoint> loci;  // loci.csv, increasing gamma
  std::vector<Bifurcation> bifurcations;  // analysis.json "bifurcations"
};

// True when `dir` holds analysis.json and loci.csv.
bool IsAnalysisDir(const std::filesystem::path& dir);

// What analysis.json (and `covgame analyze`) say about per-member gains
// and speed limits. With per-member gains analysis.json has "gains":
// {"agents": [k_p w^p_i], "adversaries": [k_s w^s_j], "note"}; with a
// speed limit "speed_limit": {"agents": u^p_max or null (none),
// "adversaries": ..., "note"}.
inline constexpr const char* kGammaScalesAgentGainsNote =
    "gamma = k_p / k_s is the common factor of the agents' gains: the scan multiplies every "
    "agent's gain by the same factor, keeping their ratios";
inline constexpr const char* kSpeedLimitInactiveNote =
    "the speed limit is inactive at an equilibrium (every velocity is 0 there), so the "
    "Jacobian, the Nash test and the gamma scan are those of the unlimited game";

// Reads DIR/analysis.json and DIR/loci.csv. Throws RunDirError naming the
// file and what is wrong (missing file, no equilibrium in analysis.json,
// malformed CSV row, a gamma with a different eigenvalue count).
AnalysisData LoadAnalysisDir(const std::filesystem::path& dir);

// The state in a JSON file given as a Newton start: {"p": [[x, y], ...],
// "s": [[x, y], ...]} (an entry may also be {"position": [x, y]}), a
// summary.json (its "final"), an analysis.json (its "equilibrium"), or the
// output of `covgame eval`; or, for a path ending in ".csv", a
// trajectory.csv row (LoadTrajectoryState: the last row, or the row at time
// `at`). `at` with a JSON file is an error. Throws RunDirError with a
// message that starts with `path` (cannot open, not JSON, none of these
// forms, no row at `at`).
GameState LoadStartState(const std::string& path, std::optional<double> at = std::nullopt);

// LoadStartState for a start in the game of `params` (what --from-state
// reads): a state object that lists an adversary's "covariance" (the
// EvalJson layout: summary.json's "final", analysis.json's "equilibrium",
// `covgame eval`; or an "s" entry {"position": [x, y], "covariance": [[a,
// b], [b, c]]}) comes from a game, and that game must be this one. Each
// listed covariance must equal the Sigma_j of `params` (its
// params.covariance[j], or sigma_j^2 I when isotropic) to within
// kStateCovarianceSlack of its largest entry; otherwise RunDirError
// "PATH: KEY[j].covariance [[..]] is not the scenario's covariance of
// adversary j+1, [[..]]: ...", and nothing is started. Entries without a
// covariance carry no claim and are accepted (a {"p", "s"} state, a
// trajectory.csv row, files of isotropic runs or of older versions). The
// check applies when the state has the scenario's number of adversaries
// (team sizes are the caller's check, as for LoadStartState).
//
// Why a slack of 1e-12 and not 0: files written by covgame hold the
// shortest round-trip decimals, so they match bit for bit; the slack only
// absorbs a covariance retyped with 12 or more significant digits.
inline constexpr double kStateCovarianceSlack = 1e-12;
GameState LoadStartState(const std::string& path,
                         const GameParameters& params,
                         std::optional<double> at = std::nullopt);

}  // namespace covgame
