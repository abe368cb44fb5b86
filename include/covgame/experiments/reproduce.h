// One-command reproduction of the paper's Section 5 figures and a table of
// every numeric claim of Sections 3, 4 and 5 (`covgame reproduce`).
//
// Pipeline: the example scenarios (examples/paper_*.toml) -> Simulate ->
// SolveEquilibrium / ClassifyNash / ScanGamma (equilibrium.h) and the
// closed-form reduced game (reduced_game.h) -> claim rows -> report.md and
// gnuplot figures (run_figures.h, analysis_figures.h).
//
// The only literals compared against are the paper's own claims; every
// covgame value in a row is computed by this run. Each row states its
// agreement criterion; a row that differs carries the reason that was found.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace covgame {

struct ReproduceOptions {
  std::filesystem::path out_dir = "reproduce";
  // Directory holding paper_3v3_gamma1.toml, paper_3v3_gamma3.toml,
  // paper_3v1_sigma20.toml and paper_3v1_sigma60.toml.
  std::filesystem::path examples_dir = "examples";
  bool figures = true;    // false: report.md only (no gnuplot)
  bool progress = false;  // one line per stage on stderr
  // Image formats of the figures (RenderGnuplotFigures: png, svg, pdf).
  std::vector<std::string> formats = {"png", "svg"};
};

// One row of the report.
struct ClaimRow {
  std::string id;         // stable key, e.g. "epsilon_c", "3v1_sigma60_nash"
  std::string section;    // "4.1", "5.1", ...
  std::string claim;      // what the paper says
  std::string paper;      // the paper's value, as printed
  std::string covgame;    // covgame's value (computed)
  std::string criterion;  // when the two agree, and why that threshold
  bool agrees = false;
  std::string note;  // for a difference: the reason found; otherwise detail
};

struct ReproduceResult {
  std::vector<ClaimRow> rows;
  std::vector<std::filesystem::path> images;  // PNG and SVG written
  std::filesystem::path report;               // out_dir/report.md
  // out_dir/runs/NAME for NAME = paper_3v3_gamma1, paper_3v3_gamma3,
  // paper_3v1_sigma20, paper_3v1_sigma60: the simulations behind the
  // figures, as run directories (trajectory.csv, summary.json).
  std::vector<std::filesystem::path> run_dirs;
  double seconds = 0.0;  // wall time
};

// Checks that every example scenario loads, then runs the whole reproduction
// and writes out_dir/report.md, the run directories out_dir/runs/NAME (and the figures
// trajectories_a, trajectories_b, distance, payoff, eigenvalues, nash_3v1_a,
// nash_3v1_b, hessian_3v1 as PNG + SVG + .gp + .dat when options.figures).
// Throws ScenarioError for a missing or invalid example file, OutputError
// (covgame/io/atomic_write.h) / ExternalToolError (covgame/render/gnuplot.h)
// for output and gnuplot failures.
ReproduceResult Reproduce(const ReproduceOptions& options);

// The Markdown report: a header, the table, one note per row.
std::string ReportMarkdown(const std::vector<ClaimRow>& rows, double seconds);

}  // namespace covgame
