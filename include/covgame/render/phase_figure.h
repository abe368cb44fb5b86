// Phase diagrams of a finished sweep: reads DIR/results.csv
// written by `covgame sweep` (sweep.h), assigns each run a regime from its
// status and Nash class, and draws the runs in a plane of two parameters,
// by default (gamma, sigma) with gamma = k_p / k_s = agents.gain /
// adversaries.gain (paper, Section "Bifurcation of the Dynamical System").
//
// Display code: every number comes from results.csv (or, for a key that is
// not a column, from the scenario of run 0 of DIR/sweep.toml).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "covgame/io/run_directory.h"
#include "covgame/render/gnuplot.h"

namespace covgame {

// Regime of one run, in the order of the legend.
enum class PhaseRegime {
  kConvergedNash,     // status converged, nash_class local_nash
  kConvergedNotNash,  // status converged, nash_class not_nash or degenerate
                      // (the strict second-order Nash test fails)
  kConvergedUnknown,  // status converged, no Nash class (task = simulate, or
                      // Newton did not find the equilibrium)
  kPeriodic,          // status periodic (a limit cycle was detected)
  kOther,             // t_end, failed, invalid, anything else
};
inline constexpr int kPhaseRegimeCount = 5;

// "converged_nash", "converged_not_nash", "converged_unknown", "periodic",
// "other".
const char* ToString(PhaseRegime regime);

// The regime of a run from its results.csv `status` and `nash_class` fields.
PhaseRegime ClassifyRegime(const std::string& status, const std::string& nash_class);

// The special axis key "gamma": agents.gain / adversaries.gain.
inline constexpr const char* kGammaKey = "gamma";
// The axis key "epsilon" of a reduced (1-D game) sweep: (b - a) / (2 sigma).
inline constexpr const char* kEpsilonKey = "epsilon";

struct PhasePoint {
  int index = 0;  // run index
  double x = 0.0;
  double y = 0.0;
  PhaseRegime regime = PhaseRegime::kOther;
};

// What the runs of a reduced sweep share, for the closed-form delay
// crossings (reduced_game.h), which depend on the interval, sigma, k_s, gamma
// and the total delay only. A delay that differs between runs is NaN.
struct ReducedPhaseCommon {
  double a = 0.0, b = 0.0, sigma = 0.0, k_s = 0.0;
  double tau_p = 0.0, tau_s = 0.0;
};

struct PhaseData {
  std::string x_key, y_key;
  // The sweep ran the reduced 1-D game (task = "reduced" in SWEEP_DIR/sweep.toml).
  bool reduced = false;
  // A reduced sweep whose runs share a, b, sigma and k_s; empty otherwise.
  std::optional<ReducedPhaseCommon> reduced_common;
  std::vector<PhasePoint> points;     // by run index
  int count[kPhaseRegimeCount] = {};  // runs per regime
  // One line per axis on which every run has the same value (not swept).
  std::vector<std::string> warnings;
};

// Reads SWEEP_DIR/results.csv and maps each row to (x, y, regime). A key is
// a column of results.csv, "gamma", or a scalar scenario key that the sweep
// did not vary (agents.gain, adversaries.gain, adversaries.sigma with one
// sigma), read from the scenario of run 0 of SWEEP_DIR/sweep.toml.
// Reduced sweeps (task = "reduced"): a key is a column or any key of
// kReducedSweepKeys (sweep.h), "gamma" and "epsilon" included, derived per
// row from BuildReducedRun of SWEEP_DIR/sweep.toml.
// An empty key takes the default: x = gamma, y = adversaries.sigma; for a
// reduced sweep x = epsilon, y = gamma.
// Throws RunDirError (message names the file: missing, malformed, unknown
// key, non-numeric value, an empty cell of an axis column -- a column that
// has values only for some runs -- no rows). An axis with one value in
// every run is not an error; it is named in `warnings`.
PhaseData LoadPhaseData(const std::filesystem::path& sweep_dir,
                        const std::string& x_key,
                        const std::string& y_key);

// The phase figure "phase": filled boxes centred on each run, half the
// smallest spacing of the distinct x (y) values wide (high), one colour per
// regime present, with the run counts in the legend. Data file phase.dat:
// "x y regime_index half_width half_height index".
//
// 1-D overlay: for a reduced sweep drawn in the (epsilon, gamma) plane
// (either orientation), the Hopf curve gamma_H(epsilon) = mu4/mu2 - 1 of
// AnalyzeReducedGame for epsilon from epsilon_c to the end of the epsilon
// range (kPhaseOverlaySamples points), and the line epsilon = epsilon_c
// (EpsilonCritical()), both from reduced_game.h's closed forms. Data file
// phase_overlay.dat: block 0 "epsilon gamma_hopf", block 1 the two end
// points "epsilon_c gamma" of the line (gnuplot `index 0` / `index 1`).
//
// Delay overlay: for a reduced sweep drawn in the (gamma, tau) plane, tau an
// agents.delay or adversaries.delay axis (either orientation), whose runs
// share a, b, sigma, k_s and the other delay, the first kPhaseDelayCrossings
// crossing delays tau_n(gamma) of ReducedGameDelayCrossings for gamma above
// gamma_H (where the midpoint is stable without delay), minus the fixed other
// delay (only the total delay enters), and the line gamma = gamma_H; the
// plot draws tau_0 always and a further tau_n only where it enters the
// plotted delay range. Data
// file phase_overlay.dat: block 0 "gamma tau_0 tau_1 ...", block 1 the two
// end points "gamma_H tau" of the line.
inline constexpr int kPhaseOverlaySamples = 400;
inline constexpr int kPhaseDelayCrossings = 3;
GnuplotFigure PhaseFigure(const PhaseData& data);

// RenderGnuplotFigures({PhaseFigure(data)}, out_dir, formats):
// phase.{gp,dat} and the images asked for (default png, svg).
std::vector<std::filesystem::path> WritePhaseDiagram(const PhaseData& data,
                                                     const std::filesystem::path& out_dir,
                                                     const std::vector<std::string>& formats = {
                                                         "png", "svg"});

}  // namespace covgame
