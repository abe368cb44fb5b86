// The figures of `covgame reproduce` that compare the gamma = 1 and gamma = 3
// runs of Section 5.1 on one plot (distance, payoff).
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "covgame/render/run_figures.h"
#include "internal/number_format.h"
#include "reproduce_internal.h"

namespace covgame::internal {
namespace {

// Labelled log-axis ticks at 1, 2, 3, 5, 7 x 10^k in [lo, hi] (H spans less
// than a decade, where gnuplot's default log ticks carry no label).
std::string LogTics(double lo, double hi) {
  std::string tics;
  for (int e = static_cast<int>(std::floor(std::log10(lo)));
       e <= static_cast<int>(std::ceil(std::log10(hi)));
       ++e) {
    for (double multiple : {1.0, 2.0, 3.0, 5.0, 7.0}) {
      const double tick = multiple * std::pow(10.0, e);
      if (tick >= lo && tick <= hi) tics += (tics.empty() ? "" : ", ") + FormatGnuplot(tick);
    }
  }
  return tics.empty() ? "" : "set ytics (" + tics + ")\nset mytics 10\n";
}

}  // namespace

// Distance figure for both gamma: max over agents of |c^p_i - p_i| and max over
// adversaries of |c^s_j - s_j| (log axis: the gamma = 3 run falls by decades).
GnuplotFigure DistanceComparisonFigure(const RunData& run1, const RunData& run3) {
  GnuplotFigure figure;
  figure.name = "distance";
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  int index = 0;
  // Distances below a run's integration tolerance are integrator noise
  // (DistanceResolution): not drawn; the larger of the two floors is drawn.
  const double floor = std::max(DistanceResolution(run1), DistanceResolution(run3));
  for (const RunData* run : {&run1, &run3}) {
    const CentroidDistances d = ComputeCentroidDistances(*run, 1500);
    const double run_floor = std::max(DistanceResolution(*run), 1e-300);
    std::ostringstream data;
    data << "# t max_i |c^p_i-p_i| max_j |c^s_j-s_j|; below " << FormatGnuplot(run_floor)
         << " = rtol L + atol (integration tolerance): NaN\n";
    for (size_t k = 0; k < d.t.size(); ++k) {
      double a = 0.0, s = 0.0;
      for (const auto& series : d.agent) a = std::max(a, series[k]);
      for (const auto& series : d.adversary) s = std::max(s, series[k]);
      data << FormatGnuplot(d.t[k]) << ' ' << (a >= run_floor ? FormatGnuplot(a) : "NaN") << ' '
           << (s >= run_floor ? FormatGnuplot(s) : "NaN") << '\n';
      for (double v : {a, s}) {
        if (v >= run_floor) lo = std::min(lo, v), hi = std::max(hi, v);
      }
    }
    figure.data_files.emplace_back("distance_gamma" + std::to_string(index == 0 ? 1 : 3) + ".dat",
                                   data.str());
    ++index;
  }
  const double t_end = std::max(run1.t.back(), run3.t.back());
  const std::string c_p = GnuplotCentroidSymbol("p", "i");
  const std::string c_s = GnuplotCentroidSymbol("s", "j");
  std::ostringstream settings;
  settings << "set xrange [0:" << FormatGnuplot(t_end)
           << "]\nset xlabel '{/:Italic t}' offset 0,0.4\n"
           << "set logscale y\nset format y '10^{%T}'\n"
           << "set yrange [" << FormatGnuplot(std::max(lo, hi * 1e-14) / 2.0) << ":"
           << FormatGnuplot(hi * 20.0)
           << "]\n"
           // The quantities in the axis label, the runs in the key, which
           // sits below the plot, so that no curve runs under it.
           << "set ylabel 'max_i ‖" << c_p << "−{/:Italic p}_i‖,  max_j ‖" << c_s
           << "−{/:Italic s}_j‖' offset 0.8,0\n"
           // Centred on the canvas, not the graph: three columns need its width.
           << "set key at screen 0.5, screen 0.01 center bottom vertical Left reverse maxrows 2 "
              "samplen 1.2 width -3 font ',19'\nset bmargin 5.5\n";
  std::ostringstream plot;
  plot << "plot 'distance_gamma1.dat' using 1:2 with lines lw 1.5 lc rgb '#e66101' title 'agents, "
          "{/:Italic γ} = 1', \\\n"
       << "     'distance_gamma1.dat' using 1:3 with lines lw 1.5 dt (5,3) lc rgb '#1a9850' title "
          "'adversaries, {/:Italic γ} = 1', \\\n"
       << "     'distance_gamma3.dat' using 1:2 with lines lw 2 lc rgb '#7f2704' title 'agents, "
          "{/:Italic γ} = 3', \\\n"
       << "     'distance_gamma3.dat' using 1:3 with lines lw 2 dt (5,3) lc rgb '#00441b' title "
          "'adversaries, {/:Italic γ} = 3'";
  if (floor > 0.0) {
    plot << ", \\\n     " << FormatGnuplot(floor)
         << " with lines lw 1 dt (2,3) lc rgb '#888888' title 'integration tolerance'";
    lo = std::min(lo, floor);
  }
  figure.script =
      GnuplotFigureScript("distance",
                          "distances to the centroids for gamma = 1 and 3 (paper, Fig. distance)",
                          settings.str(),
                          plot.str());
  return figure;
}

// Payoff H(t) for both gamma on one log axis (paper, Fig. H).
GnuplotFigure PayoffComparisonFigure(const RunData& run1, const RunData& run3) {
  GnuplotFigure figure;
  figure.name = "payoff";
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  int index = 0;
  for (const RunData* run : {&run1, &run3}) {
    std::ostringstream data;
    data << "# t H\n";
    for (int k = 0; k < run->size(); ++k) {
      const double h = run->H[static_cast<size_t>(k)];
      data << FormatGnuplot(run->t[static_cast<size_t>(k)]) << ' ' << FormatGnuplot(h) << '\n';
      if (h > 0.0) lo = std::min(lo, h), hi = std::max(hi, h);
    }
    figure.data_files.emplace_back("payoff_gamma" + std::to_string(index == 0 ? 1 : 3) + ".dat",
                                   data.str());
    ++index;
  }
  const double t_end = std::max(run1.t.back(), run3.t.back());
  std::ostringstream settings;
  settings << "set xrange [0:" << FormatGnuplot(t_end)
           << "]\nset xlabel '{/:Italic t}' offset 0,0.4\n"
           << "set logscale y\nset format y '%g'\n"
           << LogTics(lo / 1.15, hi * 1.15) << "set yrange [" << FormatGnuplot(lo / 1.15) << ":"
           << FormatGnuplot(hi * 1.15) << "]\n"
           << "set ylabel '{/:Italic H}' offset 0.8,0\n"
           << "set key top right opaque box lc rgb '#cccccc'\n";
  const std::string plot =
      "plot 'payoff_gamma1.dat' using 1:2 with lines lw 1.5 lc rgb '#2c7bb6' title '{/:Italic γ} = "
      "1', \\\n"
      "     'payoff_gamma3.dat' using 1:2 with lines lw 2 dt (5,3) lc rgb '#d7191c' title "
      "'{/:Italic γ} = 3'";
  figure.script =
      GnuplotFigureScript("payoff",
                          "game payoff H(t) for gamma = 1 and 3, log axis (paper, Fig. H)",
                          settings.str(),
                          plot);
  return figure;
}

}  // namespace covgame::internal
