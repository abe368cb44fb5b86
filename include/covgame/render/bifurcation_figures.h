// Figures of a bifurcation directory (covgame/io/bifurcation_directory.h),
// drawn by gnuplot from the CSVs themselves: the equilibrium branch's
// max Re lambda against gamma, and, when a cycle branch has points, the
// cycle amplitude and period against gamma. Display code: every number comes
// from the diagram or the CSVs.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "covgame/analysis/bifurcation.h"
#include "covgame/render/gnuplot.h"

namespace covgame {

// The figures "equilibrium_branch" and, unless no branch has points (gnuplot
// cannot draw an empty file), "cycle_amplitude" and "cycle_period", to be
// rendered together by RenderGnuplotFigures in the directory of the CSVs.
// `csvs` are the (file name, contents) of equilibrium_branch.csv,
// hopf_points.csv, cycle_branch.csv and seed_branch.csv; they are the data
// files of the first figure (a data file is listed once for all figures).
// Each Hopf point is a dashed vertical line; stable parts of a branch are
// solid, unstable parts dashed, folds diamonds; `seed_branch` adds the
// branch of seed_branch.csv. The amplitude figure also draws the
// leading-order Hopf prediction 2 max_k |q_k| radius_coefficient
// sqrt(side (gamma - gamma_H)) of the first branch with a known side, up to
// 1.05 times the largest amplitude of the branches.
std::vector<GnuplotFigure> BifurcationFigures(
    const BifurcationDiagram& d,
    const std::vector<std::pair<std::string, std::string>>& csvs,
    bool seed_branch);

}  // namespace covgame
