// `covgame plot RUN_DIR`: the static figures of a run (paper, Section 5) as
// PNG and SVG with their gnuplot scripts and data (covgame/render/run_figures.h,
// covgame/render/analysis_figures.h).
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.h"
#include "covgame/io/run_directory.h"
#include "covgame/render/analysis_figures.h"
#include "covgame/render/gnuplot.h"
#include "covgame/render/run_figures.h"

namespace covgame::cli {
namespace {

struct PlotArguments {
  std::string run_dir;
  std::string out_dir;
  int max_samples = 2000;
  std::string format = "png,svg";
  std::string re_range;
  std::string im_range;
};

void RunPlot(const PlotArguments& arguments) {
  if (arguments.max_samples < 2) throw UserError("--max-samples: must be at least 2");
  const std::vector<std::string> formats = FigureFormats(arguments.format);
  try {
    const std::filesystem::path run_dir = arguments.run_dir;
    PlotOptions options;
    options.out_dir =
        arguments.out_dir.empty() ? run_dir / "figures" : std::filesystem::path(arguments.out_dir);
    options.max_distance_samples = arguments.max_samples;
    if (!arguments.re_range.empty())
      options.loci_re = ParseSignedRange("--re-range", arguments.re_range, "-2:0.5");
    if (!arguments.im_range.empty())
      options.loci_im = ParseSignedRange("--im-range", arguments.im_range, "-1:1");
    for (const auto& image :
         RenderGnuplotFigures(OutputDirectoryFigures(run_dir, options), options.out_dir, formats))
      std::cout << image.string() << '\n';
  } catch (const RunDirError& error) {
    throw UserError(error.what());
  } catch (const ExternalToolError& error) {
    throw UserError(error.what());
  }
}

}  // namespace

void AddPlotCommand(CLI::App& app) {
  auto arguments = std::make_shared<PlotArguments>();
  CLI::App* command = app.add_subcommand(
      "plot",
      "Draw the figures of a simulate output directory with gnuplot: trajectories, distance "
      "to centroids, payoff H(t), Lyapunov ratio; of an analyze output: eigenvalue loci over "
      "gamma and Hessian-block eigenvalues (PNG + SVG, with .gp scripts and .dat data)");
  command
      ->add_option("RUN_DIR",
                   arguments->run_dir,
                   "Directory written by `covgame simulate --out` or `covgame analyze --out`")
      ->required();
  command->add_option("--out", arguments->out_dir, "Output directory (default RUN_DIR/figures)")
      ->type_name("DIR");
  command
      ->add_option("--max-samples",
                   arguments->max_samples,
                   "Samples at which centroids are evaluated for the distance figure")
      ->capture_default_str();
  command->add_option("--re-range",
                      arguments->re_range,
                      "Re(lambda) range LO:HI of the eigenvalue-loci figure (default: every "
                      "eigenvalue, left edge at 6 times the oscillation scale when one lies far "
                      "left)");
  command->add_option(
      "--im-range", arguments->im_range, "Im(lambda) range LO:HI of the eigenvalue-loci figure");
  AddFormatOption(*command, arguments->format);
  command->footer(
      "Example:\n"
      "  covgame simulate examples/paper_3v3_gamma1.toml --out out/gamma1\n"
      "  covgame plot out/gamma1        # writes out/gamma1/figures/*.png, *.svg, *.gp, *.dat\n"
      "  covgame plot out/gamma1 --format pdf,png   # PDF for a paper, PNG to look at\n"
      "  covgame analyze examples/paper_3v3_gamma3.toml --out out/an3 --gamma-range 0.5:3\n"
      "  covgame plot out/an3           # eigenvalue_loci.png, hessian_blocks.png");
  command->callback([arguments] { RunPlot(*arguments); });
}

}  // namespace covgame::cli
