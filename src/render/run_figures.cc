// Figures of a finished run (covgame/render/run_figures.h).
#include "covgame/render/run_figures.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "covgame/geometry/clipped_voronoi.h"
#include "covgame/geometry/convex_polygon.h"
#include "figure_style.h"
#include "internal/number_format.h"

namespace covgame {
namespace fs = std::filesystem;

namespace {

using internal::BoundingBox;
using internal::Box;
using internal::CellsOrEmpty;
using internal::GnuplotNumber;
using internal::kAdversaryColor;
using internal::kAdversaryShades;
using internal::kAgentColor;
using internal::kAgentShades;
using internal::kDensityPalette;
using internal::LogAxisSettings;
using internal::NiceStep;
using internal::PolygonLines;
using internal::PositiveRange;
using internal::WantsLogScale;

std::string TimeAxisSettings(const RunData& run) {
  const double t0 = run.t.front();
  const double t1 = run.t.back() > t0 ? run.t.back() : t0 + 1.0;
  return "set xrange [" + GnuplotNumber(t0) + ":" + GnuplotNumber(t1) +
         "]\nset xlabel '{/:Italic t}'\n";
}

// The heat map of `grid` as gnuplot reads it with `binary array=(nx,ny)
// format='%float32'`: nx * ny native float32 values, x fastest, NaN outside
// the domain. Sets `density_max` to its largest value (0 if none).
//
// A text "x y phibar" grid cannot carry the mask: gnuplot's `with image`
// drops the NaN (missing) rows of a text file and then reads a ragged grid,
// which on a triangle or hexagon paints streaks outside the domain and moves
// the blobs away from the adversaries. In a binary array a NaN pixel stays in
// place and is left transparent.
std::string DensityData(const DensityGrid& grid, double& density_max) {
  std::vector<float> values(grid.value.size());
  density_max = 0.0;
  for (size_t k = 0; k < values.size(); ++k) {
    values[k] = static_cast<float>(grid.value[k]);
    if (std::isfinite(grid.value[k])) density_max = std::max(density_max, grid.value[k]);
  }
  return std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
}

// The plot clause that draws DensityData of `grid` from `file` in units of
// `unit_name` (a gnuplot variable).
std::string DensityImageClause(const DensityGrid& grid,
                               const std::string& file,
                               const std::string& unit_name) {
  std::ostringstream clause;
  clause << "'" << file << "' binary array=(" << grid.nx << "," << grid.ny
         << ") format='%float32' origin=(" << GnuplotNumber(grid.x_min + 0.5 * grid.dx) << ","
         << GnuplotNumber(grid.y_min + 0.5 * grid.dy) << ") dx=" << GnuplotNumber(grid.dx)
         << " dy=" << GnuplotNumber(grid.dy) << " using ($1/" << unit_name
         << ") with image notitle";
  return clause.str();
}

// The importance layer's purple (#7b3294) and its opacity at the maximum.
constexpr float kImportanceRgb[3] = {123.0f, 50.0f, 148.0f};
constexpr double kImportanceAlpha = 0.6;

// A colour bar for the importance layer, drawn as screen rectangles (gnuplot
// has one colour box per plot, the threat's): white to the layer's colour
// over white at full opacity, with 0 and the maximum labelled in units of
// the maximum's decade, at the height of the threat's colour box and to its
// right.
std::string ImportanceColourBar(double importance_max) {
  const int exponent = static_cast<int>(std::floor(std::log10(importance_max)));
  const double unit = std::pow(10.0, exponent);
  constexpr int kSteps = 24;
  // Screen geometry (the map's rmargin is at screen 0.70; the threat's box
  // spans graph 0 to 0.36 of the map's height).
  const double x0 = 0.885, x1 = 0.91, y0 = 0.15, y1 = 0.15 + 0.36 * (0.975 - 0.15);
  std::ostringstream gp;
  for (int k = 0; k < kSteps; ++k) {
    const double u = (k + 0.5) / kSteps;
    const double a = kImportanceAlpha * u;
    const auto mix = [a](float c) {
      return static_cast<int>(std::lround(255.0 * (1.0 - a) + c * a));
    };
    char color[8];
    std::snprintf(color,
                  sizeof color,
                  "#%02x%02x%02x",
                  mix(kImportanceRgb[0]),
                  mix(kImportanceRgb[1]),
                  mix(kImportanceRgb[2]));
    gp << "set object " << 100 + k << " rectangle from screen " << GnuplotNumber(x0) << ", screen "
       << GnuplotNumber(y0 + (y1 - y0) * k / kSteps) << " to screen " << GnuplotNumber(x1)
       << ", screen " << GnuplotNumber(y0 + (y1 - y0) * (k + 1) / kSteps)
       << " front fillstyle solid 1.0 noborder fillcolor rgb '" << color << "'\n";
  }
  gp << "set object " << 100 + kSteps << " rectangle from screen " << GnuplotNumber(x0)
     << ", screen " << GnuplotNumber(y0) << " to screen " << GnuplotNumber(x1) << ", screen "
     << GnuplotNumber(y1) << " front fillstyle empty border lc rgb 'black' lw 1\n"
     << "set label 11 '0' at screen " << GnuplotNumber(x1 + 0.01) << ", screen "
     << GnuplotNumber(y0) << " left\n"
     << "set label 12 '" << internal::FormatSignificant(importance_max / unit, 3) << "' at screen "
     << GnuplotNumber(x1 + 0.01) << ", screen " << GnuplotNumber(y1) << " left\n"
     << "set label 13 \"importance\\n{/:Italic ι} [10^{" << exponent << "}]\" at screen "
     << "0.99, screen " << GnuplotNumber(y1 + 0.11) << " right\n";
  return gp.str();
}

}  // namespace

GnuplotFigure TrajectoriesFigure(const RunData& run,
                                 int density_grid,
                                 const std::string& name,
                                 const std::string& title) {
  GnuplotFigure figure;
  figure.name = name;
  const ConvexPolygon& domain = run.params.domain;
  const GameState& final_state = run.states.back();
  const int M = run.M();
  const int N = run.N();

  // Final partition and density (the figure shows where the run ended).
  std::ostringstream cells;
  for (const VoronoiCell& cell : CellsOrEmpty(domain, final_state.p))
    cells << PolygonLines(cell.vertices);
  figure.data_files.emplace_back(
      name + "_cells.dat", "# x y: final clipped Voronoi cells, one block each\n" + cells.str());

  std::ostringstream boundary;
  boundary << PolygonLines(domain.vertices());
  figure.data_files.emplace_back(name + "_domain.dat", "# x y: domain boundary\n" + boundary.str());

  const DensityGrid grid = RiskDensityGrid(run.params, final_state.s, density_grid, density_grid);
  double density_max = 0.0;
  figure.data_files.emplace_back(name + "_density.bin", DensityData(grid, density_max));

  // The static importance density, when it varies (Gaussians): RGBA pixels
  // of one purple whose opacity grows with iota up to kImportanceAlpha at its
  // maximum, so the threat's blue stays visible under it.
  const bool importance = !run.params.importance.centers.empty();
  double importance_max = 0.0;
  if (importance) {
    const DensityGrid iota = ImportanceDensityGrid(run.params, density_grid, density_grid);
    for (double v : iota.value)
      if (std::isfinite(v)) importance_max = std::max(importance_max, v);
    std::vector<float> rgba;
    rgba.reserve(4 * iota.value.size());
    for (double v : iota.value) {
      const double alpha = std::isfinite(v) ? kImportanceAlpha * v / importance_max : 0.0;
      for (float channel : {kImportanceRgb[0], kImportanceRgb[1], kImportanceRgb[2]})
        rgba.push_back(channel);
      rgba.push_back(static_cast<float>(255.0 * alpha));
    }
    figure.data_files.emplace_back(
        name + "_importance.bin",
        std::string(reinterpret_cast<const char*>(rgba.data()), rgba.size() * sizeof(float)));
  }

  // Trajectories, one index block per agent / adversary: the drawn path
  // (path.csv, within simulation.path_tolerance of the solution) when the
  // run has one, else the output samples.
  const bool use_path = !run.path_states.empty();
  const std::vector<double>& times = use_path ? run.path_t : run.t;
  const std::vector<GameState>& states = use_path ? run.path_states : run.states;
  const std::vector<int> rows = SubsampleIndices(static_cast<int>(states.size()), 20000);
  auto paths = [&](int count, bool agents) {
    std::ostringstream out;
    out << "# t x y: one block (index) per " << (agents ? "agent p_i" : "adversary s_j") << "\n";
    for (int k = 0; k < count; ++k) {
      for (int row : rows) {
        const GameState& state = states[static_cast<size_t>(row)];
        const Vec2& q = agents ? state.p[static_cast<size_t>(k)] : state.s[static_cast<size_t>(k)];
        out << GnuplotNumber(times[static_cast<size_t>(row)]) << ' ' << GnuplotNumber(q.x()) << ' '
            << GnuplotNumber(q.y()) << '\n';
      }
      out << "\n\n";
    }
    return out.str();
  };
  figure.data_files.emplace_back(name + "_agents.dat", paths(M, true));
  figure.data_files.emplace_back(name + "_adversaries.dat", paths(N, false));

  std::ostringstream markers;
  markers << "# x y: index 0 agent starts, 1 agent ends, 2 adversary starts, 3 adversary ends\n";
  for (const Points* points :
       {&run.states.front().p, &final_state.p, &run.states.front().s, &final_state.s}) {
    for (const Vec2& q : *points)
      markers << GnuplotNumber(q.x()) << ' ' << GnuplotNumber(q.y()) << '\n';
    markers << "\n\n";
  }
  figure.data_files.emplace_back(name + "_markers.dat", markers.str());

  // The heat map is labelled in units of 10^e with e the decade of its
  // maximum, so the colour-box tick labels stay short ("0", "2", "4").
  const double density_top = density_max > 0.0 ? density_max : 1.0;
  const int density_exponent = static_cast<int>(std::floor(std::log10(density_top)));
  const double density_unit = std::pow(10.0, density_exponent);
  // Both ends of the colour box are labelled (ColourBoxTics).
  const double cb_top = density_top / density_unit;
  const Box box = BoundingBox(domain);
  const double span = std::max(box.x_max - box.x_min, box.y_max - box.y_min);
  std::ostringstream settings;
  settings << "M = " << M << "   # agents\nN = " << N << "   # adversaries\n"
           << "agent_color = '" << kAgentColor << "'\nadversary_color = '" << kAdversaryColor
           << "'\n"
           << "density_unit = " << GnuplotNumber(density_unit)
           << "   # colour box is labelled in these units\n"
           << "set xrange [" << GnuplotNumber(box.x_min) << ":" << GnuplotNumber(box.x_max) << "]\n"
           << "set yrange [" << GnuplotNumber(box.y_min) << ":" << GnuplotNumber(box.y_max) << "]\n"
           << "set xtics " << GnuplotNumber(NiceStep(span, 3)) << "\nset ytics "
           << GnuplotNumber(NiceStep(span, 3)) << "\n"
           << "set size ratio -1\n"
           << "unset grid\n"
           << "set xlabel '{/:Italic x}' offset 0,1.0\nset ylabel '{/:Italic y}' offset 1.6,0\n"
           << kDensityPalette << "set cbrange [0:" << GnuplotNumber(cb_top) << "]\n"
           << internal::ColourBoxTics(cb_top, 2)
           << "set colorbox user origin graph 1.04, graph 0 size character 1.2, graph 0.36\n"
           << "set label 10 \""
           << (importance ? "threat\\n{/:Italic Σφ}_{/:Italic j}" : "{/:Italic φ̄}") << " [10^{"
           << density_exponent << "}]\" at graph 1.02, graph " << (importance ? "0.5" : "0.43")
           << " left\n"
           << (importance ? ImportanceColourBar(importance_max) : "")
           // The square map takes the canvas' height (its ticks and x label
           // below, a title above when there is one); the key and colour
           // box fill the column to its right, the key from the map's top,
           // so that a title wider than the map runs on above it.
           << "set key at screen 0.705, screen " << (title.empty() ? "0.975" : "0.91")
           << " left top Left reverse width -2 samplen 1.6\n"
           << "set lmargin at screen 0.125\nset rmargin at screen 0.70\n"
           << "set bmargin at screen 0.15\nset tmargin at screen "
           << (title.empty() ? "0.975" : "0.91") << "\n";
  std::ostringstream plot;
  plot << "plot " << DensityImageClause(grid, name + "_density.bin", "density_unit") << ", \\\n";
  if (importance) {
    plot << "     '" << name << "_importance.bin' binary array=(" << grid.nx << "," << grid.ny
         << ") format='%4float32' origin=(" << GnuplotNumber(grid.x_min + 0.5 * grid.dx) << ","
         << GnuplotNumber(grid.y_min + 0.5 * grid.dy) << ") dx=" << GnuplotNumber(grid.dx)
         << " dy=" << GnuplotNumber(grid.dy) << " using 1:2:3:4 with rgbalpha notitle, \\\n";
  }
  plot << "     '" << name << "_cells.dat' using 1:2 with lines lc rgb '#303030' lw 1 notitle, \\\n"
       << "     '" << name
       << "_domain.dat' using 1:2 with lines lc rgb 'black' lw 1.5 notitle, \\\n"
       << "     for [i=0:M-1] '" << name
       << "_agents.dat' index i using 2:3 with lines lc rgb agent_color"
       << " lw 1.5 dt solid title (i == 0 ? 'agents {/:Italic p}_{/:Italic i}' : ''), \\\n"
       << "     for [j=0:N-1] '" << name << "_adversaries.dat' index j using 2:3 with lines"
       << " lc rgb adversary_color lw 1.5 dt (5,3) title (j == 0 ? 'adversaries {/:Italic "
          "s}_{/:Italic j}' : ''), \\\n"
       << "     '" << name
       << "_markers.dat' index 0 using 1:2 with points pt 8 ps 1.0 lc rgb agent_color title "
          "'{/:Italic p}_{/:Italic i} start', \\\n"
       << "     '" << name
       << "_markers.dat' index 1 using 1:2 with points pt 9 ps 1.1 lc rgb agent_color title "
          "'{/:Italic p}_{/:Italic i} end', \\\n"
       << "     '" << name
       << "_markers.dat' index 2 using 1:2 with points pt 6 ps 0.9 lc rgb adversary_color title "
          "'{/:Italic s}_{/:Italic j} start', \\\n"
       << "     '" << name
       << "_markers.dat' index 3 using 1:2 with points pt 7 ps 0.7 lc rgb adversary_color title "
          "'{/:Italic s}_{/:Italic j} end'";
  figure.script =
      GnuplotFigureScript(name,
                          "trajectories over the final Voronoi partition and risk density",
                          settings.str(),
                          plot.str(),
                          title);
  return figure;
}

namespace {

GnuplotFigure DistanceFigure(const RunData& run, const PlotOptions& options) {
  GnuplotFigure figure;
  figure.name = "distance";
  const std::string& name = figure.name;
  const CentroidDistances distances = ComputeCentroidDistances(run, options.max_distance_samples);
  const int M = run.M();
  const int N = run.N();
  // Distances below the integration tolerance are noise of the integrator
  // (spikes of a run continued to a small converge_tol): written as NaN.
  const double floor = DistanceResolution(run);
  std::ostringstream data;
  data << "# t |c^p_1-p_1| ... |c^p_M-p_M| |c^s_1-s_1| ... |c^s_N-s_N|  (M = " << M << ", N = " << N
       << ")";
  if (floor > 0.0)
    data << "; values below " << GnuplotNumber(floor)
         << " = rtol L + atol (integration tolerance) are NaN";
  data << "\n";
  std::vector<double> all;
  const auto resolved = [floor](double v) {
    return v >= floor ? v : std::numeric_limits<double>::quiet_NaN();
  };
  for (size_t k = 0; k < distances.t.size(); ++k) {
    data << GnuplotNumber(distances.t[k]);
    for (int i = 0; i < M; ++i) {
      const double v = resolved(distances.agent[static_cast<size_t>(i)][k]);
      data << ' ' << GnuplotNumber(v);
      if (std::isfinite(v)) all.push_back(v);
    }
    for (int j = 0; j < N; ++j) {
      const double v = resolved(distances.adversary[static_cast<size_t>(j)][k]);
      data << ' ' << GnuplotNumber(v);
      if (std::isfinite(v)) all.push_back(v);
    }
    data << '\n';
  }
  if (floor > 0.0) all.push_back(floor);
  figure.data_files.emplace_back(name + ".dat", data.str());

  auto shade_array = [](const std::string& array_name, const std::vector<std::string>& shades) {
    std::ostringstream out;
    out << "array " << array_name << "[" << shades.size() << "] = [";
    for (size_t k = 0; k < shades.size(); ++k) out << (k ? ", " : "") << "'" << shades[k] << "'";
    out << "]\n";
    return out.str();
  };
  // Converging runs fall by many decades within a few time units; a log axis
  // shows the whole approach, a linear one only the first moments.
  const bool log_scale = WantsLogScale(all);
  const auto [lo, hi] = PositiveRange(all);
  // One key entry per curve, outside the data on the right, while every
  // curve has a shade of its own; beyond that the shades repeat and one
  // entry per team says which is which.
  const bool per_curve =
      M <= static_cast<int>(kAgentShades.size()) && N <= static_cast<int>(kAdversaryShades.size());
  std::ostringstream settings;
  settings << "M = " << M << "   # agents: columns 2..M+1\nN = " << N
           << "   # adversaries: columns M+2..M+N+1\n"
           << shade_array("agent_shade", kAgentShades)
           << shade_array("adversary_shade", kAdversaryShades) << TimeAxisSettings(run)
           << "set ylabel 'distance to centroid'\n"
           << (per_curve
                   ? "set rmargin at screen 0.70\nset key at screen 0.71, graph 1 left top Left "
                     "reverse samplen 1.6\n"
                   : "set key top right opaque box lc rgb '#cccccc'\n")
           << (log_scale ? LogAxisSettings('y', lo, hi) : "set yrange [0:*]\n");
  const std::string agent_title =
      per_curve ? "sprintf('‖" + GnuplotCentroidSymbol("p", "%d") + " − {/:Italic p}_{%d}‖', i, i)"
                : "(i == 1 ? '‖" + GnuplotCentroidSymbol("p", "{/:Italic i}") +
                      " − {/:Italic p}_{/:Italic i}‖' : '')";
  const std::string adversary_title =
      per_curve ? "sprintf('‖" + GnuplotCentroidSymbol("s", "%d") + " − {/:Italic s}_{%d}‖', j, j)"
                : "(j == 1 ? '‖" + GnuplotCentroidSymbol("s", "{/:Italic j}") +
                      " − {/:Italic s}_{/:Italic j}‖' : '')";
  std::ostringstream plot;
  plot << "plot for [i=1:M] '" << name << ".dat' using 1:(column(i+1)) with lines lw 1.5 dt solid"
       << " lc rgb agent_shade[(i-1)%|agent_shade|+1] title " << agent_title << ", \\\n"
       << "     for [j=1:N] '" << name << ".dat' using 1:(column(M+j+1)) with lines lw 1.5 dt (5,3)"
       << " lc rgb adversary_shade[(j-1)%|adversary_shade|+1] title " << adversary_title;
  if (floor > 0.0) {
    plot << ", \\\n     " << GnuplotNumber(floor)
         << " with lines lw 1 dt (2,3) lc rgb '#888888' title "
         << (per_curve ? "'integration tol.'" : "'integration tolerance'");
  }
  if (distances.t.empty()) plot.str("plot 0 notitle");
  figure.script = GnuplotFigureScript(
      name,
      "distances of agents and adversaries to their centroids (paper, Fig. distance)",
      settings.str(),
      plot.str());
  return figure;
}

std::string SeriesData(const RunData& run,
                       const std::vector<double>& series,
                       const std::string& column_name,
                       bool positive_only) {
  std::ostringstream data;
  data << "# t " << column_name << "\n";
  for (int k = 0; k < run.size(); ++k) {
    const double v = series[static_cast<size_t>(k)];
    data << GnuplotNumber(run.t[static_cast<size_t>(k)]) << ' '
         << ((positive_only && !(v > 0.0)) ? "NaN" : GnuplotNumber(v)) << '\n';
  }
  return data.str();
}

GnuplotFigure PayoffFigure(const RunData& run) {
  GnuplotFigure figure;
  figure.name = "payoff";
  figure.data_files.emplace_back("payoff.dat", SeriesData(run, run.H, "H", true));
  const auto [lo, hi] = PositiveRange(run.H);
  std::ostringstream settings;
  settings << TimeAxisSettings(run) << LogAxisSettings('y', lo, hi) << "set ylabel '{/:Italic H}'\n"
           << "set key top right\n";
  const std::string plot =
      "plot 'payoff.dat' using 1:2 with lines lc rgb '#2c3e91' lw 1.5 title '{/:Italic "
      "H}({/:Italic t})'";
  figure.script = GnuplotFigureScript(
      figure.name, "game payoff H(t) on a logarithmic axis (paper, Fig. H)", settings.str(), plot);
  return figure;
}

GnuplotFigure LyapunovFigure(const RunData& run) {
  GnuplotFigure figure;
  figure.name = "lyapunov_ratio";
  figure.data_files.emplace_back(
      "lyapunov_ratio.dat",
      SeriesData(run, run.lyapunov_ratio, "lyapunov_ratio (inf written as NaN)", false));
  const double gamma = run.params.k_p / run.params.k_s;
  std::vector<double> with_gamma = run.lyapunov_ratio;
  with_gamma.push_back(gamma);
  const auto [lo, hi] = PositiveRange(with_gamma);
  std::ostringstream settings;
  settings << "gamma = " << GnuplotNumber(gamma) << "   # k_p / k_s of this run\n"
           << TimeAxisSettings(run)
           << (WantsLogScale(with_gamma) ? LogAxisSettings('y', lo, hi) : "set yrange [0:*]\n")
           << "set ylabel '{/:Italic γ}_c'\n"
           << "set key bottom right opaque box lc rgb '#cccccc'\n";
  const std::string plot =
      "plot 'lyapunov_ratio.dat' using 1:2 with lines lc rgb '#2c3e91' lw 1.5"
      " title 'Lyapunov ratio {/:Italic γ}_c({/:Italic t})', \\\n"
      "     gamma with lines lc rgb '#888888' dt (4,4) lw 1.5"
      " title '{/:Italic γ} = {/:Italic k}_p/{/:Italic k}_s'";
  figure.script = GnuplotFigureScript(
      figure.name,
      "Lyapunov ratio gamma_c(t): dH/dt < 0 exactly when gamma = k_p/k_s is above it",
      settings.str(),
      plot);
  return figure;
}

}  // namespace

DensityGrid RiskDensityGrid(const GameParameters& params, const Points& s, int nx, int ny) {
  if (nx < 1 || ny < 1) throw std::invalid_argument("RiskDensityGrid: nx and ny must be >= 1");
  const Box box = BoundingBox(params.domain);
  DensityGrid grid;
  grid.x_min = box.x_min;
  grid.y_min = box.y_min;
  grid.nx = nx;
  grid.ny = ny;
  grid.dx = (box.x_max - box.x_min) / nx;
  grid.dy = (box.y_max - box.y_min) / ny;
  grid.value.assign(static_cast<size_t>(nx) * static_cast<size_t>(ny),
                    std::numeric_limits<double>::quiet_NaN());
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const Vec2 q(grid.x_min + (ix + 0.5) * grid.dx, grid.y_min + (iy + 0.5) * grid.dy);
      if (!params.domain.Contains(q)) continue;
      double phibar = 0.0;
      for (size_t j = 0; j < s.size(); ++j) {
        if (!params.covariance.empty()) {  // eq. phij with the full Sigma_j
          const Eigen::Matrix2d& cov = params.covariance[j];
          const Vec2 w = q - s[j];
          phibar += std::exp(-0.5 * w.dot(cov.inverse() * w)) /
                    (2.0 * std::numbers::pi * std::sqrt(cov.determinant()));
          continue;
        }
        const double sigma2 = params.sigma[j] * params.sigma[j];
        phibar += std::exp(-(q - s[j]).squaredNorm() / (2.0 * sigma2)) /
                  (2.0 * std::numbers::pi * sigma2);
      }
      grid.value[static_cast<size_t>(iy * nx + ix)] = phibar;
    }
  }
  return grid;
}

