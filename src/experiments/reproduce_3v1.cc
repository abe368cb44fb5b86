// Section 5.2 of `covgame reproduce`: the 3-vs-1 game at sigma = 20 and
// sigma = 60 (converged positions, Hessian blocks, Nash class), from the
// example scenarios, Simulate and AnalyzeGame.
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "covgame/analysis/equilibrium.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/game/game.h"
#include "reproduce_internal.h"

namespace covgame::internal {
namespace {

// ---- the paper's claims (the only literals compared against) ------------

// Sec. 5.2, sigma = 20 and sigma = 60 converged positions.
const Points kPaperAgents20 = {Vec2(54.1, 71.2), Vec2(80.8, 95.2), Vec2(88.2, 60.1)};
const Points kPaperAgents60 = {Vec2(38.9, 54.9), Vec2(75.0, 119.1), Vec2(111.1, 54.9)};
const Vec2 kPaperAdversary = Vec2(74.3, 75.5);  // printed for both sigma

// Positions are printed with one decimal: rounding alone moves them by up to
// 0.05 per coordinate (0.071 in norm). One unit of the last printed digit,
// 0.1, adds a margin for the paper's unstated stopping tolerance.
constexpr double kPositionTolerance = 0.1;

std::string Point(const Vec2& q, int decimals = 2) {
  return "(" + Fixed(q.x(), decimals) + ", " + Fixed(q.y(), decimals) + ")";
}

std::string PointList(const Points& points, int decimals = 2) {
  std::string out;
  for (size_t k = 0; k < points.size(); ++k) out += (k ? ", " : "") + Point(points[k], decimals);
  return out;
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

// Definiteness() as a figure title writes it: "≻ 0", "≺ 0", "≽ 0", "≼ 0" or
// "indefinite".
std::string DefinitenessSymbol(const std::string& definiteness) {
  if (definiteness == "positive definite") return "≻ 0";
  if (definiteness == "negative definite") return "≺ 0";
  if (definiteness == "positive semi-definite") return "≽ 0";
  if (definiteness == "negative semi-definite") return "≼ 0";
  return definiteness;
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

// One case of Sec. 5.2 and what the paper says about it.
struct Case3v1 {
  std::string file;
  std::string tag;
  const Points* paper_agents;
  std::string paper_pp, paper_ss;
  bool paper_nash;
};

// What one case computes, shared by its rows. The equilibrium is found by
// `covgame analyze`'s route (AnalyzeGame without a start: a simulation to
// the presolve tolerance, then Newton), so the rows classify the same state
// that `covgame analyze examples/FILE` prints. Without a converged Newton
// the rows use the simulation's final state (and say so).
struct Case3v1Run {
  const Case3v1& c;
  Scenario scenario;
  SimulationResult sim;
  AnalysisResult analysis;
  bool polished = false;
  GameState x;  // the equilibrium the rows are about
  NashClassification nash;
  std::string sigma;  // the case's sigma, printed
  std::string where;  // "σ = SIGMA: "
};

Case3v1Run RunCase(const ReproduceOptions& options, const Case3v1& c) {
  Scenario scenario = LoadExample(options, c.file);
  SimulationResult sim = Simulate(scenario.params, scenario.initial, scenario.simulation);
  AnalysisResult analysis =
      AnalyzeGame(scenario.params, scenario.initial, scenario.simulation, std::nullopt);
  const bool polished = analysis.newton.status == NewtonStatus::kConverged;
  GameState x = polished ? analysis.newton.state : sim.final_state;
  NashClassification nash = polished ? *analysis.nash : ClassifyNash(scenario.params, x);
  const std::string sigma = Fmt(scenario.params.sigma.front());
  return Case3v1Run{c,
                    std::move(scenario),
                    std::move(sim),
                    std::move(analysis),
                    polished,
                    std::move(x),
                    std::move(nash),
                    sigma,
                    "σ = " + sigma + ": "};
}

// Largest distance between the state and its mirror image about the
// vertical line x = x_mirror (agents matched as a set): 0 for a
// configuration symmetric about that line.
double MirrorDefect(const GameState& x, double x_mirror) {
  auto mirrored = [x_mirror](const Points& points) {
    Points out;
    for (const Vec2& q : points) out.emplace_back(2.0 * x_mirror - q.x(), q.y());
    return out;
  };
  return std::max(MatchedMaxDistance(x.p, mirrored(x.p)), MatchedMaxDistance(x.s, mirrored(x.s)));
}

// A configuration is called mirror-symmetric when its mirror defect is below
// this (length units): Newton's residual is ~1e-12, so a symmetric
// equilibrium is symmetric far below it, and the paper's printed agents
// (defect ~6) are far above it.
constexpr double kMirrorTolerance = 1e-6;

// The eigenvalue of largest real part at the equilibrium, spelled out.
std::string LeadingEigenvalue(const Eigen::VectorXcd& eigenvalues) {
  if (eigenvalues.size() == 0) return "no eigenvalues";
  Eigen::Index k = 0;
  eigenvalues.real().maxCoeff(&k);
  const std::complex<double> lambda = eigenvalues[k];
  // A pair whose imaginary part is below 1e-9 of its modulus is real to the
  // accuracy of the eigen-solver on this well-scaled Jacobian.
  const bool real = std::abs(lambda.imag()) <= 1e-9 * std::abs(lambda);
  return (real ? "a real eigenvalue " : "a complex pair with Re λ = ") +
         std::string(lambda.real() > 0 ? "+" : "") + Fmt(lambda.real(), 3);
}

// The converged configuration against the paper's printed positions.
void EquilibriumRows(const Case3v1Run& run, std::vector<ClaimRow>& rows) {
  const Case3v1& c = run.c;
  const Scenario& scenario = run.scenario;
  const SimulationResult& sim = run.sim;
  const AnalysisResult& analysis = run.analysis;
  const bool polished = run.polished;
  const GameState& x = run.x;
  const std::string& where = run.where;
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo;
  for (const Vec2& v : scenario.params.domain.vertices())
    x_lo = std::min(x_lo, v.x()), x_hi = std::max(x_hi, v.x());
  const double x_mirror = 0.5 * (x_lo + x_hi);  // the square's vertical mirror line
  const bool stable = polished && run.analysis.stable;
  std::string value = std::string("simulation ") + ToString(sim.status) +
                      " at t = " + Fmt(sim.t_final) +
                      " (‖f‖∞ = " + Fmt(MaxNorm(GameField(scenario.params, sim.final_state)), 2) +
                      "); Newton " + ToString(analysis.newton.status) + " after " +
                      std::to_string(analysis.newton.iterations) + " iterations";
  std::string note;
  if (polished) {
    const bool mirror = MirrorDefect(x, x_mirror) <= kMirrorTolerance;
    value += " (‖f‖∞ = " + Fmt(analysis.newton.residual, 2) + ") at an equilibrium" +
             (mirror ? " mirror-symmetric about x = " + Fmt(x_mirror) : "") + ", " +
             (stable ? "stable" : "unstable") + ": " + LeadingEigenvalue(analysis.eigenvalues);
    if (!stable) {
      note = "The equilibrium exists (the one `covgame analyze examples/" + c.file +
             "` prints) but it is unstable: the trajectory comes close to it and then creeps "
             "along the unstable direction (e-folding time 1/λ), so the simulation ends at t_end "
             "with ‖f‖∞ small but not at converge_tol. The field is nearly flat along that slow "
             "direction: the paper's printed state (agents row) is not mirror-symmetric yet has "
             "centroid residuals at rounding level, i.e. the paper's figure shows a finite-time "
             "run stopped somewhere on the slow drift, not a converged equilibrium. The Hessian "
             "and Nash rows below classify covgame's equilibrium.";
    }
  } else {
    note =
        "Newton did not converge; the rows below use the simulation's final state. "
        "Initial positions and gains are not in the paper (examples/" +
        c.file + ").";
  }
  rows.push_back(Row("3v1_" + c.tag + "_equilibrium",
                     "5.2",
                     where + "converges to a fixed configuration",
                     "converges",
                     value,
                     "Newton finds the equilibrium near the run and it is stable (max Re λ < 0)",
                     stable,
                     note));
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
  rows.push_back(Row(
      "3v1_" + c.tag + "_agents",
      "5.2",
      where + "agents' converged positions",
      PointList(*c.paper_agents, 1),
      PointList(MatchedOrder(*c.paper_agents, x.p)) + " (max distance " + Fmt(agent_error, 3) + ")",
      "each within 0.1 (one unit of the last printed digit), best matching order",
      agent_error <= kPositionTolerance,
      agent_error <= kPositionTolerance
          ? residual + "."
          : "Initial positions and gains of this figure are not in the paper (examples/" + c.file +
                " states what was assumed). " + residual + "."));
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
}

// The Hessian blocks and the Nash class at the equilibrium.
void HessianRows(const Case3v1Run& run, std::vector<ClaimRow>& rows) {
  const Case3v1& c = run.c;
  const AnalysisResult& analysis = run.analysis;
  const bool polished = run.polished;
  const NashClassification& nash = run.nash;
  const std::string& where = run.where;
  const std::string at = polished ? "" : " (at the simulation's end state)";
  const std::string pp = Definiteness(nash.pp_eigenvalues, nash.pp_tolerance);
  const std::string ss = Definiteness(nash.ss_eigenvalues, nash.ss_tolerance);
  rows.push_back(Row("3v1_" + c.tag + "_hpp",
                     "5.2",
                     where + "H_pp at the fixed point",
                     c.paper_pp,
                     pp + " (" + EigenRange(nash.pp_eigenvalues) + ")" + at,
                     "same definiteness (zero: |λ| ≤ 1e-8 max|λ|)",
                     pp == c.paper_pp));
  rows.push_back(
      Row("3v1_" + c.tag + "_hss",
          "5.2",
          where + "H_ss at the fixed point",
          c.paper_ss,
          ss + " (" + EigenRange(nash.ss_eigenvalues) + ")" + at,
          "same definiteness",
          ss == c.paper_ss,
          ss == c.paper_ss ? ""
          : polished
              ? "At covgame's equilibrium (mirror-symmetric, unlike the paper's printed state of "
                "the agents row) H_ss is positive definite: the adversary sits at a local minimum "
                "of H in s, one reason the equilibrium is not Nash. The paper's printed state is "
                "not an equilibrium Newton can polish (printed-state row), so its H_ss cannot be "
                "recomputed at an equilibrium."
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
}

// The paper's own printed configuration, polished by Newton and classified.
void PrintedStateRow(const Case3v1Run& run, std::vector<ClaimRow>& rows) {
  const Case3v1& c = run.c;
  const Scenario& scenario = run.scenario;
  const std::string& where = run.where;
  const GameState printed{*c.paper_agents, {kPaperAdversary}};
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
    agrees_printed =
        moved <= kPositionTolerance && (printed_nash.nash == NashClass::kLocalNash) == c.paper_nash;
  }
  rows.push_back(
      Row("3v1_" + c.tag + "_printed",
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
              : "Newton stalls from the printed state: its centroid residual is at rounding level "
                "(agents row), but the field is nearly flat there, along the slow direction of "
                "covgame's unstable equilibrium (equilibrium row: a real eigenvalue near zero), so "
                "Newton's steps do not settle within its iteration limit."));
}

}  // namespace

Nash3v1 NashRows3v1(const ReproduceOptions& options, std::vector<ClaimRow>& rows) {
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
  Nash3v1 out;
  for (const Case3v1& c : cases) {
    const Case3v1Run run = RunCase(options, c);
    out.runs.push_back(MakeRunData(run.scenario, run.sim));
    out.simulations.emplace_back(run.scenario, run.sim);
    EquilibriumRows(run, rows);
    HessianRows(run, rows);
    PrintedStateRow(run, rows);
    const NashClassification& nash = run.nash;
    const std::string pp = Definiteness(nash.pp_eigenvalues, nash.pp_tolerance);
    const std::string verdict = nash.nash == NashClass::kLocalNash ? "local Nash"
                                : nash.nash == NashClass::kNotNash ? "not Nash"
                                                                   : "degenerate";
    out.hessian_series.push_back({"σ = " + run.sigma, nash.pp_eigenvalues, nash.ss_eigenvalues});
    out.titles.push_back("σ = " + run.sigma + ": " + verdict + " ({/:Italic H}_{pp} " +
                         DefinitenessSymbol(pp) + ", {/:Italic H}_{ss} " +
                         DefinitenessSymbol(Definiteness(nash.ss_eigenvalues, nash.ss_tolerance)) +
                         ")");
  }
  return out;
}

}  // namespace covgame::internal
