// Subcommands of the `covgame` executable. Each subcommand lives in its own
// file src/cli/<name>_command.cc and defines one Add<Name>Command function
// that registers the subcommand, its options and its callback on the
// top-level app. main.cc calls every Add function; to add a subcommand,
// declare its Add function here and call it from main.cc.
//
// Error handling is central (main.cc): a callback throws
//   - covgame::ScenarioError, covgame::OutputError or cli::UserError for a
//     mistake in what the user typed  -> "covgame: error: <what>", exit 2;
//   - anything else                   -> "covgame: error: <what>", exit 1.
// A callback that finishes normally but wants a non-zero exit status (e.g.
// 130 after SIGINT) sets it with SetExitCode.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "covgame/io/scenario.h"

namespace covgame::cli {

// A mistake in a command-line argument; printed as one line, exit code 2.
class UserError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Exit status reported by main after a successful callback (default 0).
void SetExitCode(int code);

// Splits each "--set KEY=VALUE" argument at its first '='. Throws
// ScenarioError naming "--set ARG" when there is no '=' or KEY is empty.
ScenarioOverrides ParseSetArguments(const std::vector<std::string>& arguments);

// Adds the repeatable "--set KEY=VALUE" option to `command`.
void AddSetOption(CLI::App& command, std::vector<std::string>& arguments);

// The start state of `--from-state FILE [--at T]` (LoadStartState,
// analysis_directory.h) for `scenario`: throws UserError naming
// "--from-state FILE" when the file cannot be read, when it lists an
// adversary covariance other than the scenario's, when its team sizes
// differ from the scenario's, or when the game is not defined there (an
// agent outside the domain, coincident agents).
GameState LoadStartStateFor(const Scenario& scenario,
                            const std::string& path,
                            const std::optional<double>& at);

// Adds "--format LIST" to a command that writes figures: a comma list of
// png, svg, pdf (default "png,svg"), stored in `formats`.
void AddFormatOption(CLI::App& command, std::string& formats);

// The image formats of "--format LIST" (ParseFigureFormats, gnuplot.h).
// Throws UserError "--format: ..." naming the format that is not one.
std::vector<std::string> FigureFormats(const std::string& formats);

// The interval "LO:HI" given to option `flag`, with 0 < LO < HI < inf.
// Throws UserError "FLAG TEXT: expected LO:HI with 0 < LO < HI, e.g.
// EXAMPLE" otherwise.
std::pair<double, double> ParseRange(const std::string& flag,
                                     const std::string& text,
                                     const std::string& example);

// The interval "LO:HI" given to option `flag`, with LO < HI, both finite
// (negative values allowed). Same errors.
std::pair<double, double> ParseSignedRange(const std::string& flag,
                                           const std::string& text,
                                           const std::string& example);

// `covgame eval SCENARIO [--set K=V ...]` (eval_command.cc).
void AddEvalCommand(CLI::App& app);

// `covgame simulate SCENARIO --out DIR [--set K=V ...] [--quiet]`
// (simulate_command.cc).
void AddSimulateCommand(CLI::App& app);

// `covgame plot RUN_DIR`, `covgame animate RUN_DIR`, `covgame view RUN_DIR`
// (plot_command.cc, animate_command.cc, view_command.cc).
void AddPlotCommand(CLI::App& app);
void AddAnimateCommand(CLI::App& app);
void AddViewCommand(CLI::App& app);

// `covgame sweep SWEEP.toml --out DIR [--resume] [--threads N]` (sweep_command.cc).
void AddSweepCommand(CLI::App& app);

// `covgame phase SWEEP_DIR [--out DIR] [--x KEY] [--y KEY]` (phase_command.cc).
void AddPhaseCommand(CLI::App& app);

// `covgame analyze SCENARIO [--out DIR] [--gamma-range LO:HI] [--from-state FILE]`
// (analyze_command.cc).
void AddAnalyzeCommand(CLI::App& app);

// `covgame reduced --interval A B --sigma S [--gamma G]` (reduced_command.cc).
void AddReducedCommand(CLI::App& app);

// `covgame delay-chart SCENARIO --gamma LO:HI --tau LO:HI` (delay_chart_command.cc).
void AddDelayChartCommand(CLI::App& app);

// `covgame reproduce [--out DIR] [--examples DIR]` (reproduce_command.cc).
void AddReproduceCommand(CLI::App& app);

// `covgame bifurcate SCENARIO|--reduced ... --gamma LO:HI [--out DIR]` (bifurcate_command.cc).
void AddBifurcateCommand(CLI::App& app);

}  // namespace covgame::cli