DensityGrid ImportanceDensityGrid(const GameParameters& params, int nx, int ny) {
  DensityGrid grid = RiskDensityGrid(params, {}, nx, ny);
  const ImportanceDensity& iota = params.importance;
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      double& value = grid.value[static_cast<size_t>(iy * nx + ix)];
      if (std::isnan(value)) continue;
      const Vec2 q(grid.x_min + (ix + 0.5) * grid.dx, grid.y_min + (iy + 0.5) * grid.dy);
      value = iota.uniform;
      for (size_t l = 0; l < iota.centers.size(); ++l) {
        const double sigma2 = iota.sigma[l] * iota.sigma[l];
        value += iota.weights[l] * std::exp(-(q - iota.centers[l]).squaredNorm() / (2.0 * sigma2)) /
                 (2.0 * std::numbers::pi * sigma2);
      }
    }
  }
  return grid;
}

double DistanceResolution(const RunData& run) {
  double L = 0.0;
  for (const Vec2& v : run.params.domain.vertices())
    L = std::max({L, std::abs(v.x()), std::abs(v.y())});
  return run.rtol * L + run.atol;
}

std::vector<int> SubsampleIndices(int size, int max_count) {
  std::vector<int> indices;
  if (size <= 0) return indices;
  if (max_count < 2) max_count = 2;
  if (size <= max_count) {
    for (int k = 0; k < size; ++k) indices.push_back(k);
    return indices;
  }
  for (int k = 0; k < max_count; ++k) {
    const int index =
        static_cast<int>(std::llround(static_cast<double>(k) * (size - 1) / (max_count - 1)));
    if (indices.empty() || index != indices.back()) indices.push_back(index);
  }
  return indices;
}

