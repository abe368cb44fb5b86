// `covgame delay-chart SCENARIO --gamma LO:HI --tau LO:HI [--out DIR]`: the
// critical total delay of the delayed game's equilibrium as a function of
// gamma (covgame/analysis/delay_chart.h); DIR/delay_chart.csv and the figure
// DIR/delay_chart.png/.svg.
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "covgame/analysis/delay_chart.h"
#include "covgame/analysis/pipeline.h"
#include "covgame/io/analysis_directory.h"
#include "covgame/io/atomic_write.h"
#include "covgame/io/scenario.h"
#include "covgame/render/gnuplot.h"

namespace covgame::cli {
namespace {

struct DelayChartArguments {
  std::string scenario_path;
  std::string out_dir = "delay_chart";
  std::string format = "png,svg";
  std::string gamma_range;
  std::string tau_range;
  int gamma_points = 16;
  int tau_points = 21;
  int trace_refine = 8;
  std::vector<std::string> set;
};

// "LO:HI" with 0 <= LO < HI (ParseRange wants LO > 0).
std::pair<double, double> ParseDelayRange(const std::string& flag, const std::string& text) {
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos || text.substr(0, colon) != "0") {
    return ParseRange(flag, text, "0:2");
  }
  return {0.0, ParseRange(flag, "1e-300" + text.substr(colon), "0:2").second};
}

void RunDelayChart(const DelayChartArguments& arguments) {
  const std::vector<std::string> formats = FigureFormats(arguments.format);
  const Scenario scenario = LoadScenario(arguments.scenario_path, ParseSetArguments(arguments.set));
  if (arguments.out_dir.empty()) throw UserError("--out: empty directory name; give --out DIR");
  const auto [gamma_lo, gamma_hi] = ParseRange("--gamma", arguments.gamma_range, "1:5");
  const auto [tau_lo, tau_hi] = ParseDelayRange("--tau", arguments.tau_range);
  if (arguments.gamma_points < 2 || arguments.gamma_points > 10000) {
    throw UserError("--gamma-points: give a count in [2, 10000]");
  }
  if (arguments.tau_points < 2 || arguments.tau_points > 10000) {
    throw UserError("--tau-points: give a count in [2, 10000]");
  }
  if (arguments.trace_refine < 1 || arguments.trace_refine > 1000) {
    throw UserError("--trace-refine: give a factor in [1, 1000]");
  }
  CheckOutputDirectory(arguments.out_dir);

  // The equilibrium (the same for every gamma and delay), found as
  // `covgame analyze` does, without delays.
  SimulationOptions presolve = scenario.simulation;
  presolve.tau_p = 0.0;
  presolve.tau_s = 0.0;
  AnalysisOptions options;
  options.gamma_lo = gamma_lo;
  options.gamma_hi = gamma_hi;
  options.gamma_points = 2;
  const AnalysisResult analysis =
      AnalyzeGame(scenario.params, scenario.initial, presolve, std::nullopt, options);
  if (analysis.newton.status != NewtonStatus::kConverged) {
    throw UserError(arguments.scenario_path + ": no equilibrium found (" +
                    analysis.start_description + "); give a scenario that converges");
  }
  // The scan's grid, and the continuation's: the scan's refined
  // --trace-refine times (so it contains every scan gamma, the seeds).
  const double lo = gamma_lo, hi = gamma_hi;  // a lambda cannot capture a structured binding
  const auto grid = [lo, hi](int points) {
    std::vector<double> gammas;
    for (int k = 0; k < points; ++k) {
      gammas.push_back(k == points - 1 ? hi : lo + (hi - lo) * k / (points - 1));
    }
    return gammas;
  };
  const std::vector<double> coarse = grid(arguments.gamma_points);
  std::vector<double> fine = grid((arguments.gamma_points - 1) * arguments.trace_refine + 1);
  for (std::size_t k = 0; k < coarse.size(); ++k) fine[k * arguments.trace_refine] = coarse[k];
  std::vector<DelayChartColumn> chart;
  const DelayBoundary boundary = GameDelayBoundary(scenario.params,
                                                   analysis.newton.state,
                                                   coarse,
                                                   fine,
                                                   tau_lo,
                                                   tau_hi,
                                                   arguments.tau_points,
                                                   chart);

  std::ostringstream dat;
  dat << "# scan: gamma critical_tau omega\n";
  for (const DelayChartColumn& column : chart) {
    if (column.critical) {
      dat << column.gamma << ' ' << column.critical->tau << ' ' << column.critical->omega << '\n';
    }
    std::printf("gamma = %-10.6g critical total delay = %s\n",
                column.gamma,
                column.critical                 ? std::to_string(column.critical->tau).c_str()
                : column.re_without_delay < 0.0 ? "> range"
                                                : "0 (unstable without delay)");
  }
  dat << "\n\n# continuation: gamma critical_tau omega branch\n";
  for (std::size_t k = 0; k < boundary.boundary.size(); ++k) {
    const DelayBranchPoint& point = boundary.boundary[k];
    dat << point.gamma << ' ' << point.tau << ' ' << point.omega << ' '
        << boundary.boundary_branch[k] << '\n';
    if (k > 0 && boundary.boundary_branch[k] != boundary.boundary_branch[k - 1]) {
      const DelayBranchPoint& before = boundary.boundary[k - 1];
      std::printf(
          "corner:      a different pair becomes critical between gamma = %.6g (omega = "
          "%.4g) and %.6g (omega = %.4g)\n",
          before.gamma,
          before.omega,
          point.gamma,
          point.omega);
    }
  }
  WriteFilesAtomically(arguments.out_dir,
                       {{kDelayChartFileName, DelayChartCsv(chart)},
                        {kDelayBoundaryFileName, DelayBoundaryCsv(boundary)}});
  std::printf("boundary:    %zu points on %zu branches (continuation over %zu gammas)\n",
              boundary.boundary.size(),
              boundary.branches.size(),
              fine.size());
  std::printf("outputs:     %s/delay_chart.csv, %s/delay_boundary.csv\n",
              arguments.out_dir.c_str(),
              arguments.out_dir.c_str());

  GnuplotFigure figure;
  figure.name = "delay_chart";
  figure.data_files = {{"delay_chart.dat", dat.str()}};
  std::ostringstream settings;
  settings << "set xlabel '{/:Italic γ} = k_p / k_s'\n"
           << "set ylabel 'total delay {/:Italic τ}_p + {/:Italic τ}_s'\n"
           << "set xrange [" << gamma_lo << ":" << gamma_hi << "]\n"
           << "set yrange [" << tau_lo << ":" << tau_hi << "]\n"
           << "set key top left\n";
  figure.script = GnuplotFigureScript(
      "delay_chart",
      "critical total delay of the equilibrium versus gamma: stable below the curve",
      settings.str(),
      "plot 'delay_chart.dat' index 1 using 1:2 with lines lw 2 lc rgb '#2c7bb6' "
      "title 'Hopf boundary, continued (stable below)', \\\n"
      "     'delay_chart.dat' index 0 using 1:2 with points pt 7 ps 0.8 lc rgb '#d7191c' "
      "title 'scanned crossings'");
  try {
    for (const auto& image : RenderGnuplotFigures({figure}, arguments.out_dir, formats)) {
      std::printf("figure:      %s\n", image.string().c_str());
    }
  } catch (const ExternalToolError& error) {
    throw UserError(std::string(error.what()) + " (delay_chart.csv was written)");
  }
}

}  // namespace

