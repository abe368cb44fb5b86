// `covgame reproduce [--out DIR]`: the paper's Section 5 figures and the
// claims table report.md (library: covgame/experiments/reproduce.h).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "covgame/experiments/reproduce.h"
#include "covgame/render/gnuplot.h"

namespace covgame::cli {
namespace {

struct ReproduceArguments {
  std::string out_dir = "reproduce";
  std::string examples_dir = "examples";
  bool no_figures = false;
  bool quiet = false;
  std::string format = "png,svg";
};

void RunReproduce(const ReproduceArguments& arguments) {
  if (arguments.out_dir.empty()) throw UserError("--out: empty directory name; give --out DIR");
  ReproduceOptions options;
  options.out_dir = arguments.out_dir;
  options.examples_dir = arguments.examples_dir;
  options.figures = !arguments.no_figures;
  options.formats = FigureFormats(arguments.format);
  options.progress = !arguments.quiet;
  ReproduceResult result;
  try {
    result = Reproduce(options);
  } catch (const ExternalToolError& error) {
    throw UserError(error.what());
  }
  if (arguments.quiet) return;
  int agree = 0;
  for (const ClaimRow& row : result.rows) agree += row.agrees ? 1 : 0;
  for (const auto& image : result.images) std::cout << image.string() << '\n';
  for (const auto& run_dir : result.run_dirs)
    std::cout << run_dir.string() << "/  (covgame plot | animate | view " << run_dir.string()
              << ")\n";
  std::cout << result.report.string() << '\n';
  std::printf("%d of %zu claims agree (%.1f s); differences and reasons in %s\n",
              agree,
              result.rows.size(),
              result.seconds,
              result.report.string().c_str());
}

}  // namespace

void AddReproduceCommand(CLI::App& app) {
  auto arguments = std::make_shared<ReproduceArguments>();
  CLI::App* command = app.add_subcommand(
      "reproduce",
      "Regenerate the paper's Section 5 figures (trajectories a/b, distance, payoff, eigenvalues, "
      "3-vs-1 Nash a/b) and DIR/report.md, a table of the paper's numeric claims of Sections 4-5 "
      "against covgame's computed values");
  command->add_option("--out", arguments->out_dir, "Output directory (default: reproduce)")
      ->type_name("DIR");
  AddFormatOption(*command, arguments->format);
  command
      ->add_option("--examples",
                   arguments->examples_dir,
                   "Directory with the paper_*.toml scenarios (default: examples)")
      ->type_name("DIR");
  command->add_flag("--no-figures", arguments->no_figures, "Write report.md only (no gnuplot)");
  command->add_flag("-q,--quiet", arguments->quiet, "No progress or summary output");
  command->footer("Example (from the repository root):\n  covgame reproduce --out out/reproduce");
  command->callback([arguments] { RunReproduce(*arguments); });
}

}  // namespace covgame::cli
