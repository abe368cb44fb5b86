// Figures of an equilibrium analysis (paper, Section 5, Fig. "Eigenvalues"
// and the Hessian-block test of Section 5.2): the eigenvalue loci of the
// Jacobian J(gamma) in the complex plane, coloured by gamma, with the
// imaginary-axis crossings marked, and the eigenvalues of the Hessian blocks
// H_pp and H_ss that decide the local Nash test (eq. "Nash condition").
//
// Input is either a directory written by `covgame analyze --out DIR`
// (LoadAnalysisDir, covgame/io/analysis_directory.h) or the in-memory result
// of AnalyzeGame (covgame/analysis/pipeline.h). Rendering goes through
// GnuplotFigure / RenderGnuplotFigures (covgame/render/gnuplot.h), so every
// figure keeps its .gp script and .dat data next to its PNG and SVG.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "covgame/analysis/stability.h"
#include "covgame/io/analysis_directory.h"
#include "covgame/render/gnuplot.h"
#include "covgame/render/run_figures.h"

namespace covgame {

// Eigenvalue loci (paper, Fig. "Eigenvalues"): every eigenvalue of J(gamma)
// at every gamma of `loci`, as a point (Re lambda, Im lambda) coloured by
// gamma on a log colour scale; the imaginary axis dashed; each Hopf crossing
// of `bifurcations` as a ring at (real_part, +-omega) labelled with its gamma,
// a real crossing as a square at the origin. Units of lambda: 1/time.
// Throws std::invalid_argument when `loci` is empty.
//
// The frame: `frame.re` / `frame.im` when given (LO < HI, finite). Otherwise
// Im spans every eigenvalue, and Re spans them too unless some lie far left
// of where the dynamics turn: with S the largest of max |Im lambda|, max
// Re lambda, |min Re lambda of the rightmost eigenvalue at each gamma| and
// the crossings' omega, Re starts at max(0, max Re) - kLociFrameWidth S, and a
// label counts the points left of the frame (far real eigenvalues, down to
// -9.2 at gamma = 10 in the paper's case, would otherwise squeeze the
// crossings into a small part of the figure).
struct LociFrame {
  std::optional<std::pair<double, double>> re;
  std::optional<std::pair<double, double>> im;
};
inline constexpr double kLociFrameWidth = 6.0;
GnuplotFigure EigenvalueLociFigure(const std::string& name,
                                   const std::vector<EigenvalueLociPoint>& loci,
                                   const std::vector<Bifurcation>& bifurcations,
                                   const LociFrame& frame = {});

// One set of Hessian-block eigenvalues to draw.
struct HessianBlockSeries {
  std::string label;  // e.g. "σ = 20: not Nash" (gnuplot enhanced text)
  Eigen::VectorXd pp_eigenvalues;
  Eigen::VectorXd ss_eigenvalues;
};

// Eigenvalues of H_pp (filled triangles) and H_ss (filled circles) against
// their index, one point type per series, with the zero line: the local Nash
// test asks every H_pp eigenvalue to lie above it and every H_ss eigenvalue
// below it. Throws std::invalid_argument when `series` is empty.
GnuplotFigure HessianBlocksFigure(const std::string& name,
                                  const std::vector<HessianBlockSeries>& series);

// The figures of an analyze output: "eigenvalue_loci" and "hessian_blocks".
std::vector<GnuplotFigure> AnalysisFigures(const AnalysisData& analysis,
                                           const LociFrame& frame = {});

// The figures of an output directory of `covgame simulate` or `covgame
// analyze` (`covgame plot`): RunFigures(LoadRunDir(dir), options) when DIR
// holds trajectory.csv or is no analysis directory, then
// AnalysisFigures(LoadAnalysisDir(dir), options.loci) when it is one (IsAnalysisDir; an
// analyze output holds both). Throws RunDirError.
std::vector<GnuplotFigure> OutputDirectoryFigures(const std::filesystem::path& dir,
                                                  const PlotOptions& options);

}  // namespace covgame
