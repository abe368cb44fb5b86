// `covgame analyze`: equilibrium, local Nash test and stability versus gamma
// for a scenario (library: covgame/analysis/equilibrium.h, AnalyzeGame). Prints a
// readable summary and writes DIR/analysis.json and DIR/loci.csv
// (covgame/io/analysis_directory.h; the format is documented in
// docs/analysis.md).
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "commands.h"
#include "covgame/analysis/delay_stability.h"
#include "covgame/analysis/pipeline.h"
#include "covgame/io/analysis_directory.h"
#include "covgame/io/atomic_write.h"
#include "covgame/io/run_directory.h"
#include "covgame/io/scenario.h"
#include "interrupt.h"

namespace covgame::cli {
namespace {

struct AnalyzeArguments {
  std::string scenario_path;
  std::string out_dir = "analysis";
  std::string gamma_range = "0.1:10";
  int gamma_points = 400;
  std::string from_state;
  std::optional<double> at;
  std::vector<std::string> set;
  bool quiet = false;
  std::string delay_range;  // empty: no delay scan
  int delay_points = 101;
};

// The delayed stability of the equilibrium over the total delay
// (delay_stability.h): DIR/delay_loci.csv and a summary.
void AnalyzeDelay(const AnalyzeArguments& arguments,
                  const Scenario& scenario,
                  const AnalysisResult& result) {
  // "LO:HI" with 0 <= LO < HI: a delay scan may start at 0.
  const auto [tau_lo, tau_hi] = ParseSignedRange("--delay-range", arguments.delay_range, "0:5");
  if (tau_lo < 0.0) {
    throw UserError("--delay-range " + arguments.delay_range +
                    ": expected LO:HI with 0 <= LO < HI (time units), e.g. 0:5");
  }
  if (arguments.delay_points < 2) throw UserError("--delay-points: need at least 2");
  if (result.newton.status != NewtonStatus::kConverged) {
    std::printf("delay:       no equilibrium, no delay scan\n");
    return;
  }
  const DelayBlocks blocks = GameDelayBlocks(scenario.params, result.newton.state);
  const DelayScan scan = ScanTotalDelay(blocks, tau_lo, tau_hi, arguments.delay_points);
  WriteFilesAtomically(arguments.out_dir, {{kDelayLociFileName, DelayLociCsv(scan)}});
  if (arguments.quiet) return;
  const double tau_now = scenario.simulation.tau_p + scenario.simulation.tau_s;
  const double re_now = RightmostCharacteristicRoots(blocks, tau_now, 0.0).front().lambda.real();
  std::printf("delay:       total delay tau_p + tau_s = %g: %s (max Re lambda = %.6g)\n",
              tau_now,
              re_now < 0.0 ? "stable" : "unstable",
              re_now);
  if (scan.crossings.empty()) {
    std::printf("delay:       no crossing for tau in [%g, %g]\n", tau_lo, tau_hi);
  }
  for (const DelayCrossing& crossing : scan.crossings) {
    std::printf("delay:       %s crossing at tau = %.10g, omega = %.6g\n",
                crossing.destabilising ? "destabilising" : "stabilising",
                crossing.tau,
                crossing.omega);
  }
  std::printf("outputs:     %s/%s\n", arguments.out_dir.c_str(), kDelayLociFileName);
}

void PrintSummary(const Scenario& scenario,
                  const AnalysisResult& result,
                  const std::string& out_dir,
                  double wall_seconds) {
  std::printf("start:       %s\n", result.start_description.c_str());
  const GameParameters& params = scenario.params;
  if (!params.agent_gain_weight.empty() || !params.adversary_gain_weight.empty()) {
    std::printf("gains:       per member; %s\n", kGammaScalesAgentGainsNote);
  }
  if (params.HasSpeedLimit()) std::printf("speed limit: %s\n", kSpeedLimitInactiveNote);
  std::printf("newton:      %s after %d iterations, residual %.3g\n",
              ToString(result.newton.status),
              result.newton.iterations,
              result.newton.residual);
  if (!result.newton.reason.empty()) std::printf("reason:      %s\n", result.newton.reason.c_str());
  if (result.newton.status == NewtonStatus::kConverged) {
    const GameState& x = result.newton.state;
    std::printf("equilibrium: H = %.10g\n", result.evaluation->H);
    for (int i = 0; i < x.M(); ++i)
      std::printf("  p%d = (%.6f, %.6f)\n", i + 1, x.p[i].x(), x.p[i].y());
    for (int j = 0; j < x.N(); ++j)
      std::printf("  s%d = (%.6f, %.6f)\n", j + 1, x.s[j].x(), x.s[j].y());
    const NashClassification& nash = *result.nash;
    std::printf("nash:        %s (H_pp eigenvalues in [%.4g, %.4g], H_ss in [%.4g, %.4g])\n",
                ToString(nash.nash),
                nash.pp_eigenvalues.minCoeff(),
                nash.pp_eigenvalues.maxCoeff(),
                nash.ss_eigenvalues.minCoeff(),
                nash.ss_eigenvalues.maxCoeff());
    std::printf("stability:   %s at gamma = %g (max Re lambda = %.6g)\n",
                result.stable ? "stable" : "unstable",
                result.gamma,
                result.eigenvalues.real().maxCoeff());
    if (result.scan.bifurcations.empty()) {
      std::printf("crossings:   none for gamma in [%g, %g]\n",
                  result.scan.loci.front().gamma,
                  result.scan.loci.back().gamma);
    }
    for (const Bifurcation& b : result.scan.bifurcations) {
      std::printf(
          "crossing:    %s at gamma = %.10f, omega = %.6g (%s: unstable eigenvalues %d below, %d "
          "above)\n",
          b.type.c_str(),
          b.gamma,
          b.omega,
          b.direction.c_str(),
          b.unstable_below,
          b.unstable_above);
    }
    std::printf("outputs:     %s/%s, %s/%s",
                out_dir.c_str(),
                kAnalysisFileName,
                out_dir.c_str(),
                kLociFileName);
  } else {
    std::printf("outputs:     %s/%s (no equilibrium found)", out_dir.c_str(), kAnalysisFileName);
  }
  if (result.simulation.has_value() && !result.simulation->samples.empty()) {
    std::printf(", %s/trajectory.csv, %s/summary.json", out_dir.c_str(), out_dir.c_str());
  }
  std::printf("\n");
  std::printf("wall time:   %.3f s\n", wall_seconds);
  std::fflush(stdout);
}

void RunAnalyze(const AnalyzeArguments& arguments) {
  const Scenario scenario = LoadScenario(arguments.scenario_path, ParseSetArguments(arguments.set));
  if (arguments.out_dir.empty()) throw UserError("--out: empty directory name; give --out DIR");
  CheckOutputDirectory(arguments.out_dir);  // fail now, not after the integration
  AnalysisOptions options;
  std::tie(options.gamma_lo, options.gamma_hi) =
      ParseRange("--gamma-range", arguments.gamma_range, "0.5:5");
  if (arguments.gamma_points < 2) throw UserError("--gamma-points: need at least 2");
  options.gamma_points = arguments.gamma_points;
  if (arguments.at && arguments.from_state.empty()) {
    throw UserError("--at: selects a row of --from-state FILE; give --from-state too");
  }
  std::optional<GameState> start;
  if (!arguments.from_state.empty()) {
    start = LoadStartStateFor(scenario, arguments.from_state, arguments.at);
  }
  const auto t0 = std::chrono::steady_clock::now();
  // The equilibrium is the same with or without delays; it is found by the
  // undelayed dynamics (the delay scan below asks about its stability).
  SimulationOptions presolve = scenario.simulation;
  presolve.tau_p = 0.0;
  presolve.tau_s = 0.0;
  // Ctrl-C reaches the pre-simulation and Newton. An interrupted analysis
  // has no equilibrium to report, so it writes nothing; once Newton is done
  // the guard lets the outputs finish and only the exit status records it.
  InterruptGuard guard;
  options.cancel = InterruptRequested;
  const AnalysisResult result =
      AnalyzeGame(scenario.params, scenario.initial, presolve, start, options);
  const double wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (result.cancelled) {
    std::fprintf(stderr,
                 "covgame analyze: interrupted (%s); nothing written to %s\n",
                 result.newton.reason.empty() ? "during Newton" : result.newton.reason.c_str(),
                 arguments.out_dir.c_str());
    SetExitCode(kInterruptedExit);
    return;
  }

  WriteAnalysisOutputs(arguments.out_dir, scenario, result);
  if (!arguments.quiet) PrintSummary(scenario, result, arguments.out_dir, wall_seconds);
  if (!arguments.delay_range.empty() && !InterruptRequested()) {
    AnalyzeDelay(arguments, scenario, result);
  }
  if (InterruptRequested()) SetExitCode(kInterruptedExit);
}

}  // namespace

void AddAnalyzeCommand(CLI::App& app) {
  auto arguments = std::make_shared<AnalyzeArguments>();
  CLI::App* command = app.add_subcommand(
      "analyze",
      "Find the equilibrium (simulation + Newton), test the local Nash condition and scan the "
      "Jacobian's eigenvalues over gamma = k_p/k_s for Hopf and real crossings; write "
      "DIR/analysis.json and DIR/loci.csv");
  command->add_option("SCENARIO", arguments->scenario_path, "Scenario file (TOML)")->required();
  command->add_option("--out", arguments->out_dir, "Output directory (default: analysis)")
      ->type_name("DIR");
  command
      ->add_option("--gamma-range",
                   arguments->gamma_range,
                   "Gamma interval scanned, log-spaced (default 0.1:10)")
      ->type_name("LO:HI");
  command->add_option(
      "--gamma-points", arguments->gamma_points, "Grid points of the scan (default 400)");
  command
      ->add_option("--from-state",
                   arguments->from_state,
                   "Newton start instead of a simulation: JSON with \"p\" and \"s\" arrays, "
                   "a simulate summary.json, an analysis.json, or a trajectory.csv (its last "
                   "row, or the row at --at)")
      ->type_name("FILE");
  command->add_option("--at", arguments->at, "Time of the trajectory.csv row to start from")
      ->type_name("T");
  command
      ->add_option("--delay-range",
                   arguments->delay_range,
                   "Also scan the rightmost characteristic roots of the delayed game over the "
                   "total delay tau_p + tau_s in LO:HI; write DIR/delay_loci.csv")
      ->type_name("LO:HI");
  command->add_option(
      "--delay-points", arguments->delay_points, "Grid points of the delay scan (default 101)");
  AddSetOption(*command, arguments->set);
  command->add_flag("-q,--quiet", arguments->quiet, "No summary on stdout");
  command->footer(
      "Example:\n"
      "  covgame analyze examples/paper_3v3_gamma3.toml --out out/analysis_3v3 "
      "--gamma-range 0.5:5");
  command->callback([arguments] { RunAnalyze(*arguments); });
}

}  // namespace covgame::cli
