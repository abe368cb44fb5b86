// Figures of a bifurcation directory (covgame/render/bifurcation_figures.h).
#include "covgame/render/bifurcation_figures.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "internal/number_format.h"

namespace covgame {
using internal::FormatShortest;

std::vector<GnuplotFigure> BifurcationFigures(
    const BifurcationDiagram& d,
    const std::vector<std::pair<std::string, std::string>>& csvs,
    bool seed_branch) {
  // The equilibrium branch's gamma axis spans the requested range (the
  // branch's samples), on a log axis only when it spans more than a decade;
  // the cycle figures span their branches.
  double gamma_lo = std::numeric_limits<double>::infinity(), gamma_hi = -gamma_lo;
  for (const EquilibriumBranchPoint& point : d.equilibrium_branch)
    gamma_lo = std::min(gamma_lo, point.gamma), gamma_hi = std::max(gamma_hi, point.gamma);
  std::string gamma_axis;
  if (gamma_hi > gamma_lo) {
    gamma_axis = "set xrange [" + FormatShortest(gamma_lo) + ":" + FormatShortest(gamma_hi) +
                 "]\n" + (gamma_hi > 10.0 * gamma_lo ? "set logscale x\n" : "");
  }
  // gnuplot reads the CSVs directly (comma separator, header skipped). The
  // key sits below the plot, where it cannot cover a curve; gamma is written
  // as in the phase diagram.
  const std::string csv =
      "set datafile separator ','\nset key outside below center horizontal\n"
      "set xlabel '{/:Italic γ} = {/:Italic k}_p / {/:Italic k}_s'\n";
  std::vector<GnuplotFigure> figures;
  std::string hopf_lines;
  for (const HopfPoint& h : d.hopf_points) {
    hopf_lines += "set arrow from " + FormatShortest(h.gamma) + ", graph 0 to " +
                  FormatShortest(h.gamma) + ", graph 1 nohead dt 2 lc rgb '#888888'\n";
  }
  figures.push_back({"equilibrium_branch",
                     GnuplotFigureScript(
                         "equilibrium_branch",
                         "max Re lambda of J(gamma) at the equilibrium",
                         csv + gamma_axis + hopf_lines + "set ylabel 'max Re {/:Italic λ}'\n",
                         "plot 'equilibrium_branch.csv' every ::1 using 1:($4==1?$2:NaN) w l lw 2 "
                         "lc rgb '#1f77b4' t 'stable', '' every ::1 using 1:($4==0?$2:NaN) w l "
                         "lw 2 dt 2 lc rgb '#d62728' t 'unstable', 0 w l lc rgb 'black' notitle"),
                     {}});
  bool any_cycle = seed_branch;
  for (const CycleBranch& branch : d.cycle_branches)
    any_cycle = any_cycle || !branch.points.empty();
  if (!any_cycle) {  // gnuplot cannot draw an empty branch
    figures.front().data_files = csvs;
    return figures;
  }
  // Stable (solid) and unstable (dashed) parts; a row where the stability
  // changed belongs to both so the curve is continuous; folds as diamonds.
  const bool hopf_branch = !d.cycle_branches.empty() && !d.cycle_branches[0].points.empty();
  const auto one_branch = [](const std::string& file,
                             const std::string& c,
                             const std::string& what,
                             const std::string& stable_colour,
                             const std::string& unstable_colour,
                             bool fold_title) {
    return "'" + file + "' every ::1 using 2:(($10==1 || strcol(13) ne 'none') ? $" + c +
           " : NaN) w l lw 2 lc rgb '" + stable_colour + "' t 'stable " + what + "', '" + file +
           "' every ::1 using 2:(($10==0 || strcol(13) ne 'none') ? $" + c +
           " : NaN) w l lw 2 dt 2 lc rgb '" + unstable_colour + "' t 'unstable " + what + "', '" +
           file + "' every ::1 using 2:($12==1 ? $" + c +
           " : NaN) w p pt 13 ps 1.8 lc rgb 'black' " +
           (fold_title ? "t 'fold (saddle-node of cycles)'" : "notitle");
  };
  const auto branch_plot = [&](int column, const std::string&) {
    const std::string c = std::to_string(column);
    std::string plot = "plot ";
    if (hopf_branch) {
      plot += one_branch("cycle_branch.csv", c, "(from Hopf)", "#1f77b4", "#d62728", true);
    }
    if (seed_branch) {
      plot +=
          std::string(hopf_branch ? ", " : "") +
          one_branch("seed_branch.csv", c, "(from simulation)", "#2ca02c", "#ff7f0e", !hopf_branch);
    }
    return plot;
  };
  // The leading-order Hopf amplitude as a curve, drawn up to the branch's
  // largest amplitude (it is only meaningful near gamma_H).
  std::string prediction;
  double largest = 0.0;
  for (const CycleBranch& branch : d.cycle_branches) {
    for (const CyclePoint& p : branch.points)
      largest = std::max(largest, p.orbit.amplitude.maxCoeff());
  }
  for (const CycleBranch& branch : d.cycle_branches) {
    const HopfAnalysis& a = d.hopf_points[static_cast<std::size_t>(branch.hopf_index)].analysis;
    if (a.cycle_side == 0 || !std::isfinite(a.radius_coefficient)) continue;
    const double coefficient = 2.0 * a.radius_coefficient * a.q.cwiseAbs().maxCoeff();
    const std::string gamma_h =
        FormatShortest(d.hopf_points[static_cast<std::size_t>(branch.hopf_index)].gamma);
    const std::string side = std::to_string(a.cycle_side);
    prediction = "pred(x) = (" + side + "*(x-" + gamma_h + ") > 0 && " +
                 FormatShortest(coefficient) + "*sqrt(" + side + "*(x-" + gamma_h +
                 ")) <= " + FormatShortest(1.05 * largest) + ") ? " + FormatShortest(coefficient) +
                 "*sqrt(" + side + "*(x-" + gamma_h + ")) : NaN\n";
    break;
  }
  figures.push_back(
      {"cycle_amplitude",
       GnuplotFigureScript("cycle_amplitude",
                           "cycle amplitude against gamma (pseudo-arclength branch)",
                           csv + hopf_lines + prediction +
                               "set samples 400\nset ylabel 'amplitude (max over coordinates)'\n",
                           branch_plot(4, "cycle") +
                               (prediction.empty() || !hopf_branch
                                    ? ""
                                    : ", pred(x) w l dt 3 lc rgb '#555555' t 'Hopf prediction'")),
       {}});
  figures.push_back(
      {"cycle_period",
       GnuplotFigureScript("cycle_period",
                           "cycle period against gamma",
                           csv + hopf_lines + "set ylabel 'period {/:Italic T}'\n",
                           branch_plot(3, "cycle") +
                               ", 'hopf_points.csv' every ::1 using 2:4 w p pt 2 ps 2 lc rgb "
                               "'black' t '2π/{/:Italic ω} at Hopf'"),
       {}});
  // The figures are rendered in one staging directory; the first carries the
  // CSVs all of them read (a data file may be listed only once).
  figures.front().data_files = csvs;
  return figures;
}

}  // namespace covgame
