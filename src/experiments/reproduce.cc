// `covgame reproduce`: Section 5 figures and the claims table of Sections 4
// and 5 (covgame/experiments/reproduce.h). This file runs the pipeline and
// the claims of Section 5.1; the other sections are in reproduce_*.cc
// (reproduce_internal.h).
//
// Every number on the "paper" side of a row is a literal copied from the
// paper (named kPaper...); every number on the "covgame" side is computed
// from the example scenarios and the library.
#include "covgame/experiments/reproduce.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <numeric>
#include <optional>
#include <sstream>

#include "covgame/analysis/pipeline.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/game/game.h"
#include "covgame/io/atomic_write.h"
#include "covgame/io/run_directory.h"
#include "covgame/io/scenario.h"
#include "covgame/render/analysis_figures.h"
#include "covgame/render/gnuplot.h"
#include "covgame/render/run_figures.h"
#include "reproduce_internal.h"

namespace covgame {
namespace fs = std::filesystem;

// ---- shared by the sections (reproduce_internal.h) -------------------------

namespace internal {

std::string Fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

ClaimRow Row(std::string id,
             std::string section,
             std::string claim,
             std::string paper,
             std::string covgame,
             std::string criterion,
             bool agrees,
             std::string note) {
  return ClaimRow{std::move(id),
                  std::move(section),
                  std::move(claim),
                  std::move(paper),
                  std::move(covgame),
                  std::move(criterion),
                  agrees,
                  std::move(note)};
}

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

double MaxNorm(const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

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

}  // namespace internal

namespace {

using internal::Fixed;
using internal::Fmt;
using internal::MatchedMaxDistance;
using internal::MaxNorm;
using internal::Progress;
using internal::Row;

// ---- the paper's claims of Section 5.1 (the only literals compared against)

constexpr double kPaperPayoffGamma3 = 1900.0;  // Sec. 5.1: "approximately 1900"
constexpr double kPaperEigenGamma = 1.2;       // Sec. 5.1: fixed point computed at gamma = 1.2

// ---- agreement thresholds ------------------------------------------------

// "approximately 1900": two significant figures, i.e. [1850, 1950).
constexpr double kPayoffHalfWidth = 50.0;
// "near the critical value": the paper names no number; we accept a first
// crossing below 1.2 and within 20% of it.
constexpr double kNearFraction = 0.2;
// Field max-norm below which a run is at a fixed configuration (the
// scenarios' converge_tol is 1e-9; 1e-6 accepts any converged run).
constexpr double kFixedFieldTolerance = 1e-6;
// Two equilibria are the same configuration when their positions agree to
// this (length units): the gamma = 3 run stops at ||f||inf < 1e-9, which at
// its slowest decay rate 0.0315 is within ~3e-8 of the equilibrium, and
// Newton polishes the gamma = 1.2 fixed point to a residual ~1e-12; 1e-6 is
// far above both errors and far below any distance between distinct
// equilibria.
constexpr double kSameEquilibrium = 1e-6;

// Peak-to-peak range of H over the samples with t in [t0, t1].
double HRange(const SimulationResult& result, double t0, double t1) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const TrajectorySample& sample : result.samples) {
    if (sample.t < t0 || sample.t > t1) continue;
    lo = std::min(lo, sample.H), hi = std::max(hi, sample.H);
  }
  return hi >= lo ? hi - lo : 0.0;
}

// The map of the square domain's symmetry group (rotations about its centre
// and mirrors) that brings `a` closest to `b`, agents and adversaries
// matched as sets; "none" with infinite distance when the domain is not an
// axis-aligned square.
struct SquareSymmetryMatch {
  std::string symmetry = "none";
  double distance = std::numeric_limits<double>::infinity();
};

SquareSymmetryMatch MatchUpToSquareSymmetry(const ConvexPolygon& domain,
                                            const GameState& a,
                                            const GameState& b) {
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, y_lo = x_lo, y_hi = -x_lo;
  for (const Vec2& v : domain.vertices()) {
    x_lo = std::min(x_lo, v.x()), x_hi = std::max(x_hi, v.x());
    y_lo = std::min(y_lo, v.y()), y_hi = std::max(y_hi, v.y());
  }
  SquareSymmetryMatch best;
  // An axis-aligned square has 4 vertices and equal sides (to rounding of
  // the file's numbers).
  if (domain.vertices().size() != 4 ||
      std::abs((x_hi - x_lo) - (y_hi - y_lo)) > 1e-9 * (x_hi - x_lo))
    return best;
  const Vec2 centre(0.5 * (x_lo + x_hi), 0.5 * (y_lo + y_hi));
  struct Map {
    const char* name;
    double xx, xy, yx, yy;  // q' = centre + [[xx, xy], [yx, yy]] (q - centre)
  };
  const Map maps[] = {{"the identity", 1, 0, 0, 1},
                      {"the rotation by 90° about the centre", 0, -1, 1, 0},
                      {"the rotation by 180° about the centre", -1, 0, 0, -1},
                      {"the rotation by 270° about the centre", 0, 1, -1, 0},
                      {"the mirror about the vertical midline", -1, 0, 0, 1},
                      {"the mirror about the horizontal midline", 1, 0, 0, -1},
                      {"the mirror about the diagonal y = x", 0, 1, 1, 0},
                      {"the mirror about the anti-diagonal", 0, -1, -1, 0}};
  for (const Map& map : maps) {
    auto apply = [&](const Points& points) {
      Points out;
      for (const Vec2& q : points) {
        const Vec2 d = q - centre;
        out.push_back(centre +
                      Vec2(map.xx * d.x() + map.xy * d.y(), map.yx * d.x() + map.yy * d.y()));
      }
      return out;
    };
    const double distance =
        std::max(MatchedMaxDistance(apply(b.p), a.p), MatchedMaxDistance(apply(b.s), a.s));
    if (distance < best.distance) best = {map.name, distance};
  }
  return best;
}

// ---- Section 5.1: 3 v 3, gamma = 1 and gamma = 3 -----------------------------

struct Runs3v3 {
  Scenario g1, g3;
  SimulationResult run1, run3;
  double gamma1 = 0.0, gamma3 = 0.0;
};

Runs3v3 Simulate3v3(const ReproduceOptions& options) {
  Scenario g1 = internal::LoadExample(options, "paper_3v3_gamma1.toml");
  Scenario g3 = internal::LoadExample(options, "paper_3v3_gamma3.toml");
  SimulationOptions sim1 = g1.simulation;
  sim1.detect_cycles = true;  // stop once the limit cycle is confirmed
  g1.simulation = sim1;       // as kept in runs/paper_3v3_gamma1/summary.json
  SimulationResult run1 = Simulate(g1.params, g1.initial, sim1);
  // The gamma = 3 run as shipped: its t_end comes from the slowest decay
  // rate at the equilibrium, so it stops at convergence.
  SimulationResult run3 = Simulate(g3.params, g3.initial, g3.simulation);
  const double gamma1 = g1.params.k_p / g1.params.k_s;
  const double gamma3 = g3.params.k_p / g3.params.k_s;
  return Runs3v3{std::move(g1), std::move(g3), std::move(run1), std::move(run3), gamma1, gamma3};
}

// Section 3's proposition: gamma > gamma_c(t) makes dH/dt <= 0 and, by
// LaSalle, the run converges. The gamma = 3 run tests what it claims (a run
// with gamma > gamma_c throughout converges) and shows it is only
// sufficient: the run converges while gamma < gamma_c(t) most of the time.
void GammaCriticalRow(const Runs3v3& runs, std::vector<ClaimRow>& rows) {
  const SimulationResult& run3 = runs.run3;
  const double gamma = runs.gamma3;
  int above = 0, counted = 0;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  double t_last_above = 0.0;
  for (const TrajectorySample& sample : run3.samples) {
    const double ratio = sample.lyapunov_ratio;  // +inf counts as gamma < gamma_c
    if (std::isnan(ratio)) continue;
    ++counted;
    if (gamma > ratio) {
      ++above;
      t_last_above = sample.t;
    } else if (std::isfinite(ratio)) {
      lo = std::min(lo, ratio), hi = std::max(hi, ratio);
    }
  }
  const bool converged = run3.status == SimulationStatus::kConverged;
  const bool always_above = counted > 0 && above == counted;
  const double share_below = counted ? 1.0 - static_cast<double>(above) / counted : 0.0;
  std::string value = "γ = " + Fmt(gamma) + " run: γ > γ_c(t) at " + std::to_string(above) +
                      " of " + std::to_string(counted) +
                      " samples (last at t = " + Fmt(t_last_above) + ")";
  if (hi >= lo) value += "; elsewhere γ_c(t) ∈ [" + Fmt(lo, 3) + ", " + Fmt(hi, 3) + "]";
  value += std::string("; status ") + ToString(run3.status);
  rows.push_back(Row(
      "gamma_c_sufficient",
      "3",
      "γ > γ_c(t) (eq. gammac) gives dH/dt ≤ 0, so the run converges to an equilibrium (LaSalle)",
      "sufficient condition for convergence",
      value,
      "no run with γ > γ_c(t) at every sample fails to converge",
      !always_above || converged,
      converged && !always_above
          ? "The γ = 3 run converges although γ < γ_c(t) on " + Fixed(100.0 * share_below, 0) +
                "% of its samples (H rises there): the bound is sufficient, not necessary. "
                "covgame's lyapunov_ratio figure of this run shows it."
          : ""));
}

// The limit cycle at gamma = 1 and the fixed configuration at gamma = 3.
void Runs3v3Rows(const Runs3v3& runs, std::vector<ClaimRow>& rows) {
  const Scenario& g3 = runs.g3;
  const SimulationResult& run1 = runs.run1;
  const SimulationResult& run3 = runs.run3;
  const double gamma1 = runs.gamma1;
  const double gamma3 = runs.gamma3;
  {
    const bool periodic = run1.status == SimulationStatus::kPeriodic && run1.cycle.has_value();
    std::string value =
        std::string("status ") + ToString(run1.status) + " at t = " + Fmt(run1.t_final);
    if (periodic) {
      value += ", period T = " + Fmt(run1.cycle->period) + ", multiplicity " +
               std::to_string(run1.cycle->multiplicity) +
               (run1.cycle->multiplicity == 1 ? " (one section crossing per period)"
                                              : " (section crossings per period)") +
               ", confirmed after " + std::to_string(run1.cycle->crossings) +
               " upward section crossings, H ∈ [" + Fmt(run1.cycle->H_min) + ", " +
               Fmt(run1.cycle->H_max) + "]";
    }
    rows.push_back(Row("gamma1_cycle",
                       "5.1",
                       "γ = " + Fmt(gamma1) + ": periodic chase-evasion (limit cycle)",
                       "limit cycle",
                       value,
                       "status periodic (return map converged over 3 returns, "
                       "cycle_detection.h)",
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
  {
    const GameEvaluation final_eval = EvaluateGame(g3.params, run3.final_state);
    const double final_field3 = MaxNorm(GameField(g3.params, run3.final_state));
    const double final_H3 = final_eval.H;
    rows.push_back(
        Row("gamma3_fixed",
            "5.1",
            "γ = " + Fmt(gamma3) + ": converges to a fixed configuration; distances → 0",
            "fixed configuration",
            std::string("status ") + ToString(run3.status) + " at t = " + Fmt(run3.t_final) +
                ", ‖f‖∞ = " + Fmt(final_field3, 2),
            "‖f‖∞ ≤ 1e-6",
            final_field3 <= kFixedFieldTolerance,
            "examples/paper_3v3_gamma3.toml as shipped (t_end = " + Fmt(g3.simulation.t_end) +
                ", set from the slowest decay rate at the equilibrium)."));
    rows.push_back(Row("gamma3_payoff",
                       "5.1",
                       "γ = 3: H converges to ≈ 1900",
                       "≈ 1900",
                       Fixed(final_H3, 2),
                       "|Δ| < 50 (two significant figures)",
                       std::abs(final_H3 - kPaperPayoffGamma3) < kPayoffHalfWidth));
  }
  GammaCriticalRow(runs, rows);
}

// The eigenvalue loci at the fixed point computed at gamma = 1.2.
AnalysisResult EigenvalueRows(const Runs3v3& runs, std::vector<ClaimRow>& rows) {
  const Scenario& g1 = runs.g1;
  const SimulationResult& run3 = runs.run3;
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
    // Equilibria do not depend on the gains (c^p = p, c^s = s), so the
    // fixed point found at gamma = 1.2 can only differ from the gamma = 3
    // limit by which equilibrium the runs reach: compare up to the symmetries
    // of the square domain.
    std::string relation = "Newton did not converge";
    if (eig_ok) {
      const SquareSymmetryMatch match =
          MatchUpToSquareSymmetry(g1.params.domain, eig.newton.state, run3.final_state);
      relation = match.distance <= kSameEquilibrium
                     ? "the γ = 3 equilibrium mapped by " + match.symmetry + " (distance " +
                           Fmt(match.distance, 2) +
                           " after the map, agents and adversaries relabelled): equilibria do "
                           "not depend on γ, so its eigenvalue crossings are those of "
                           "`covgame analyze examples/paper_3v3_gamma3.toml`"
                     : "not the γ = 3 equilibrium under any symmetry of the square (closest: " +
                           match.symmetry + ", distance " + Fmt(match.distance, 3) + ")";
    }
    rows.push_back(Row("eigen_crossing",
                       "5.1",
                       "fixed point computed at γ = 1.2; as γ decreases a complex pair crosses the "
                       "imaginary axis (Hopf)",
                       "crossing near γ ≈ 1.2",
                       value,
                       "stable at 1.2 and a complex crossing in [0.96, 1.2) (\"near\": within 20%; "
                       "no number printed)",
                       agrees,
                       "Fixed point: simulation at γ = 1.2 then Newton (analyze's route); it is " +
                           relation + "."));
  }
  return eig;
}

// The figures: trajectories (a) and (b), distance, payoff, eigenvalues (when
// the fixed point was found), and the 3v1 trajectories and Hessian blocks.
std::vector<GnuplotFigure> Figures(const Runs3v3& runs,
                                   const AnalysisResult& eig,
                                   const internal::Nash3v1& nash3v1) {
  const RunData data1 = MakeRunData(runs.g1, runs.run1);
  const RunData data3 = MakeRunData(runs.g3, runs.run3);
  const int density_grid = PlotOptions{}.density_grid;
  auto gains = [](const Scenario& g, double gamma) {
    return "{/:Italic k_p} = " + Fmt(g.params.k_p) + ", {/:Italic k_s} = " + Fmt(g.params.k_s) +
           ", {/:Italic γ} = " + Fmt(gamma);
  };
  std::vector<GnuplotFigure> figures = {
      TrajectoriesFigure(
          data1, density_grid, "trajectories_a", "(a) " + gains(runs.g1, runs.gamma1)),
      TrajectoriesFigure(
          data3, density_grid, "trajectories_b", "(b) " + gains(runs.g3, runs.gamma3)),
      internal::DistanceComparisonFigure(data1, data3),
      internal::PayoffComparisonFigure(data1, data3)};
  if (eig.newton.status == NewtonStatus::kConverged)
    figures.push_back(EigenvalueLociFigure("eigenvalues", eig.scan.loci, eig.scan.bifurcations));
  for (size_t k = 0; k < nash3v1.runs.size(); ++k) {
    figures.push_back(
        TrajectoriesFigure(nash3v1.runs[k],
                           density_grid,
                           k == 0 ? "nash_3v1_a" : "nash_3v1_b",
                           std::string(k == 0 ? "(a) " : "(b) ") + nash3v1.titles[k]));
  }
  if (!nash3v1.hessian_series.empty())
    figures.push_back(HessianBlocksFigure("hessian_3v1", nash3v1.hessian_series));
  return figures;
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
  md << "# covgame reproduce: the paper's numeric claims (Sections 3, 4 and 5)\n\n"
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
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  };
  ReproduceResult result;
  std::vector<ClaimRow>& rows = result.rows;

  // Every input first: a missing example fails now, not after Section 4.
  for (const char* file : {"paper_3v3_gamma1.toml",
                           "paper_3v3_gamma3.toml",
                           "paper_3v1_sigma20.toml",
                           "paper_3v1_sigma60.toml"})
    internal::LoadExample(options, file);

  Progress(options, "Section 4: reduced game (closed forms)");
  internal::ReducedGameRows(rows);
  Progress(options, "Section 5.1: simulating 3v3 at gamma = 1 and 3");
  const Runs3v3 runs = Simulate3v3(options);
  Runs3v3Rows(runs, rows);
  Progress(options, "Section 5.1: fixed point at gamma = 1.2 and eigenvalue loci");
  const AnalysisResult eig = EigenvalueRows(runs, rows);
  Progress(options, "Section 5.2: 3v1 at sigma = 20 and 60");
  const internal::Nash3v1 nash3v1 = internal::NashRows3v1(options, rows);
  result.seconds = elapsed();

  // The runs behind the figures, as run directories that `covgame plot`,
  // `animate` and `view` open: DIR/runs/paper_3v3_gamma1, ...
  Progress(options, "writing the run directories");
  std::vector<std::pair<std::string, std::pair<const Scenario*, const SimulationResult*>>> kept = {
      {"paper_3v3_gamma1", {&runs.g1, &runs.run1}}, {"paper_3v3_gamma3", {&runs.g3, &runs.run3}}};
  const char* names_3v1[] = {"paper_3v1_sigma20", "paper_3v1_sigma60"};
  for (size_t k = 0; k < nash3v1.simulations.size() && k < 2; ++k) {
    kept.push_back({names_3v1[k], {&nash3v1.simulations[k].first, &nash3v1.simulations[k].second}});
  }
  for (const auto& [name, run] : kept) {
    const std::optional<GameEvaluation> final_evaluation =
        FinalEvaluation(run.first->params, *run.second);
    const fs::path dir = options.out_dir / "runs" / name;
    WriteSimulationOutputs(
        dir.string(), *run.first, *run.second, final_evaluation ? &*final_evaluation : nullptr);
    result.run_dirs.push_back(dir);
  }

  if (options.figures) {
    Progress(options, "rendering figures with gnuplot");
    result.images =
        RenderGnuplotFigures(Figures(runs, eig, nash3v1), options.out_dir, options.formats);
    result.seconds = elapsed();
  }
  WriteFilesAtomically(options.out_dir.string(),
                       {{"report.md", ReportMarkdown(rows, result.seconds)}});
  result.report = options.out_dir / "report.md";
  return result;
}

}  // namespace covgame