void AddDelayChartCommand(CLI::App& app) {
  auto arguments = std::make_shared<DelayChartArguments>();
  CLI::App* command = app.add_subcommand(
      "delay-chart",
      "Critical total delay tau_p + tau_s of the equilibrium as gamma = k_p/k_s varies (rightmost "
      "characteristic roots of the delayed game); write DIR/delay_chart.csv and a figure");
  command->add_option("SCENARIO", arguments->scenario_path, "Scenario file (TOML)")->required();
  command->add_option("--gamma", arguments->gamma_range, "Gamma interval")
      ->required()
      ->type_name("LO:HI");
  command->add_option("--tau", arguments->tau_range, "Total delay interval scanned")
      ->required()
      ->type_name("LO:HI");
  command->add_option("--gamma-points", arguments->gamma_points, "Gamma grid (default 16)");
  command->add_option("--tau-points", arguments->tau_points, "Delay grid (default 21)");
  command->add_option("--trace-refine",
                      arguments->trace_refine,
                      "Continue the crossings over the gamma grid refined this many times "
                      "(default 8); write DIR/delay_boundary.csv");
  command->add_option("--out", arguments->out_dir, "Output directory (default: delay_chart)")
      ->type_name("DIR");
  AddFormatOption(*command, arguments->format);
  AddSetOption(*command, arguments->set);
  command->footer(
      "Example:\n"
      "  covgame delay-chart examples/paper_3v3_gamma3.toml --gamma 1.2:5 --tau 0:2 --out "
      "out/delay_chart_3v3");
  command->callback([arguments] { RunDelayChart(*arguments); });
}

}  // namespace covgame::cli
