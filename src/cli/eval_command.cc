// `covgame eval`: the game quantities at the scenario's initial state, as JSON
// on stdout (format: covgame/io/run_directory.h, EvalJson).
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "covgame/game/game.h"
#include "covgame/io/run_directory.h"
#include "covgame/io/scenario.h"

namespace covgame::cli {
namespace {

struct EvalArguments {
  std::string scenario_path;
  std::vector<std::string> set;
};

void RunEval(const EvalArguments& arguments) {
  const Scenario scenario = LoadScenario(arguments.scenario_path, ParseSetArguments(arguments.set));
  const GameEvaluation evaluation = EvaluateGame(scenario.params, scenario.initial);
  std::cout << EvalJson(scenario.params, scenario.initial, evaluation) << std::endl;
}

}  // namespace

void AddEvalCommand(CLI::App& app) {
  auto arguments = std::make_shared<EvalArguments>();
  CLI::App* command =
      app.add_subcommand("eval",
                         "Evaluate H, masses, centroids, velocities and the Lyapunov ratio at the "
                         "initial state; prints JSON (lyapunov_ratio null means +inf)");
  command->add_option("SCENARIO", arguments->scenario_path, "Scenario file (TOML)")->required();
  AddSetOption(*command, arguments->set);
  command->footer(
      "Example:\n"
      "  covgame eval examples/paper_3v3_gamma3.toml --set adversaries.sigma=60");
  command->callback([arguments] { RunEval(*arguments); });
}

}  // namespace covgame::cli
