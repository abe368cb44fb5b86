// Figures of a finished run (paper, Section 5 and its figures), from a run
// directory (covgame/io/run_directory.h, LoadRunDir) or a run in memory
// (MakeRunData): trajectories over the final clipped Voronoi partition and
// risk density (a), distances to the centroids (b), payoff H(t) (c) and the
// Lyapunov ratio (d), drawn with gnuplot (covgame/render/gnuplot.h).
//
// Everything here is display code: the numbers that define the game come from
// the library (ComputeClippedVoronoi, EvaluateGame); the density grid is only
// used to paint the heat map.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "covgame/game/game.h"
#include "covgame/geometry/types.h"
#include "covgame/io/run_directory.h"
#include "covgame/render/gnuplot.h"

namespace covgame {

// The risk density phibar(q) = sum_j phi_j(q) (paper, eq. phibar with
// Sigma_j = sigma_j^2 I) sampled on an nx-by-ny grid of cell centres over the
// domain's bounding box; NaN outside the domain. Display only. Throws
// std::invalid_argument when nx or ny is below 1.
struct DensityGrid {
  double x_min = 0.0, y_min = 0.0;  // lower-left corner of the bounding box
  double dx = 0.0, dy = 0.0;        // grid spacing
  int nx = 0, ny = 0;
  std::vector<double> value;  // value[iy * nx + ix] at (x_min + (ix+1/2) dx, y_min + (iy+1/2) dy)
};
DensityGrid RiskDensityGrid(const GameParameters& params, const Points& s, int nx, int ny);

// The static importance density iota(q) = w0 + sum_l omega_l phi_l(q)
// (GameParameters::importance) on the same grid as RiskDensityGrid; NaN
// outside the domain, 0 inside when there is none. Display only. Same
// std::invalid_argument.
DensityGrid ImportanceDensityGrid(const GameParameters& params, int nx, int ny);

// The smallest distance to a centroid that the run resolves: the integrator
// keeps each coordinate's error per step below atol + rtol |x|, and |x| is
// at most L, the domain's largest vertex coordinate; the centroids are
// Lipschitz in x with a constant of order 1, so |c - p| below rtol L + atol
// is integration error (the distance figures do not draw it). 0 when the
// run does not record its tolerances.
double DistanceResolution(const RunData& run);

// Indices of at most `max_count` (at least 2) samples, evenly spread, always
// including the first and the last. Returns all indices when
// size <= max_count.
std::vector<int> SubsampleIndices(int size, int max_count);

// Distances |c^p_i - p_i| and |c^s_j - s_j| (paper, Fig. "distance") at a
// subsample of the run, from EvaluateGame at each kept sample. A sample whose
// state has no partition (the last state of a failed run) is skipped.
struct CentroidDistances {
  std::vector<double> t;
  std::vector<std::vector<double>> agent;      // agent[i][k] at t[k]
  std::vector<std::vector<double>> adversary;  // adversary[j][k] at t[k]
};
CentroidDistances ComputeCentroidDistances(const RunData& run, int max_samples);

struct PlotOptions {
  std::filesystem::path out_dir;    // created if missing
  int max_distance_samples = 2000;  // EvaluateGame calls for the distance figure
  int density_grid = 200;           // heat-map resolution per side
  // The eigenvalue-loci frame of an analysis directory (analysis_figures.h,
  // LociFrame); unset: the default frame.
  std::optional<std::pair<double, double>> loci_re;
  std::optional<std::pair<double, double>> loci_im;
};

// Figure (a): the trajectories of both teams (at most 20000 samples each)
// over the clipped Voronoi partition and the risk density (a
// density_grid x density_grid heat map) at the run's final state. Files
// NAME.gp, NAME_{cells,domain,agents,adversaries,markers}.dat and the heat map
// NAME_density.bin (density_grid^2 native float32, x fastest, NaN outside
// the domain, read by gnuplot as `binary array`);
// `title` (gnuplot enhanced text) above the plot when not empty.
// When the scenario has an importance density with Gaussians
// (GameParameters::importance), it is shaded over the threat in purple with
// opacity proportional to iota (NAME_importance.bin, RGBA float32 as read by
// `with rgbalpha`) and gets its own colour bar, "importance ι", next to the
// threat's, "threat Σφ_j".
GnuplotFigure TrajectoriesFigure(const RunData& run,
                                 int density_grid,
                                 const std::string& name = "trajectories",
                                 const std::string& title = "");

// The figures of a simulate run: "trajectories" (a), "distance" (b),
// "payoff" (c) and "lyapunov_ratio" (d), each with its NAME*.dat data.
std::vector<GnuplotFigure> RunFigures(const RunData& run, const PlotOptions& options);

// RenderGnuplotFigures(RunFigures(run, options), out_dir), with out_dir
// defaulting to RUN_DIR/figures.
std::vector<std::filesystem::path> WritePlots(const RunData& run, const PlotOptions& options);

}  // namespace covgame
