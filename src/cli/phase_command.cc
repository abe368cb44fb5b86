// `covgame phase SWEEP_DIR [--out DIR] [--x KEY] [--y KEY]`: the phase
// diagram of a finished sweep, coloured by regime (covgame/render/phase_figure.h).
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "covgame/io/run_directory.h"
#include "covgame/render/gnuplot.h"
#include "covgame/render/phase_figure.h"

namespace covgame::cli {
namespace {

struct PhaseArguments {
  std::string sweep_dir;
  std::string out_dir;
  std::string x_key;  // empty: the default of LoadPhaseData
  std::string y_key;
  std::string format = "png,svg";
};

void RunPhase(const PhaseArguments& arguments) {
  const std::vector<std::string> formats = FigureFormats(arguments.format);
  const std::filesystem::path sweep_dir = arguments.sweep_dir;
  const std::filesystem::path out_dir =
      arguments.out_dir.empty() ? sweep_dir / "phase" : std::filesystem::path(arguments.out_dir);
  try {
    const PhaseData data = LoadPhaseData(sweep_dir, arguments.x_key, arguments.y_key);
    for (const std::string& warning : data.warnings)
      std::cerr << "covgame: warning: " << warning << '\n';
    for (const auto& image : WritePhaseDiagram(data, out_dir, formats))
      std::cout << image.string() << '\n';
    for (int r = 0; r < kPhaseRegimeCount; ++r) {
      std::cout << ToString(static_cast<PhaseRegime>(r)) << ": " << data.count[r] << " runs\n";
    }
  } catch (const RunDirError& error) {
    throw UserError(error.what());
  } catch (const ExternalToolError& error) {
    throw UserError(error.what());
  }
}

}  // namespace

void AddPhaseCommand(CLI::App& app) {
  auto arguments = std::make_shared<PhaseArguments>();
  CLI::App* command = app.add_subcommand(
      "phase",
      "Draw the phase diagram of a sweep: each run in the (gamma, sigma) plane (or --x/--y), "
      "coloured by regime: converged and local Nash, converged and not Nash, periodic, other "
      "(PNG + SVG, with phase.gp and phase.dat); a 1-D (task = reduced) sweep in the "
      "(epsilon, gamma) plane with the analytic Hopf curve and epsilon_c");
  command
      ->add_option("SWEEP_DIR", arguments->sweep_dir, "Directory written by `covgame sweep --out`")
      ->required();
  command->add_option("--out", arguments->out_dir, "Output directory (default SWEEP_DIR/phase)")
      ->type_name("DIR");
  AddFormatOption(*command, arguments->format);
  command
      ->add_option("--x",
                   arguments->x_key,
                   "Horizontal axis: a column of results.csv, or gamma (agents.gain / "
                   "adversaries.gain); default gamma, or epsilon for a task = \"reduced\" sweep")
      ->type_name("KEY");
  command
      ->add_option("--y",
                   arguments->y_key,
                   "Vertical axis (same choices as --x); default adversaries.sigma, or gamma for "
                   "a reduced sweep")
      ->type_name("KEY");
  command->footer(
      "Example:\n"
      "  covgame sweep examples/phase_3v3.toml --out out/phase_3v3\n"
      "  covgame phase out/phase_3v3     # writes out/phase_3v3/phase/phase.png, .svg, .gp, .dat\n"
      "  covgame sweep examples/sweep_reduced_gamma_eps.toml --out out/reduced\n"
      "  covgame phase out/reduced       # (epsilon, gamma) with gamma_H(epsilon) and epsilon_c");
  command->callback([arguments] { RunPhase(*arguments); });
}

}  // namespace covgame::cli
