// `covgame simulate`: integrates the game dynamics from the scenario's initial
// state and writes DIR/trajectory.csv and DIR/summary.json (formats:
// covgame/io/run_directory.h). SIGINT stops the integration through Simulate's cancel
// callback; the outputs are still written, with status "interrupted", and the
// exit status is 130. A second SIGINT kills the process.
#include <unistd.h>

#include <algorithm>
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
#include "covgame/io/history_file.h"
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
  std::string history;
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

// --history FILE [--at T]: the run starts at the file's time T (its t = 0)
// from the history's state there, with the file's past as the initial
// history; summary.json records the file and T.
void UseHistory(const SimulateArguments& arguments, Scenario& scenario) {
  const std::string flag = "--history " + arguments.history;
  const double reach = std::max(scenario.simulation.tau_p, scenario.simulation.tau_s);
  HistoryFile history;
  try {
    history = LoadHistoryFile(arguments.history, arguments.at, reach);
  } catch (const RunDirError& error) {
    throw UserError("--history " + std::string(error.what()));
  }
  if (history.start.M() != scenario.initial.M() || history.start.N() != scenario.initial.N()) {
    throw UserError(flag + ": " + history.file.string() + " has " +
                    std::to_string(history.start.M()) + " agents and " +
                    std::to_string(history.start.N()) + " adversaries; the scenario has " +
                    std::to_string(scenario.initial.M()) + " and " +
                    std::to_string(scenario.initial.N()) + "; give a history of the same game");
  }
  try {
    EvaluateGame(scenario.params, history.start);
  } catch (const std::invalid_argument& error) {
    throw UserError(flag + ": the game is not defined at the history's start state (" +
                    error.what() + "); give a history inside the scenario's domain");
  }
  if (reach == 0.0) {
    std::cerr << "covgame: warning: " << flag
              << ": the scenario has no delays, so only the history's state at its t0 is used\n";
  }
  scenario.initial = history.start;
  scenario.simulation.history = std::move(history.history);
  scenario.simulation.history_file = history.file.string();
  scenario.simulation.history_t0 = history.t0;
}

void RunSimulate(const SimulateArguments& arguments) {
  Scenario scenario = LoadScenario(arguments.scenario_path, ParseSetArguments(arguments.set));
  if (!arguments.history.empty() && !arguments.from_state.empty()) {
    throw UserError(
        "--history and --from-state: give one of them (--history FILE starts from "
        "the history's state at --at T)");
  }
  if (arguments.at && arguments.from_state.empty() && arguments.history.empty()) {
    throw UserError(
        "--at: selects a row of --from-state FILE; give --from-state too (or --history FILE, "
        "whose time it then selects)");
  }
  if (!arguments.from_state.empty()) {
    // The run starts there; summary.json records it as the scenario's
    // initial positions, so the run replays from its own summary.
    scenario.initial = LoadStartStateFor(scenario, arguments.from_state, arguments.at);
  }
  if (!arguments.history.empty()) UseHistory(arguments, scenario);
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
  command
      ->add_option(
          "--history",
          arguments->history,
          "Continue an earlier run: start at its time --at T (default its last) from its state "
          "there, with its past as the initial history of the delays (a run directory, whose "
          "path.csv is used when it has two points or more, else its trajectory.csv; or one of "
          "those files). The file must reach back max(agents.delay, adversaries.delay) from T; the "
          "new run's t = 0 is the file's T. Without delays only the state at T is used")
      ->type_name("FILE");
  command
      ->add_option("--at",
                   arguments->at,
                   "Time of the --from-state trajectory.csv row, or of the --history file, to "
                   "start from")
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
