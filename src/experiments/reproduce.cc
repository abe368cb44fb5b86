// `covgame reproduce`: Section 5 figures and the claims table of Sections 4
// and 5 (covgame/experiments/reproduce.h).
//
// Every number on the "paper" side of a row is a literal copied from the
// paper (named kPaper...); every number on the "covgame" side is computed
// below from the example scenarios and the library.
#include "covgame/experiments/reproduce.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <iostream>
#include <numeric>
#include <optional>
#include <sstream>

#include "covgame/analysis/pipeline.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/game/game.h"
#include "covgame/game/reduced_game.h"
#include "covgame/io/run_directory.h"
#include "covgame/io/scenario.h"
#include "covgame/render/analysis_figures.h"
#include "covgame/render/figures.h"

namespace covgame {
namespace fs = std::filesystem;

namespace {

// ---- the paper's claims (the only literals compared against) ------------

constexpr double kPaperEpsilonCritical = 1.37;  // Sec. 4.1, remark: "epsilon_c ~ 1.37"
constexpr double kPaperHssLimit = 2.0;          // Sec. 4.1, remark: H_ss -> 2 as eps -> inf
constexpr double kPaperDcsDp = -2.0;            // Sec. 4.1: dc^s/dp = -2 at the midpoint
constexpr double kPaperPayoffGamma3 = 1900.0;   // Sec. 5.1: "approximately 1900"
constexpr double kPaperEigenGamma = 1.2;        // Sec. 5.1: fixed point computed at gamma = 1.2
// Sec. 5.2, sigma = 20 and sigma = 60 converged positions.
const Points kPaperAgents20 = {Vec2(54.1, 71.2), Vec2(80.8, 95.2), Vec2(88.2, 60.1)};
const Points kPaperAgents60 = {Vec2(38.9, 54.9), Vec2(75.0, 119.1), Vec2(111.1, 54.9)};
const Vec2 kPaperAdversary = Vec2(74.3, 75.5);  // printed for both sigma

// ---- agreement thresholds ------------------------------------------------

// Positions are printed with one decimal: rounding alone moves them by up to
// 0.05 per coordinate (0.071 in norm). One unit of the last printed digit,
// 0.1, adds a margin for the paper's unstated stopping tolerance.
constexpr double kPositionTolerance = 0.1;
// "epsilon_c ~ 1.37": two decimals, so rounding allows 0.005.
constexpr double kEpsilonTolerance = 0.005;
// "approximately 1900": two significant figures, i.e. [1850, 1950).
constexpr double kPayoffHalfWidth = 50.0;
// Closed-form identities computed two ways agree to rounding of the
// moments (relative 1e-14, reduced_game.h); 1e-10 leaves four digits.
constexpr double kIdentityTolerance = 1e-10;
// "near the critical value": the paper names no number; we accept a first
// crossing below 1.2 and within 20% of it.
constexpr double kNearFraction = 0.2;
// Field max-norm below which a run is at a fixed configuration (the
// scenarios' converge_tol is 1e-9; 1e-6 accepts any converged run).
constexpr double kFixedFieldTolerance = 1e-6;
// Horizon for the gamma = 3 run (converges at t ~ 730 with converge_tol 1e-9).
constexpr double kGamma3TEnd = 3000.0;

// ---- formatting ------------------------------------------------------------

std::string Fmt(double value, int digits = 4) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
  return buffer;
}

std::string Fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

std::string Point(const Vec2& q, int decimals = 2) {
  return "(" + Fixed(q.x(), decimals) + ", " + Fixed(q.y(), decimals) + ")";
}

std::string PointList(const Points& points, int decimals = 2) {
  std::string out;
  for (size_t k = 0; k < points.size(); ++k) out += (k ? ", " : "") + Point(points[k], decimals);
  return out;
}

// ---- helpers ---------------------------------------------------------------

void Progress(const ReproduceOptions& options, const std::string& stage) {
  if (options.progress) std::cerr << "covgame reproduce: " << stage << std::endl;
}

Scenario LoadExample(const ReproduceOptions& options, const std::string& file) {
  const fs::path path = options.examples_dir / file;
  if (!fs::exists(path)) {
    throw ScenarioError(path.string() +
                        ": example scenario not found; run from the repository root or pass "
                        "--examples DIR");
  }
  return LoadScenario(path.string());
}

RunData ToRunData(const Scenario& scenario, const SimulationResult& result) {
  RunData run{.run_dir = {},
              .status = ToString(result.status),
              .reason = result.reason,
              .params = scenario.params,
              .t = {},
              .H = {},
              .lyapunov_ratio = {},
              .states = {}};
  for (const TrajectorySample& sample : result.samples) {
    run.t.push_back(sample.t);
    run.H.push_back(sample.H);
    run.lyapunov_ratio.push_back(sample.lyapunov_ratio);
    run.states.push_back(
        GameState::Unflatten(sample.x, scenario.initial.M(), scenario.initial.N()));
  }
  return run;
}

double MaxNorm(const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

// The largest distance between paper[k] and ours[perm[k]] minimised over the
// permutations (the paper does not say which agent is which).
double MatchedMaxDistance(const Points& paper, const Points& ours) {
  std::vector<int> perm(ours.size());
  std::iota(perm.begin(), perm.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double worst = 0.0;
    for (size_t k = 0; k < paper.size(); ++k)
      worst = std::max(worst, (paper[k] - ours[static_cast<size_t>(perm[k])]).norm());
    best = std::min(best, worst);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

// Ours reordered to match the paper's order (for printing side by side).
Points MatchedOrder(const Points& paper, const Points& ours) {
  std::vector<int> perm(ours.size()), best_perm;
  std::iota(perm.begin(), perm.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double worst = 0.0;
    for (size_t k = 0; k < paper.size(); ++k)
      worst = std::max(worst, (paper[k] - ours[static_cast<size_t>(perm[k])]).norm());
    if (worst < best) best = worst, best_perm = perm;
  } while (std::next_permutation(perm.begin(), perm.end()));
  Points out;
  for (int k : best_perm) out.push_back(ours[static_cast<size_t>(k)]);
  return out;
}

// "positive definite", "negative definite", "indefinite", "positive
// semi-definite", ... from ascending eigenvalues with a zero tolerance.
std::string Definiteness(const Eigen::VectorXd& eigenvalues, double tolerance) {
  const double lo = eigenvalues.minCoeff();
  const double hi = eigenvalues.maxCoeff();
  if (lo > tolerance) return "positive definite";
  if (hi < -tolerance) return "negative definite";
  if (lo < -tolerance && hi > tolerance) return "indefinite";
  if (lo >= -tolerance) return "positive semi-definite";
  return "negative semi-definite";
}

std::string EigenRange(const Eigen::VectorXd& eigenvalues) {
  return "eig in [" + Fmt(eigenvalues.minCoeff()) + ", " + Fmt(eigenvalues.maxCoeff()) + "]";
}

// Residual of the paper's printed state under our game: max |c^p_i - p_i|
// and max |c^s_j - s_j|. Rounding to one decimal moves these by ~0.05.
std::pair<double, double> PrintedStateResidual(const GameParameters& params,
                                               const GameState& printed) {
  const GameEvaluation evaluation = EvaluateGame(params, printed);
  double agents = 0.0, adversaries = 0.0;
  for (int i = 0; i < printed.M(); ++i)
    agents = std::max(
        agents,
        (evaluation.centroid_p[static_cast<size_t>(i)] - printed.p[static_cast<size_t>(i)]).norm());
  for (int j = 0; j < printed.N(); ++j)
    adversaries = std::max(
        adversaries,
        (evaluation.centroid_s[static_cast<size_t>(j)] - printed.s[static_cast<size_t>(j)]).norm());
  return {agents, adversaries};
}

// Renames a figure built for one name (data files "NAME_*.dat" / "NAME.dat",
// images "NAME.png" / "NAME.svg") to another, so two runs' figures can share
// a directory.
GnuplotFigure Renamed(GnuplotFigure figure, const std::string& new_name) {
  const std::string old_name = figure.name;
  auto replace_all = [](std::string text, const std::string& from, const std::string& to) {
    for (size_t at = text.find(from); at != std::string::npos;
         at = text.find(from, at + to.size())) {
      text.replace(at, from.size(), to);
    }
    return text;
  };
  for (const char* suffix : {"_", ".png", ".svg", ".gp", ".dat"}) {
    figure.script = replace_all(figure.script, old_name + suffix, new_name + suffix);
  }
  for (auto& [file_name, contents] : figure.data_files) {
    if (file_name.rfind(old_name, 0) == 0) file_name = new_name + file_name.substr(old_name.size());
  }
  figure.name = new_name;
  return figure;
}

// Adds a title line just before the first terminal of a house-style script.
GnuplotFigure Titled(GnuplotFigure figure, const std::string& title) {
  const std::string marker = "set terminal pngcairo";
  const size_t at = figure.script.find(marker);
  if (at == std::string::npos) throw std::logic_error("Titled: not a GnuplotFigureScript script");
  figure.script.insert(at, "set title \"" + title + "\" offset 0,-0.6\n");
  return figure;
}

// The trajectory figure of a run, under a new name and with a title.
GnuplotFigure TrajectoryFigureOf(const RunData& run,
                                 const std::string& name,
                                 const std::string& title) {
  PlotOptions options;
  options.max_distance_samples = 2;  // only the trajectories figure is kept
  for (GnuplotFigure& figure : RunFigures(run, options)) {
    if (figure.name == "trajectories") return Titled(Renamed(std::move(figure), name), title);
  }
  throw std::logic_error("RunFigures returned no trajectories figure");
}

std::string Num17(double value) {
  if (!std::isfinite(value)) return "NaN";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", value);
  return buffer;
}

// Distance figure for both gamma: max over agents of |c^p_i - p_i| and max over
// adversaries of |c^s_j - s_j| (log axis: the gamma = 3 run falls by decades).
GnuplotFigure DistanceFigureBoth(const RunData& run1, const RunData& run3) {
  GnuplotFigure figure;
  figure.name = "distance";
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  int index = 0;
  for (const RunData* run : {&run1, &run3}) {
    const CentroidDistances d = ComputeCentroidDistances(*run, 1500);
    std::ostringstream data;
    data << "# t max_i |c^p_i-p_i| max_j |c^s_j-s_j|\n";
    for (size_t k = 0; k < d.t.size(); ++k) {
      double a = 0.0, s = 0.0;
      for (const auto& series : d.agent) a = std::max(a, series[k]);
      for (const auto& series : d.adversary) s = std::max(s, series[k]);
      data << Num17(d.t[k]) << ' ' << (a > 0.0 ? Num17(a) : "NaN") << ' '
           << (s > 0.0 ? Num17(s) : "NaN") << '\n';
      for (double v : {a, s}) {
        if (v > 0.0) lo = std::min(lo, v), hi = std::max(hi, v);
      }
    }
    figure.data_files.emplace_back("distance_gamma" + std::to_string(index == 0 ? 1 : 3) + ".dat",
                                   data.str());
    ++index;
  }
  const double t_end = std::max(run1.t.back(), run3.t.back());
  std::ostringstream settings;
  settings << "set xrange [0:" << Num17(t_end) << "]\nset xlabel '{/:Italic t}' offset 0,0.4\n"
           << "set logscale y\nset format y '10^{%T}'\n"
           << "set yrange [" << Num17(std::max(lo, hi * 1e-14) / 2.0) << ":" << Num17(hi * 20.0)
           << "]\n"
           << "set ylabel 'distance to centroid' offset 0.8,0\n"
           << "set key bottom left opaque box lc rgb '#cccccc' samplen 1.5 font ',17'\n";
  std::ostringstream plot;
  plot << "plot 'distance_gamma1.dat' using 1:2 with lines lw 1.5 lc rgb '#e66101' title 'max_i "
          "‖{/:Italic c}@^p_i−{/:Italic p}_i‖, {/:Italic γ}=1', \\\n"
       << "     'distance_gamma1.dat' using 1:3 with lines lw 1.5 dt (5,3) lc rgb '#1a9850' title "
          "'max_j ‖{/:Italic c}@^s_j−{/:Italic s}_j‖, {/:Italic γ}=1', \\\n"
       << "     'distance_gamma3.dat' using 1:2 with lines lw 2 lc rgb '#7f2704' title 'max_i "
          "‖{/:Italic c}@^p_i−{/:Italic p}_i‖, {/:Italic γ}=3', \\\n"
       << "     'distance_gamma3.dat' using 1:3 with lines lw 2 dt (5,3) lc rgb '#00441b' title "
          "'max_j ‖{/:Italic c}@^s_j−{/:Italic s}_j‖, {/:Italic γ}=3'";
  figure.script =
      GnuplotFigureScript("distance",
                          "distances to the centroids for gamma = 1 and 3 (paper, Fig. distance)",
                          settings.str(),
                          plot.str());
  return figure;
}

// Labelled log-axis ticks at 1, 2, 3, 5, 7 x 10^k in [lo, hi] (H spans less
// than a decade, where gnuplot's default log ticks carry no label).
std::string LogTics(double lo, double hi) {
  std::string tics;
  for (int e = static_cast<int>(std::floor(std::log10(lo)));
       e <= static_cast<int>(std::ceil(std::log10(hi)));
       ++e) {
    for (double multiple : {1.0, 2.0, 3.0, 5.0, 7.0}) {
      const double tick = multiple * std::pow(10.0, e);
      if (tick >= lo && tick <= hi) tics += (tics.empty() ? "" : ", ") + Num17(tick);
    }
  }
  return tics.empty() ? "" : "set ytics (" + tics + ")\nset mytics 10\n";
}

// Payoff H(t) for both gamma on one log axis (paper, Fig. H).
GnuplotFigure PayoffFigureBoth(const RunData& run1, const RunData& run3) {
  GnuplotFigure figure;
  figure.name = "payoff";
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  int index = 0;
  for (const RunData* run : {&run1, &run3}) {
    std::ostringstream data;
    data << "# t H\n";
    for (int k = 0; k < run->size(); ++k) {
      const double h = run->H[static_cast<size_t>(k)];
      data << Num17(run->t[static_cast<size_t>(k)]) << ' ' << Num17(h) << '\n';
      if (h > 0.0) lo = std::min(lo, h), hi = std::max(hi, h);
    }
    figure.data_files.emplace_back("payoff_gamma" + std::to_string(index == 0 ? 1 : 3) + ".dat",
                                   data.str());
    ++index;
  }
  const double t_end = std::max(run1.t.back(), run3.t.back());
  std::ostringstream settings;
  settings << "set xrange [0:" << Num17(t_end) << "]\nset xlabel '{/:Italic t}' offset 0,0.4\n"
           << "set logscale y\nset format y '%g'\n"
           << LogTics(lo / 1.15, hi * 1.15) << "set yrange [" << Num17(lo / 1.15) << ":"
           << Num17(hi * 1.15) << "]\n"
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

// Peak-to-peak range of H over the samples with t in [t0, t1].
double HRange(const SimulationResult& result, double t0, double t1) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const TrajectorySample& sample : result.samples) {
    if (sample.t < t0 || sample.t > t1) continue;
    lo = std::min(lo, sample.H), hi = std::max(hi, sample.H);
  }
  return hi >= lo ? hi - lo : 0.0;
}

ClaimRow Row(std::string id,
             std::string section,
             std::string claim,
             std::string paper,
             std::string covgame,
             std::string criterion,
             bool agrees,
             std::string note = "") {
  return ClaimRow{std::move(id),
                  std::move(section),
                  std::move(claim),
                  std::move(paper),
                  std::move(covgame),
                  std::move(criterion),
                  agrees,
                  std::move(note)};
}

// ---- Section 4: the reduced 1-D game (closed forms) ----------------------

void ReducedGameRows(std::vector<ClaimRow>& rows) {
  const double epsilon_c = EpsilonCritical();
  rows.push_back(Row("epsilon_c",
                     "4.1",
                     "ε_c, the positive root of H_ss(ε) = μ4 − μ2",
                     "≈ 1.37",
                     Fixed(epsilon_c, 6),
                     "|Δ| ≤ 0.005 (two printed decimals)",
                     std::abs(epsilon_c - kPaperEpsilonCritical) <= kEpsilonTolerance));

  // H_ss < 0 on (0, eps_c), > 0 beyond; decreasing on (0,1), increasing after.
  int sign_violations = 0, monotone_violations = 0;
  double previous = MidpointHessianSS(0.01);
  for (double epsilon = 0.02; epsilon <= 8.0; epsilon += 0.01) {
    const double hss = MidpointHessianSS(epsilon);
    if ((epsilon < epsilon_c) != (hss < 0.0) && std::abs(epsilon - epsilon_c) > 0.01)
      ++sign_violations;
    if ((epsilon < 1.0 && hss > previous) || (epsilon > 1.0 + 0.01 && hss < previous))
      ++monotone_violations;
    previous = hss;
  }
  rows.push_back(Row("hss_shape",
                     "4.1",
                     "H_ss(ε) decreases on (0,1), increases on (1,∞); H_ss < 0 iff ε < ε_c",
                     "holds",
                     std::to_string(sign_violations + monotone_violations) +
                         " violations on ε ∈ [0.02, 8], step 0.01",
                     "0 violations",
                     sign_violations + monotone_violations == 0));
  const double hss_far = MidpointHessianSS(30.0);
  rows.push_back(Row("hss_limit",
                     "4.1",
                     "H_ss(ε) → 2 as ε → ∞",
                     "2",
                     Fmt(hss_far, 15) + " at ε = 30",
                     "|Δ| ≤ 1e-10",
                     std::abs(hss_far - kPaperHssLimit) <= kIdentityTolerance));

  // Midpoint Hessian (eq. HessianH2) against the exact Hessian at (p, s) = midpoint.
  const double a = 0.0, b = 150.0;
  double hessian_error = 0.0, dcs_dp_error = 0.0;
  for (double epsilon : {0.5, 1.0, 1.37, 2.0, 4.0}) {
    const double sigma = (b - a) / (2.0 * epsilon);
    const ReducedGameMidpoint mid = AnalyzeReducedGame(a, b, sigma, 1.0, 1.0);
    const ReducedGameEvaluation exact =
        EvaluateReducedGame(a, b, sigma, 1.0, 1.0, 0.5 * (a + b), 0.5 * (a + b));
    Eigen::Matrix2d paper_form;
    paper_form << 2.0 * mid.mu0, -2.0 * mid.mu2, -2.0 * mid.mu2, mid.mu4 - mid.mu2;
    hessian_error = std::max(hessian_error, (exact.hessian - paper_form).cwiseAbs().maxCoeff());
    dcs_dp_error = std::max(dcs_dp_error, std::abs(exact.dcs_dp - kPaperDcsDp));
  }
  rows.push_back(Row(
      "midpoint_hessian",
      "4.1",
      "∇²H at the midpoint = [[2μ0, −2μ2], [−2μ2, μ4−μ2]] (eq. HessianH2)",
      "exact",
      "max entry error " + Fmt(hessian_error, 3) + " vs the exact Hessian, ε ∈ {0.5,1,1.37,2,4}",
      "≤ 1e-10",
      hessian_error <= kIdentityTolerance));
  rows.push_back(Row("dcs_dp",
                     "4.1",
                     "∂c^s/∂p at the midpoint",
                     "−2",
                     "max |Δ| = " + Fmt(dcs_dp_error, 3),
                     "≤ 1e-10",
                     dcs_dp_error <= kIdentityTolerance));

  // det Hessian: negative (saddle) - true; bound det <= -mu0 (1 + eps^2) - false.
  int det_positive = 0, bound_holds = 0, grid = 0;
  double det_at_1 = 0.0, bound_at_1 = 0.0;
  for (double epsilon = 0.05; epsilon <= 10.0 + 1e-9; epsilon += 0.05) {
    const ReducedGameMidpoint mid = AnalyzeReducedGame(-epsilon, epsilon, 1.0, 1.0, 1.0);
    const double bound = -mid.mu0 * (1.0 + epsilon * epsilon);
    ++grid;
    if (!(mid.det_hessian < 0.0)) ++det_positive;
    if (mid.det_hessian <= bound) ++bound_holds;
    if (std::abs(epsilon - 1.0) < 1e-9) det_at_1 = mid.det_hessian, bound_at_1 = bound;
  }
  rows.push_back(Row("det_hessian_sign",
                     "4.1",
                     "det ∇²H < 0 at the midpoint (a saddle)",
                     "< 0 for all ε > 0",
                     std::to_string(grid - det_positive) + "/" + std::to_string(grid) +
                         " of ε ∈ [0.05, 10] negative",
                     "all negative",
                     det_positive == 0));
  rows.push_back(Row(
      "det_hessian_bound",
      "4.1",
      "det ∇²H ≤ −μ0(1 + ε²)",
      "holds for all ε",
      "holds at " + std::to_string(bound_holds) + "/" + std::to_string(grid) +
          " of ε ∈ [0.05, 10]; at ε = 1: det = " + Fmt(det_at_1) + ", bound = " + Fmt(bound_at_1),
      "holds everywhere",
      bound_holds == grid,
      "The bound is false: the inequalities (eq. ieq) bound μ4 and μ2 from above, but det contains "
      "−4μ2², "
      "so substituting upper bounds does not give an upper bound of det. det = −4εψ(ε)(ε²μ0 − 2μ2) "
      "∈ (−1.1, 0) → 0 "
      "while the bound → −∞ (docs/derivations.md). The conclusion det < 0 (previous row) holds."));

  // Local Nash iff eps < eps_c.
  const ReducedGameMidpoint below =
      AnalyzeReducedGame(-0.95 * epsilon_c, 0.95 * epsilon_c, 1.0, 1.0, 1.0);
  const ReducedGameMidpoint above =
      AnalyzeReducedGame(-1.05 * epsilon_c, 1.05 * epsilon_c, 1.0, 1.0, 1.0);
  rows.push_back(Row("reduced_nash",
                     "4.1",
                     "midpoint is a local Nash equilibrium iff μ4 < μ2 (ε < ε_c)",
                     "Nash below ε_c, not above",
                     std::string("ε = 0.95ε_c: ") + (below.local_nash ? "Nash" : "not Nash") +
                         "; ε = 1.05ε_c: " + (above.local_nash ? "Nash" : "not Nash"),
                     "Nash, not Nash",
                     below.local_nash && !above.local_nash));

  // Hopf at gamma = mu4/mu2 - 1: compare with the gamma where the exact
  // Jacobian (EvaluateReducedGame, from the variance of phi-hat) has zero trace.
  const double epsilon_hopf = 2.0;
  const double sigma = (b - a) / (2.0 * epsilon_hopf);
  const ReducedGameMidpoint mid = AnalyzeReducedGame(a, b, sigma, 1.0, 1.0);
  const ReducedGameEvaluation exact = EvaluateReducedGame(a, b, sigma, 1.0, 1.0, 75.0, 75.0);
  const double gamma_trace_zero = exact.dcs_ds - 1.0;  // tr J = k_s (dcs_ds - 1) - k_p = 0
  const double gamma_formula = mid.mu4 / mid.mu2 - 1.0;
  const ReducedGameEvaluation at_hopf =
      EvaluateReducedGame(a, b, sigma, gamma_trace_zero, 1.0, 75.0, 75.0);
  const Eigen::Vector2cd lambda = at_hopf.jacobian.eigenvalues();
  rows.push_back(Row(
      "hopf_ratio",
      "4.2",
      "Hopf at γ = μ4/μ2 − 1 (ε > ε_c), eigenvalues ±iω there",
      "γ_H = μ4/μ2 − 1 = " + Fixed(gamma_formula, 6) + " at ε = 2",
      "tr J = 0 at γ = " + Fixed(gamma_trace_zero, 6) + "; λ = " + Fmt(lambda[0].real(), 2) +
          " ± " + Fmt(std::abs(lambda[0].imag()), 6) + "i",
      "|Δγ| ≤ 1e-10, |Re λ| ≤ 1e-10, Im λ ≠ 0",
      std::abs(gamma_trace_zero - gamma_formula) <= kIdentityTolerance &&
          std::abs(lambda[0].real()) <= kIdentityTolerance && std::abs(lambda[0].imag()) > 0.0,
      "γ_H formula (μ-moments) and the exact Jacobian (variance of φ̂) are independent routes."));
  const double gamma_typo = mid.mu4 / mid.mu0 - 1.0;
  rows.push_back(Row("hopf_typo",
                     "4.2",
                     "proof substitutes γ = μ4/μ0 − 1 and gets purely imaginary λ",
                     "tr J = 0 at μ4/μ0 − 1",
                     "tr J = " + Fmt(1.0 * (mid.gamma_hopf - gamma_typo)) +
                         " at γ = μ4/μ0 − 1 = " + Fmt(gamma_typo) + " (ε = 2)",
                     "tr J = 0",
                     std::abs(mid.gamma_hopf - gamma_typo) <= kIdentityTolerance,
                     "Typo in the proof: the proposition and eq. trJ give μ4/μ2 − 1, which is what "
                     "covgame uses (docs/derivations.md)."));

  // det J > 0 for all eps > 0, and eq. detJ against the exact Jacobian.
  int det_j_bad = 0;
  double det_j_error = 0.0;
  for (double epsilon = 0.1; epsilon <= 8.0 + 1e-9; epsilon += 0.1) {
    const double s_eps = 1.0;
    const ReducedGameMidpoint m = AnalyzeReducedGame(-epsilon, epsilon, s_eps, 1.5, 1.0);
    const ReducedGameEvaluation e =
        EvaluateReducedGame(-epsilon, epsilon, s_eps, 1.5, 1.0, 0.0, 0.0);
    if (!(m.det > 0.0)) ++det_j_bad;
    if (epsilon > 3.0)
      continue;  // beyond, det J ~ exp(-eps^2/2) cancels in the exact 2x2 determinant
    const double formula = 1.5 * (1.0 + 2.0 * m.mu2 / m.mu0 - m.mu4 / m.mu2);
    det_j_error =
        std::max(det_j_error, std::abs(e.jacobian.determinant() - formula) / std::abs(formula));
  }
  rows.push_back(
      Row("det_j",
          "4.2",
          "det J = γ k_s²(1 + 2μ2/μ0 − μ4/μ2) > 0 for all ε > 0 (eqs. detJ, detJrewrite)",
          "> 0",
          std::to_string(det_j_bad) +
              " non-positive on ε ∈ [0.1, 8]; eq. detJ vs exact det(J), ε ≤ 3: max rel. error " +
              Fmt(det_j_error, 2),
          "0 non-positive; rel. error ≤ 1e-10 for ε ≤ 3 (for larger ε det J ~ e^{−ε²/2} and det of "
          "the exact J cancels)",
          det_j_bad == 0 && det_j_error <= kIdentityTolerance));

  // mu4 < mu2: stable for every gamma > 0; mu4 > mu2: unstable below gamma_H.
  int unstable_small_eps = 0;
  const double eps_small = 0.8 * epsilon_c;
  for (double gamma = 0.01; gamma <= 100.0; gamma *= 1.1) {
    const ReducedGameMidpoint m = AnalyzeReducedGame(-eps_small, eps_small, 1.0, gamma, 1.0);
    if (!(m.trace < 0.0 && m.det > 0.0)) ++unstable_small_eps;
  }
  const ReducedGameMidpoint just_below =
      AnalyzeReducedGame(a, b, sigma, 0.95 * mid.gamma_hopf, 1.0);
  const ReducedGameMidpoint just_above =
      AnalyzeReducedGame(a, b, sigma, 1.05 * mid.gamma_hopf, 1.0);
  rows.push_back(
      Row("reduced_stability",
          "4.2",
          "μ4 < μ2: stable for all γ > 0; μ4 > μ2: oscillatory instability for γ < μ4/μ2 − 1",
          "stable / unstable below γ_H",
          std::to_string(unstable_small_eps) +
              " unstable γ ∈ [0.01, 100] at ε = 0.8ε_c; ε = 2: tr J = " + Fmt(just_below.trace, 3) +
              " at 0.95γ_H, " + Fmt(just_above.trace, 3) + " at 1.05γ_H",
          "0 unstable; tr J > 0 below γ_H, < 0 above (det J > 0)",
          unstable_small_eps == 0 && just_below.trace > 0.0 && just_above.trace < 0.0,
          "Linear stability of the midpoint; the limit cycle itself is not integrated here."));
}

}  // namespace

std::string ReportMarkdown(const std::vector<ClaimRow>& rows, double seconds) {
  auto cell = [](std::string text) {
    for (size_t at = text.find('|'); at != std::string::npos; at = text.find('|', at + 2))
      text.replace(at, 1, "\\|");
    return text;
  };
  int agree = 0;
  for (const ClaimRow& row : rows) agree += row.agrees ? 1 : 0;
  std::ostringstream md;
  md << "# covgame reproduce: the paper's numeric claims (Sections 4 and 5)\n\n"
     << "Generated by `covgame reproduce` in " << Fixed(seconds, 1) << " s. " << agree << " of "
     << rows.size()
     << " claims agree. Paper values are copied from the paper; covgame values are computed by "
        "this run "
     << "(scenarios in examples/paper_*.toml, whose comments state what the paper leaves open).\n\n"
     << "| # | § | Claim | Paper | covgame | Agreement criterion | Verdict | Reason / notes |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  for (size_t k = 0; k < rows.size(); ++k) {
    const ClaimRow& row = rows[k];
    md << "| " << k + 1 << " | " << row.section << " | " << cell(row.claim) << " | "
       << cell(row.paper) << " | " << cell(row.covgame) << " | " << cell(row.criterion) << " | "
       << (row.agrees ? "agrees" : "**differs**") << " | " << cell(row.note) << " |\n";
  }
  return md.str();
}

ReproduceResult Reproduce(const ReproduceOptions& options) {
  const auto start_time = std::chrono::steady_clock::now();
  ReproduceResult result;
  std::vector<ClaimRow>& rows = result.rows;

  Progress(options, "Section 4: reduced game (closed forms)");
  ReducedGameRows(rows);

  // ---- Section 5.1: 3 v 3, gamma = 1 and gamma = 3 ----
  Progress(options, "Section 5.1: simulating 3v3 at gamma = 1 and 3");
  const Scenario g1 = LoadExample(options, "paper_3v3_gamma1.toml");
  const Scenario g3 = LoadExample(options, "paper_3v3_gamma3.toml");
  SimulationOptions sim1 = g1.simulation;
  sim1.detect_cycles = true;  // stop once the limit cycle is confirmed
  const SimulationResult run1 = Simulate(g1.params, g1.initial, sim1);
  // The example's t_end = 300 stops the gamma = 3 run at ||f|| ~ 1e-3; the
  // slowest mode decays over ~100 time units, so the claim "converges" is
  // tested on a run allowed up to kGamma3TEnd (it stops at convergence).
  SimulationOptions sim3 = g3.simulation;
  sim3.t_end = std::max(sim3.t_end, kGamma3TEnd);
  const SimulationResult run3 = Simulate(g3.params, g3.initial, sim3);
  const double gamma1 = g1.params.k_p / g1.params.k_s;
  const double gamma3 = g3.params.k_p / g3.params.k_s;

  {
    const bool periodic = run1.status == SimulationStatus::kPeriodic && run1.cycle.has_value();
    std::string value =
        std::string("status ") + ToString(run1.status) + " at t = " + Fmt(run1.t_final);
    if (periodic) {
      value += ", period T = " + Fmt(run1.cycle->period) + " (" +
               std::to_string(run1.cycle->multiplicity) + " section crossings), H ∈ [" +
               Fmt(run1.cycle->H_min) + ", " + Fmt(run1.cycle->H_max) + "]";
    }
    rows.push_back(Row("gamma1_cycle",
                       "5.1",
                       "γ = " + Fmt(gamma1) + ": periodic chase-evasion (limit cycle)",
                       "limit cycle",
                       value,
                       "status periodic (return map converged, periodic.h)",
                       periodic,
                       "σ is not stated in the paper; the scenarios use σ = 20 "
                       "(examples/paper_3v3_gamma1.toml)."));
    const double range_late = HRange(run1, 0.5 * run1.t_final, run1.t_final);
    rows.push_back(Row("gamma1_H_fluctuates",
                       "5.1",
                       "γ = 1: H fluctuates (chase-evade)",
                       "fluctuating",
                       "peak-to-peak H over the second half: " + Fmt(range_late),
                       "> 1% of H",
                       !run1.samples.empty() && range_late > 0.01 * run1.samples.back().H));
  }
  double final_field3 = std::numeric_limits<double>::infinity();
  double final_H3 = 0.0;
  {
    const GameEvaluation final_eval = EvaluateGame(g3.params, run3.final_state);
    final_field3 = MaxNorm(GameField(g3.params, run3.final_state));
    final_H3 = final_eval.H;
    rows.push_back(Row("gamma3_fixed",
                       "5.1",
                       "γ = " + Fmt(gamma3) + ": converges to a fixed configuration; distances → 0",
                       "fixed configuration",
                       std::string("status ") + ToString(run3.status) +
                           " at t = " + Fmt(run3.t_final) + ", ‖f‖∞ = " + Fmt(final_field3, 2),
                       "‖f‖∞ ≤ 1e-6",
                       final_field3 <= kFixedFieldTolerance,
                       "The example's t_end = " + Fmt(g3.simulation.t_end) +
                           " is too short for converge_tol; the run is allowed up to t = " +
                           Fmt(kGamma3TEnd) + " and stops at convergence."));
    rows.push_back(Row("gamma3_payoff",
                       "5.1",
                       "γ = 3: H converges to ≈ 1900",
                       "≈ 1900",
                       Fixed(final_H3, 2),
                       "|Δ| < 50 (two significant figures)",
                       std::abs(final_H3 - kPaperPayoffGamma3) < kPayoffHalfWidth));
  }

  // ---- eigenvalue loci at the fixed point computed at gamma = 1.2 ----
  Progress(options, "Section 5.1: fixed point at gamma = 1.2 and eigenvalue loci");
  GameParameters params12 = g1.params;
  params12.k_p = kPaperEigenGamma * params12.k_s;
  AnalysisOptions analysis_options;
  analysis_options.gamma_lo = 0.5;
  analysis_options.gamma_hi = 2.5;
  analysis_options.gamma_points = 400;
  const AnalysisResult eig =
      AnalyzeGame(params12, g1.initial, g1.simulation, std::nullopt, analysis_options);
  const bool eig_ok = eig.newton.status == NewtonStatus::kConverged;
  {
    std::optional<Bifurcation>
        first;  // largest-gamma Hopf crossing: the first met as gamma decreases
    for (const Bifurcation& b : eig.scan.bifurcations) {
      if (b.type == "hopf" && b.gamma < kPaperEigenGamma && (!first || b.gamma > first->gamma))
        first = b;
    }
    std::string value = std::string("Newton ") + ToString(eig.newton.status);
    if (eig_ok) {
      value += std::string("; at γ = 1.2 ") + (eig.stable ? "stable" : "unstable") +
               " (max Re λ = " + Fmt(eig.eigenvalues.real().maxCoeff(), 3) + ")";
      if (first)
        value += "; first Hopf crossing as γ decreases at γ = " + Fixed(first->gamma, 4) +
                 ", ω = " + Fmt(first->omega, 4);
      int hopf_count = 0;
      for (const Bifurcation& b : eig.scan.bifurcations) hopf_count += b.type == "hopf" ? 1 : 0;
      value += "; " + std::to_string(hopf_count) + " Hopf crossings in γ ∈ [0.5, 2.5]";
    }
    const bool agrees =
        eig_ok && eig.stable && first && first->gamma >= (1.0 - kNearFraction) * kPaperEigenGamma;
    const double distance_to_gamma3 =
        eig_ok ? std::max(MatchedMaxDistance(eig.newton.state.p, run3.final_state.p),
                          MatchedMaxDistance(eig.newton.state.s, run3.final_state.s))
               : NAN;
    rows.push_back(Row("eigen_crossing",
                       "5.1",
                       "fixed point computed at γ = 1.2; as γ decreases a complex pair crosses the "
                       "imaginary axis (Hopf)",
                       "crossing near γ ≈ 1.2",
                       value,
                       "stable at 1.2 and a complex crossing in [0.96, 1.2) (\"near\": within 20%; "
                       "no number printed)",
                       agrees,
                       "Fixed point: simulation at γ = 1.2 then Newton (analyze's route); distance "
                       "to the γ = 3 limit, "
                       "up to relabelling: " +
                           Fmt(distance_to_gamma3, 2) + "."));
  }

  // ---- Section 5.2: 3 v 1 ----
  Progress(options, "Section 5.2: 3v1 at sigma = 20 and 60");
  struct Case3v1 {
    std::string file;
    std::string tag;
    const Points* paper_agents;
    std::string paper_pp, paper_ss;
    bool paper_nash;
  };
  const std::array<Case3v1, 2> cases = {{{"paper_3v1_sigma20.toml",
                                          "sigma20",
                                          &kPaperAgents20,
                                          "indefinite",
                                          "negative definite",
                                          false},
                                         {"paper_3v1_sigma60.toml",
                                          "sigma60",
                                          &kPaperAgents60,
                                          "positive definite",
                                          "negative definite",
                                          true}}};
  std::vector<RunData> runs3v1;
  std::vector<HessianBlockSeries> hessian_series;
  std::vector<std::string> nash_titles;
  for (const Case3v1& c : cases) {
    const Scenario scenario = LoadExample(options, c.file);
    const SimulationResult sim = Simulate(scenario.params, scenario.initial, scenario.simulation);
    runs3v1.push_back(ToRunData(scenario, sim));
    const AnalysisResult analysis =
        AnalyzeGame(scenario.params, scenario.initial, scenario.simulation, sim.final_state);
    const std::string sigma = Fmt(scenario.params.sigma.front());
    const std::string where = "σ = " + sigma + ": ";
    // Without a Newton-polished equilibrium the rows use the simulation's
    // final state (and say so).
    const bool polished = analysis.newton.status == NewtonStatus::kConverged;
    const GameState& x = polished ? analysis.newton.state : sim.final_state;
    const NashClassification nash = polished ? *analysis.nash : ClassifyNash(scenario.params, x);
    rows.push_back(Row(
        "3v1_" + c.tag + "_equilibrium",
        "5.2",
        where + "converges to a fixed configuration",
        "converges",
        std::string("simulation ") + ToString(sim.status) + " at t = " + Fmt(sim.t_final) +
            " (‖f‖∞ = " + Fmt(MaxNorm(GameField(scenario.params, sim.final_state)), 2) +
            "); Newton " + ToString(analysis.newton.status) +
            (polished ? ", ‖f‖∞ = " + Fmt(analysis.newton.residual, 2) : ""),
        "Newton converges from the simulation's end state",
        polished,
        polished
            ? ""
            : "The run creeps (‖f‖∞ still ~1e-5 at t = 4000 when extended) and Newton stalls: "
              "a nearly degenerate equilibrium. The rows below use the simulation's final state. "
              "Initial positions and gains are not in the paper (examples/" +
                  c.file + ")."));
    const double agent_error = MatchedMaxDistance(*c.paper_agents, x.p);
    const double adversary_error = (x.s.front() - kPaperAdversary).norm();
    const GameState printed{*c.paper_agents, {kPaperAdversary}};
    const auto [printed_p, printed_s] = PrintedStateResidual(scenario.params, printed);
    const bool printed_is_equilibrium = std::max(printed_p, printed_s) <= kPositionTolerance;
    const std::string residual =
        "At the paper's printed state our centroids are off by max|c^p−p| = " + Fmt(printed_p, 3) +
        ", max|c^s−s| = " + Fmt(printed_s, 3) +
        (printed_is_equilibrium
             ? " (≤ 0.1: the printed state is an equilibrium of covgame's game to printed "
               "precision; "
               "our run from the assumed start reached a different one)"
             : " (> 0.1: the printed state is not an equilibrium of covgame's game)");
    rows.push_back(
        Row("3v1_" + c.tag + "_agents",
            "5.2",
            where + "agents' converged positions",
            PointList(*c.paper_agents, 1),
            PointList(MatchedOrder(*c.paper_agents, x.p)) + " (max distance " +
                Fmt(agent_error, 3) + ")",
            "each within 0.1 (one unit of the last printed digit), best matching order",
            agent_error <= kPositionTolerance,
            agent_error <= kPositionTolerance
                ? residual + "."
                : "Initial positions and gains of this figure are not in the paper (examples/" +
                      c.file + " states what was assumed). " + residual + "."));
    const bool symmetric_agents =
        std::abs((*c.paper_agents)[0].y() - (*c.paper_agents)[2].y()) < 1e-9 &&
        std::abs((*c.paper_agents)[0].x() + (*c.paper_agents)[2].x() - 150.0) < 0.2;
    rows.push_back(Row(
        "3v1_" + c.tag + "_adversary",
        "5.2",
        where + "adversary's converged position",
        Point(kPaperAdversary, 1),
        Point(x.s.front()) + " (distance " + Fmt(adversary_error, 3) + ")",
        "within 0.1",
        adversary_error <= kPositionTolerance,
        adversary_error <= kPositionTolerance
            ? ""
            : std::string("The paper prints (74.3, 75.5) for both σ. ") +
                  (symmetric_agents
                       ? "Its own σ = 60 agents are mirror-symmetric about x = 75, so by symmetry "
                         "the adversary's equilibrium lies on x = 75, not x = 74.3: the printed "
                         "value looks copied from the σ = 20 case. "
                       : "") +
                  residual + "."));
    const std::string pp = Definiteness(nash.pp_eigenvalues, nash.pp_tolerance);
    const std::string ss = Definiteness(nash.ss_eigenvalues, nash.ss_tolerance);
    rows.push_back(Row("3v1_" + c.tag + "_hpp",
                       "5.2",
                       where + "H_pp at the fixed point",
                       c.paper_pp,
                       pp + " (" + EigenRange(nash.pp_eigenvalues) + ")",
                       "same definiteness (zero: |λ| ≤ 1e-8 max|λ|)",
                       pp == c.paper_pp));
    rows.push_back(
        Row("3v1_" + c.tag + "_hss",
            "5.2",
            where + "H_ss at the fixed point",
            c.paper_ss,
            ss + " (" + EigenRange(nash.ss_eigenvalues) + ")",
            "same definiteness",
            ss == c.paper_ss,
            ss == c.paper_ss || polished
                ? ""
                : "Evaluated at covgame's run end state, which is a different configuration "
                  "from the paper's (agents row); at the paper's state Newton does not converge."));
    const bool is_nash = nash.nash == NashClass::kLocalNash;
    rows.push_back(
        Row("3v1_" + c.tag + "_nash",
            "5.2",
            where + "local Nash equilibrium?",
            c.paper_nash ? "local Nash" : "not Nash",
            std::string(ToString(nash.nash)) +
                (polished ? (analysis.stable ? ", dynamically stable" : ", dynamically unstable")
                          : " (at the simulation's end state)"),
            "same classification",
            is_nash == c.paper_nash));
    {
      // The paper's own printed configuration, polished by Newton and classified.
      const NewtonResult from_printed = SolveEquilibrium(scenario.params, printed);
      std::string value =
          std::string("Newton from the printed state: ") + ToString(from_printed.status);
      bool agrees_printed = false;
      if (from_printed.status == NewtonStatus::kConverged) {
        const NashClassification printed_nash = ClassifyNash(scenario.params, from_printed.state);
        const double moved = std::max(MatchedMaxDistance(printed.p, from_printed.state.p),
                                      (from_printed.state.s.front() - printed.s.front()).norm());
        value += " at " + PointList(MatchedOrder(printed.p, from_printed.state.p)) + "; " +
                 Point(from_printed.state.s.front()) + " (moved " + Fmt(moved, 3) + "); " +
                 ToString(printed_nash.nash) + ", H_pp " +
                 Definiteness(printed_nash.pp_eigenvalues, printed_nash.pp_tolerance) + ", H_ss " +
                 Definiteness(printed_nash.ss_eigenvalues, printed_nash.ss_tolerance);
        agrees_printed = moved <= kPositionTolerance &&
                         (printed_nash.nash == NashClass::kLocalNash) == c.paper_nash;
      }
      rows.push_back(Row(
          "3v1_" + c.tag + "_printed",
          "5.2",
          where + "the paper's printed configuration is an equilibrium with the stated Nash class",
          std::string(c.paper_nash ? "local Nash" : "not Nash") + " at the printed state",
          value,
          "Newton moves it ≤ 0.1 and the class matches",
          agrees_printed,
          agrees_printed ? "Independent of the unstated initial positions."
          : from_printed.status == NewtonStatus::kConverged
              ? "Newton from the paper's own printed state lands on covgame's equilibrium of the "
                "rows above, "
                "so the difference is not caused by the assumed initial positions: the printed "
                "state is "
                "off by more than rounding."
              : "Newton stalls here as it does from covgame's own run: the equilibria of this case "
                "are "
                "nearly degenerate (the field decays like a creep); the printed state's centroid "
                "residual is "
                "at rounding level (see the agents row)."));
    }
    const std::string verdict = is_nash                            ? "local Nash"
                                : nash.nash == NashClass::kNotNash ? "not Nash"
                                                                   : "degenerate";
    hessian_series.push_back({"σ = " + sigma, nash.pp_eigenvalues, nash.ss_eigenvalues});
    nash_titles.push_back("σ = " + sigma + ": " + verdict + " (H_{pp} " + pp + ")");
  }

  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();

  // ---- figures ----
  std::vector<std::pair<std::string, std::string>> report_files;
  if (options.figures) {
    Progress(options, "rendering figures with gnuplot");
    const RunData data1 = ToRunData(g1, run1);
    const RunData data3 = ToRunData(g3, run3);
    std::vector<GnuplotFigure> figures = {
        TrajectoryFigureOf(data1,
                           "trajectories_a",
                           "(a) {/:Italic k_p} = " + Fmt(g1.params.k_p) + ", {/:Italic k_s} = " +
                               Fmt(g1.params.k_s) + ", {/:Italic γ} = " + Fmt(gamma1)),
        TrajectoryFigureOf(data3,
                           "trajectories_b",
                           "(b) {/:Italic k_p} = " + Fmt(g3.params.k_p) + ", {/:Italic k_s} = " +
                               Fmt(g3.params.k_s) + ", {/:Italic γ} = " + Fmt(gamma3)),
        DistanceFigureBoth(data1, data3),
        PayoffFigureBoth(data1, data3)};
    if (eig_ok)
      figures.push_back(EigenvalueLociFigure("eigenvalues", eig.scan.loci, eig.scan.bifurcations));
    for (size_t k = 0; k < runs3v1.size(); ++k) {
      figures.push_back(TrajectoryFigureOf(runs3v1[k],
                                           k == 0 ? "nash_3v1_a" : "nash_3v1_b",
                                           std::string(k == 0 ? "(a) " : "(b) ") + nash_titles[k]));
    }
    if (!hessian_series.empty())
      figures.push_back(HessianBlocksFigure("hessian_3v1", hessian_series));
    result.images = RenderGnuplotFigures(figures, options.out_dir);
    result.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  }
  WriteFilesAtomically(options.out_dir.string(),
                       {{"report.md", ReportMarkdown(rows, result.seconds)}});
  result.report = options.out_dir / "report.md";
  return result;
}

}  // namespace covgame
