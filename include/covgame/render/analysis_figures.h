// Figures of an equilibrium analysis (paper, Section 5, Fig. "Eigenvalues"
// and the Hessian-block test of Section 5.2): the eigenvalue loci of the
// Jacobian J(gamma) in the complex plane, coloured by gamma, with the
// imaginary-axis crossings marked, and the eigenvalues of the Hessian blocks
// H_pp and H_ss that decide the local Nash test (eq. "Nash condition").
//
// Input is either a directory written by `covgame analyze --out DIR`
// (analysis.json + loci.csv, format in docs/analysis.md) or the in-memory
// result of AnalyzeGame (covgame/analysis/pipeline.h). Rendering goes through
// GnuplotFigure / RenderGnuplotFigures (covgame/render/figures.h), so every figure
// keeps its .gp script and .dat data next to its PNG and SVG.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "covgame/analysis/pipeline.h"
#include "covgame/render/figures.h"

namespace covgame {

// The parts of an analyze output directory that are drawn.
struct AnalysisData {
  std::filesystem::path dir;
  std::string nash;                       // "local_nash" | "not_nash" | "degenerate"
  double gamma = 0.0;                     // the scenario's k_p / k_s
  Eigen::VectorXd pp_eigenvalues;         // of H_pp, ascending
  Eigen::VectorXd ss_eigenvalues;         // of H_ss, ascending
  std::vector<EigenvalueLociPoint> loci;  // loci.csv, increasing gamma
  std::vector<Bifurcation> bifurcations;  // analysis.json "bifurcations"
};

// True when `dir` holds analysis.json and loci.csv.
bool IsAnalysisDir(const std::filesystem::path& dir);

// Reads DIR/analysis.json and DIR/loci.csv. Throws RunDirError naming the
// file and what is wrong (missing file, no equilibrium in analysis.json,
// malformed CSV row, a gamma with a different eigenvalue count).
AnalysisData LoadAnalysisDir(const std::filesystem::path& dir);

// Eigenvalue loci (paper, Fig. "Eigenvalues"): every eigenvalue of J(gamma)
// at every gamma of `loci`, as a point (Re lambda, Im lambda) coloured by
// gamma on a log colour scale; the imaginary axis dashed; each Hopf crossing
// of `bifurcations` as a ring at (real_part, +-omega) labelled with its gamma,
// a real crossing as a square at the origin. Units of lambda: 1/time.
// Throws std::invalid_argument when `loci` is empty.
GnuplotFigure EigenvalueLociFigure(const std::string& name,
                                   const std::vector<EigenvalueLociPoint>& loci,
                                   const std::vector<Bifurcation>& bifurcations);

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
std::vector<GnuplotFigure> AnalysisFigures(const AnalysisData& analysis);

}  // namespace covgame
