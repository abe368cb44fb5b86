// `covgame simulate`: integrates the game dynamics from the scenario's initial
// state and writes DIR/trajectory.csv and DIR/summary.json (formats:
// covgame/io/run_directory.h). SIGINT stops the integration through Simulate's cancel
// callback; the outputs are still written, with status "interrupted", and the
// exit status is 130. A second SIGINT kills the process.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/game/game.h"
#include "covgame/io/analysis_directory.h"
#include "covgame/io/atomic_write.h"
#include "covgame/io/run_directory.h"
#include "covgame/io/scenario.h"
#include "interrupt.h"

namespace covgame::cli {
namespace {

// Exit status 3 when the integration failed (outputs written, reason in
// summary.json); 130 after an interrupt (interrupt.h).
constexpr int kSimulationFailedExit = 3;

struct SimulateArguments {
  std::string scenario_path;
  std::string out_dir;
  std::vector<std::string> set;
  std::string from_state;
  std::optional<double> at;
  bool quiet = false;
  bool no_detect_cycles = false;
};

void PrintSummary(const SimulateArguments& arguments,
                  const SimulationResult& result,
                  const GameEvaluation* final_evaluation,
                  double wall_seconds) {
  std::printf("status:      %s\n", ToString(result.status));
  if (!result.reason.empty()) std::printf("reason:      %s\n", result.reason.c_str());
  std::printf("t_final:     %.10g\n", result.t_final);
  if (result.cycle) {
    std::printf("period:      %.10g (H in [%.10g, %.10g])\n",
                result.cycle->period,
                result.cycle->H_min,
                result.cycle->H_max);
  }
  if (final_evaluation != nullptr) {
    std::printf("final H:     %.10g\n", final_evaluation->H);
  } else {
    std::printf("final H:     (not defined at the final state)\n");
  }
  std::printf("steps:       %ld accepted, %ld field evaluations\n",
              result.steps_accepted,
              result.field_evaluations);
  std::printf("wall time:   %.3f s\n", wall_seconds);
  std::printf("outputs:     %s/trajectory.csv, %s/path.csv, %s/summary.json\n",
              arguments.out_dir.c_str(),
              arguments.out_dir.c_str(),
              arguments.out_dir.c_str());
  std::fflush(stdout);
}

void RunSimulate(const SimulateArguments& arguments) {
  Scenario scenario = LoadScenario(arguments.scenario_path, ParseSetArguments(arguments.set));
  if (arguments.at && arguments.from_state.empty()) {
    throw UserError("--at: selects a row of --from-state FILE; give --from-state too");
  }
  if (!arguments.from_state.empty()) {
    // The run starts there; summary.json records it as the scenario's
    // initial positions, so the run replays from its own summary.
    scenario.initial = LoadStartStateFor(scenario, arguments.from_state, arguments.at);
  }
  if (arguments.out_dir.empty()) throw UserError("--out: empty directory name; give --out DIR");
  CheckOutputDirectory(arguments.out_dir);  // fail now, not after the integration

  SimulationOptions options = scenario.simulation;
  options.progress = !arguments.quiet && isatty(STDERR_FILENO) == 1;
  options.detect_cycles = !arguments.no_detect_cycles;

  const auto start = std::chrono::steady_clock::now();
  // The guard covers the writing of the outputs too: a Ctrl-C then only
  // sets the exit status, and the outputs are complete.
  InterruptGuard guard;
  const SimulationResult result =
      Simulate(scenario.params, scenario.initial, options, InterruptRequested);
  const double wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  // The final state may have no evaluation (e.g. the integration failed
  // because an agent left the domain); then summary.json has "final": null.
  const std::optional<GameEvaluation> final_evaluation = FinalEvaluation(scenario.params, result);
  const GameEvaluation* final_pointer = final_evaluation ? &*final_evaluation : nullptr;

  WriteSimulationOutputs(arguments.out_dir, scenario, result, final_pointer);
  if (!arguments.quiet) PrintSummary(arguments, result, final_pointer, wall_seconds);

  if (result.status == SimulationStatus::kInterrupted || InterruptRequested()) {
    SetExitCode(kInterruptedExit);
  }
  if (result.status == SimulationStatus::kFailed) SetExitCode(kSimulationFailedExit);
}

}  // namespace

void AddSimulateCommand(CLI::App& app) {
  auto arguments = std::make_shared<SimulateArguments>();
  CLI::App* command = app.add_subcommand(
      "simulate",
      "Integrate the gradient descent-ascent dynamics; write DIR/trajectory.csv and "
      "DIR/summary.json. Exit status: 0 converged, periodic or t_end, 3 failed, 130 interrupted");
  command->add_option("SCENARIO", arguments->scenario_path, "Scenario file (TOML)")->required();
  command->add_option("--out", arguments->out_dir, "Output directory (created if missing)")
      ->required()
      ->type_name("DIR");
  AddSetOption(*command, arguments->set);
  command
      ->add_option("--from-state",
                   arguments->from_state,
                   "Start from this state instead of the scenario's positions: a summary.json "
                   "(its final state), a trajectory.csv (its last row, or the row at --at), "
                   "an analysis.json or a JSON {\"p\": [[x, y], ...], \"s\": [...]}")
      ->type_name("FILE");
  command->add_option("--at", arguments->at, "Time of the trajectory.csv row to start from")
      ->type_name("T");
  command->add_flag("-q,--quiet", arguments->quiet, "No progress indicator and no summary");
  command->add_flag("--no-detect-cycles",
                    arguments->no_detect_cycles,
                    "Do not stop with status periodic when the run settles on a limit cycle "
                    "(Poincare-section detection, on by default)");
  command->footer(
      "Example:\n"
      "  covgame simulate examples/paper_3v3_gamma3.toml --out out/paper_3v3_gamma3 \\\n"
      "      --set simulation.t_end=50");
  command->callback([arguments] { RunSimulate(*arguments); });
}

}  // namespace covgame::cli