CentroidDistances ComputeCentroidDistances(const RunData& run, int max_samples) {
  CentroidDistances distances;
  distances.agent.resize(static_cast<size_t>(run.M()));
  distances.adversary.resize(static_cast<size_t>(run.N()));
  for (int row : SubsampleIndices(run.size(), max_samples)) {
    const GameState& state = run.states[static_cast<size_t>(row)];
    GameEvaluation evaluation;
    try {
      evaluation = EvaluateGame(run.params, state);
    } catch (const std::invalid_argument&) {
      continue;  // no partition at this state
    }
    distances.t.push_back(run.t[static_cast<size_t>(row)]);
    for (int i = 0; i < run.M(); ++i) {
      distances.agent[static_cast<size_t>(i)].push_back(
          (evaluation.centroid_p[static_cast<size_t>(i)] - state.p[static_cast<size_t>(i)]).norm());
    }
    for (int j = 0; j < run.N(); ++j) {
      distances.adversary[static_cast<size_t>(j)].push_back(
          (evaluation.centroid_s[static_cast<size_t>(j)] - state.s[static_cast<size_t>(j)]).norm());
    }
  }
  return distances;
}

std::vector<GnuplotFigure> RunFigures(const RunData& run, const PlotOptions& options) {
  return {TrajectoriesFigure(run, options.density_grid),
          DistanceFigure(run, options),
          PayoffFigure(run),
          LyapunovFigure(run)};
}

std::vector<fs::path> WritePlots(const RunData& run, const PlotOptions& options) {
  const fs::path dir = options.out_dir.empty() ? run.run_dir / "figures" : options.out_dir;
  return RenderGnuplotFigures(RunFigures(run, options), dir);
}

}  // namespace covgame
