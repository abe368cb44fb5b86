// Eigenvalue-loci and Hessian-block figures (covgame/render/analysis_figures.h).
#include "covgame/render/analysis_figures.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "internal/number_format.h"

namespace covgame {
namespace fs = std::filesystem;

namespace {

using internal::FormatGnuplot;

// Agents orange, adversaries green, as in the run figures (a slightly
// different orange: #e66101 here, #e66100 there).
constexpr const char* kAgentColor = "#e66101";
constexpr const char* kAdversaryColor = "#1a9850";

// Sequential palette for gamma (viridis stops): monotone in lightness, so the
// order of gamma along a locus survives greyscale printing.
constexpr const char* kGammaPalette =
    "set palette defined (0 '#440154', 1 '#3b528b', 2 '#21918c', 3 '#5ec962', 4 '#fde725')\n";

// Pads [lo, hi] by 8% of its span on both sides (a degenerate span by 1).
std::pair<double, double> Padded(double lo, double hi) {
  const double pad = hi > lo ? 0.08 * (hi - lo) : 1.0;
  return {lo - pad, hi + pad};
}

// Colour-box ticks at 1, 2, 5 x 10^k inside [lo, hi] (a log colour axis
// labels only the decades by default, often a single tick).
std::string GammaTics(double lo, double hi) {
  std::string tics;
  for (int exponent = static_cast<int>(std::floor(std::log10(lo)));
       exponent <= static_cast<int>(std::ceil(std::log10(hi)));
       ++exponent) {
    for (double multiple : {1.0, 2.0, 5.0}) {
      const double tick = multiple * std::pow(10.0, exponent);
      if (tick >= lo * (1 - 1e-12) && tick <= hi * (1 + 1e-12))
        tics += (tics.empty() ? "" : ", ") + FormatGnuplot(tick);
    }
  }
  return tics.empty() ? "" : "set cbtics (" + tics + ")\nset mcbtics 10\n";
}

}  // namespace

GnuplotFigure EigenvalueLociFigure(const std::string& name,
                                   const std::vector<EigenvalueLociPoint>& loci,
                                   const std::vector<Bifurcation>& bifurcations,
                                   const LociFrame& frame) {
  if (loci.empty()) throw std::invalid_argument("EigenvalueLociFigure: no loci");
  for (const auto& range : {frame.re, frame.im}) {
    if (range && !(range->first < range->second && std::isfinite(range->first) &&
                   std::isfinite(range->second))) {
      throw std::invalid_argument("eigenvalue-loci range: need LO < HI, both finite");
    }
  }
  GnuplotFigure figure;
  figure.name = name;
  std::ostringstream data;
  data << "# gamma Re(lambda) Im(lambda): eigenvalues of J(gamma) = k_s diag(gamma I, I) D\n";
  double re_lo = 0.0, re_hi = 0.0, im_hi = 0.0;
  double scale = 0.0;  // S of the default frame (analysis_figures.h)
  for (const EigenvalueLociPoint& point : loci) {
    double rightmost = -std::numeric_limits<double>::infinity();
    for (Eigen::Index k = 0; k < point.eigenvalues.size(); ++k)
      rightmost = std::max(rightmost, point.eigenvalues[k].real());
    if (std::isfinite(rightmost)) scale = std::max(scale, std::abs(rightmost));
    for (Eigen::Index k = 0; k < point.eigenvalues.size(); ++k) {
      const std::complex<double> lambda = point.eigenvalues[k];
      data << FormatGnuplot(point.gamma) << ' ' << FormatGnuplot(lambda.real()) << ' '
           << FormatGnuplot(lambda.imag()) << '\n';
      re_lo = std::min(re_lo, lambda.real());
      re_hi = std::max(re_hi, lambda.real());
      im_hi = std::max(im_hi, std::abs(lambda.imag()));
    }
  }
  figure.data_files.emplace_back(name + ".dat", data.str());

  // Index 0: Hopf pairs (both +-omega), index 1: real crossings at the origin.
  std::ostringstream crossings;
  crossings << "# gamma Re Im: imaginary-axis crossings (index 0 Hopf pairs, index 1 real)\n";
  std::string hopf_gammas, real_gammas;
  for (const Bifurcation& b : bifurcations) {
    if (b.type != "hopf") continue;
    crossings << FormatGnuplot(b.gamma) << ' ' << FormatGnuplot(b.real_part) << ' '
              << FormatGnuplot(b.omega) << '\n'
              << FormatGnuplot(b.gamma) << ' ' << FormatGnuplot(b.real_part) << ' '
              << FormatGnuplot(-b.omega) << '\n';
    hopf_gammas +=
        (hopf_gammas.empty() ? "" : ", ") + FormatGnuplot(std::round(b.gamma * 1000.0) / 1000.0);
  }
  crossings << "NaN NaN NaN\n\n\n";
  for (const Bifurcation& b : bifurcations) {
    if (b.type == "hopf") continue;
    crossings << FormatGnuplot(b.gamma) << " 0 0\n";
    real_gammas +=
        (real_gammas.empty() ? "" : ", ") + FormatGnuplot(std::round(b.gamma * 1000.0) / 1000.0);
  }
  crossings << "NaN NaN NaN\n";
  figure.data_files.emplace_back(name + "_crossings.dat", crossings.str());

  scale = std::max({scale, im_hi, std::abs(re_hi)});
  for (const Bifurcation& b : bifurcations) scale = std::max(scale, std::abs(b.omega));
  auto [x_lo, x_hi] = Padded(re_lo, re_hi);
  double y_lo = im_hi > 0.0 ? -1.12 * im_hi : -1.0;
  double y_hi = -y_lo;
  std::size_t hidden = 0;  // points left of a default frame's left edge
  if (frame.re) {
    std::tie(x_lo, x_hi) = *frame.re;
  } else if (scale > 0.0 && re_hi - kLociFrameWidth * scale > x_lo) {
    x_lo = re_hi - kLociFrameWidth * scale;
    x_hi = re_hi + 0.08 * (re_hi - x_lo);  // Padded's margin, of the shown span
    for (const EigenvalueLociPoint& point : loci) {
      for (Eigen::Index k = 0; k < point.eigenvalues.size(); ++k)
        hidden += point.eigenvalues[k].real() < x_lo ? 1 : 0;
    }
  }
  if (frame.im) std::tie(y_lo, y_hi) = *frame.im;
  std::ostringstream settings;
  settings
      << "set xrange [" << FormatGnuplot(x_lo) << ":" << FormatGnuplot(x_hi) << "]\n"
      << "set yrange [" << FormatGnuplot(y_lo) << ":" << FormatGnuplot(y_hi) << "]\n"
      << "set xlabel 'Re {/:Italic λ}' offset 0,0.4\nset ylabel 'Im {/:Italic λ}' offset 0.8,0\n"
      << kGammaPalette << "set logscale cb\n"
      << "set cbrange [" << FormatGnuplot(loci.front().gamma) << ":"
      << FormatGnuplot(loci.back().gamma) << "]\n"
      << "set format cb '%g'\nset cblabel '{/:Italic γ}' offset -0.5,0\n"
      << GammaTics(loci.front().gamma, loci.back().gamma)
      << "set colorbox user origin graph 1.03, graph 0 size character 1.2, graph 1\n"
      << "set rmargin at screen 0.80\n"
      << "set arrow 1 from 0, graph 0 to 0, graph 1 nohead lc rgb '#555555' dt (6,4) lw 1\n"
      << "set key below samplen 1\n";
  if (hidden > 0) {
    settings << "set label 20 '← " << hidden << " points with Re {/:Italic λ} < "
             << FormatGnuplot(std::round(x_lo * 100.0) / 100.0)
             << " not shown (covgame plot --re-range)' at graph 0.02, graph 0.96 left font ',10'\n";
  }
  std::ostringstream plot;
  plot << "plot '" << name << ".dat' using 2:3:1 with points pt 7 ps 0.35 lc palette notitle, \\\n"
       << "     '" << name
       << "_crossings.dat' index 0 using 2:3 with points pt 6 ps 2.2 lw 1.5 lc rgb '#d7191c'"
       << " title '"
       << (hopf_gammas.empty() ? "no Hopf crossing" : "Hopf, {/:Italic γ} = " + hopf_gammas) << "'";
  if (!real_gammas.empty()) {
    plot << ", \\\n     '" << name
         << "_crossings.dat' index 1 using 2:3 with points pt 4 ps 2.2 lw 1.5"
         << " lc rgb 'black' title 'real, {/:Italic γ} = " << real_gammas << "'";
  }
  figure.script = GnuplotFigureScript(name,
                                      "eigenvalue loci of the Jacobian in the complex plane as "
                                      "gamma varies (paper, Fig. Eigenvalues)",
                                      settings.str(),
                                      plot.str());
  return figure;
}

GnuplotFigure HessianBlocksFigure(const std::string& name,
                                  const std::vector<HessianBlockSeries>& series) {
  if (series.empty()) throw std::invalid_argument("HessianBlocksFigure: no series");
  GnuplotFigure figure;
  figure.name = name;
  std::ostringstream data;
  data << "# index eigenvalue: per series, block 2s = H_pp, block 2s+1 = H_ss (ascending)\n";
  int max_count = 1;
  for (const HessianBlockSeries& s : series) {
    data << "# " << s.label << "\n";
    for (const Eigen::VectorXd* block : {&s.pp_eigenvalues, &s.ss_eigenvalues}) {
      for (Eigen::Index k = 0; k < block->size(); ++k)
        data << k + 1 << ' ' << FormatGnuplot((*block)[k]) << '\n';
      max_count = std::max(max_count, static_cast<int>(block->size()));
      data << "NaN NaN\n\n\n";
    }
  }
  figure.data_files.emplace_back(name + ".dat", data.str());

  std::ostringstream settings;
  settings << "set xrange [0.5:" << max_count + 0.5 << "]\nset xtics 1\n"
           << "set xlabel 'eigenvalue index (ascending)' offset 0,0.4\n"
           << "set ylabel 'eigenvalue of Hessian block' offset 0.8,0\n"
           << "set offsets 0, 0, graph 0.08, graph 0.08\n"
           << "set key outside top center horizontal maxcols 2 samplen 1 width -2\n";
  std::ostringstream plot;
  plot << "plot 0 with lines lc rgb '#555555' dt (6,4) lw 1 notitle";
  const int point_types[][2] = {
      {9, 7}, {8, 6}, {11, 5}, {10, 4}};  // (H_pp, H_ss): filled, then open
  for (size_t s = 0; s < series.size(); ++s) {
    const int* pt = point_types[s % 4];
    const double shift = series.size() > 1 ? -0.12 + 0.24 * static_cast<double>(s) /
                                                         static_cast<double>(series.size() - 1)
                                           : 0.0;
    plot << ", \\\n     '" << name << ".dat' index " << 2 * s << " using ($1+"
         << FormatGnuplot(shift) << "):2 with points pt " << pt[0] << " ps 2 lc rgb '"
         << kAgentColor << "' title '" << series[s].label << ": {/:Italic H}_{pp}'"
         << ", \\\n     '" << name << ".dat' index " << 2 * s + 1 << " using ($1+"
         << FormatGnuplot(shift) << "):2 with points pt " << pt[1] << " ps 1.8 lc rgb '"
         << kAdversaryColor << "' title '" << series[s].label << ": {/:Italic H}_{ss}'";
  }
  figure.script = GnuplotFigureScript(
      name,
      "eigenvalues of the Hessian blocks H_pp and H_ss (local Nash: H_pp > 0 and H_ss < 0)",
      settings.str(),
      plot.str());
  return figure;
}

std::vector<GnuplotFigure> OutputDirectoryFigures(const fs::path& dir, const PlotOptions& options) {
  const bool has_analysis = IsAnalysisDir(dir);
  const bool has_run = fs::exists(dir / "trajectory.csv") || !has_analysis;
  std::vector<GnuplotFigure> figures;
  if (has_run) figures = RunFigures(LoadRunDir(dir), options);
  if (has_analysis) {
    for (GnuplotFigure& figure :
         AnalysisFigures(LoadAnalysisDir(dir), LociFrame{options.loci_re, options.loci_im}))
      figures.push_back(std::move(figure));
  }
  return figures;
}

std::vector<GnuplotFigure> AnalysisFigures(const AnalysisData& analysis, const LociFrame& frame) {
  const std::string verdict = analysis.nash == "local_nash" ? "local Nash"
                              : analysis.nash == "not_nash" ? "not Nash"
                                                            : "degenerate";
  return {EigenvalueLociFigure("eigenvalue_loci", analysis.loci, analysis.bifurcations, frame),
          HessianBlocksFigure("hessian_blocks",
                              {{verdict, analysis.pp_eigenvalues, analysis.ss_eigenvalues}})};
}

}  // namespace covgame
