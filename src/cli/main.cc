// covgame: command-line front end. Wires the subcommands (commands.h) and
// turns every error into one line on stderr with a documented exit code:
//   0 success, 1 internal error, 2 user error (scenario, flags, output path),
//   3 simulation failed (outputs written), 130 interrupted by SIGINT.
#include <CLI/CLI.hpp>
#include <cmath>
#include <exception>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "commands.h"
#include "covgame/game/game.h"
#include "covgame/io/analysis_directory.h"
#include "covgame/io/atomic_write.h"
#include "covgame/io/run_directory.h"
#include "covgame/io/scenario.h"
#include "covgame/render/gnuplot.h"

namespace covgame::cli {
namespace {

int exit_code = 0;

// Exit status for a user error (README, "Exit codes").
constexpr int kUserErrorExit = 2;
constexpr int kInternalErrorExit = 1;

int ReportError(const std::string& what, int code) {
  std::string line = what;
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  std::cerr << "covgame: error: " << line << std::endl;
  return code;
}

}  // namespace

void SetExitCode(int code) { exit_code = code; }

ScenarioOverrides ParseSetArguments(const std::vector<std::string>& arguments) {
  ScenarioOverrides overrides;
  for (const std::string& argument : arguments) {
    const std::size_t eq = argument.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw ScenarioError("--set " + argument +
                          ": expected KEY=VALUE; write e.g. --set adversaries.sigma=60");
    }
    overrides.emplace_back(argument.substr(0, eq), argument.substr(eq + 1));
  }
  return overrides;
}

GameState LoadStartStateFor(const Scenario& scenario,
                            const std::string& path,
                            const std::optional<double>& at) {
  const std::string flag = "--from-state " + path;
  GameState start;
  try {
    start = LoadStartState(path, scenario.params, at);
  } catch (const RunDirError& error) {
    throw UserError("--from-state " + std::string(error.what()));
  }
  if (start.M() != scenario.initial.M() || start.N() != scenario.initial.N()) {
    throw UserError(flag + ": has " + std::to_string(start.M()) + " agents and " +
                    std::to_string(start.N()) + " adversaries; the scenario has " +
                    std::to_string(scenario.initial.M()) + " and " +
                    std::to_string(scenario.initial.N()) + "; give a state of the same game");
  }
  try {
    EvaluateGame(scenario.params, start);
  } catch (const std::invalid_argument& error) {
    throw UserError(flag + ": the game is not defined at this state (" + error.what() +
                    "); give a state inside the scenario's domain");
  }
  return start;
}

void AddFormatOption(CLI::App& command, std::string& formats) {
  command
      .add_option("--format",
                  formats,
                  "Image formats, a comma list of png, svg, pdf (pdf: vector, 3.5in x 2.6in)")
      ->type_name("LIST")
      ->capture_default_str();
}

std::vector<std::string> FigureFormats(const std::string& formats) {
  try {
    return ParseFigureFormats(formats);
  } catch (const std::invalid_argument& error) {
    throw UserError(std::string("--format: ") + error.what());
  }
}

void AddSetOption(CLI::App& command, std::vector<std::string>& arguments) {
  command
      .add_option("--set",
                  arguments,
                  "Override a scenario key, e.g. --set adversaries.sigma=60 "
                  "(repeatable; keys: agents.gain, adversaries.gain, adversaries.sigma, "
                  "adversaries.covariance (a matrix [[a, b], [b, c]] or a list of them), "
                  "agents.delay, adversaries.delay, importance.uniform, "
                  "agents.max_speed, adversaries.max_speed, agents.positions, "
                  "adversaries.positions (a list [[x, y], ...]), agents.count, agents.seed, "
                  "adversaries.count, adversaries.seed, "
                  "simulation.t_end, simulation.output_dt, simulation.rtol, simulation.atol, "
                  "simulation.converge_tol)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
}

namespace {

// LO:HI with both finite, LO < HI and, when `positive`, LO > 0.
std::pair<double, double> ParseInterval(const std::string& flag,
                                        const std::string& text,
                                        const std::string& example,
                                        bool positive) {
  const std::string hint = flag + " " + text + ": expected LO:HI with " +
                           (positive ? "0 < LO < HI" : "LO < HI, both finite") + ", e.g. " +
                           example;
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos) throw UserError(hint);
  try {
    std::size_t used_lo = 0, used_hi = 0;
    const std::string lo_text = text.substr(0, colon);
    const std::string hi_text = text.substr(colon + 1);
    const double lo = std::stod(lo_text, &used_lo);
    const double hi = std::stod(hi_text, &used_hi);
    if (used_lo != lo_text.size() || used_hi != hi_text.size() || !std::isfinite(lo) ||
        !(hi > lo) || !std::isfinite(hi) || (positive && !(lo > 0.0))) {
      throw UserError(hint);
    }
    return {lo, hi};
  } catch (const std::logic_error&) {  // std::stod: invalid_argument, out_of_range
    throw UserError(hint);
  }
}

}  // namespace

std::pair<double, double> ParseRange(const std::string& flag,
                                     const std::string& text,
                                     const std::string& example) {
  return ParseInterval(flag, text, example, true);
}

std::pair<double, double> ParseSignedRange(const std::string& flag,
                                           const std::string& text,
                                           const std::string& example) {
  return ParseInterval(flag, text, example, false);
}

int Main(int argc, char** argv) {
  CLI::App app{"covgame: adversarial area-coverage game toolkit", "covgame"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("covgame ") + COVGAME_VERSION);
  app.footer("Run `covgame <command> --help` for the options and an example of each command.");
  AddEvalCommand(app);
  AddSimulateCommand(app);
  AddPlotCommand(app);
  AddAnimateCommand(app);
  AddViewCommand(app);
  AddAnalyzeCommand(app);
  AddReducedCommand(app);
  AddDelayChartCommand(app);
  AddSweepCommand(app);
  AddReproduceCommand(app);
  AddPhaseCommand(app);
  AddBifurcateCommand(app);
  try {
    // CLI11 reports an unknown command as "A subcommand is required"; name it.
    if (argc >= 2 && argv[1][0] != '-') {
      std::string names;
      bool known = false;
      for (CLI::App* command : app.get_subcommands({})) {
        names += (names.empty() ? "" : ", ") + command->get_name();
        known = known || command->check_name(argv[1]);
      }
      if (!known) {
        throw UserError(std::string("unknown command '") + argv[1] + "'; the commands are " +
                        names + " (run covgame --help)");
      }
    }
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    if (error.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) {
      return app.exit(error);  // --help
    }
    return ReportError(error.what() + std::string(" (run with --help for usage)"), kUserErrorExit);
  } catch (const ScenarioError& error) {
    return ReportError(error.what(), kUserErrorExit);
  } catch (const OutputError& error) {
    return ReportError(error.what(), kUserErrorExit);
  } catch (const UserError& error) {
    return ReportError(error.what(), kUserErrorExit);
  } catch (const std::exception& error) {
    return ReportError(std::string("internal error: ") + error.what(), kInternalErrorExit);
  } catch (...) {
    return ReportError("internal error: unknown exception", kInternalErrorExit);
  }
  return exit_code;
}

}  // namespace covgame::cli

int main(int argc, char** argv) { return covgame::cli::Main(argc, argv); }
