// Section 4 of `covgame reproduce`: the claims about the reduced 1-D game,
// checked against its closed forms (covgame/game/reduced_game.h).
#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>
#include <vector>

#include "covgame/game/reduced_game.h"
#include "reproduce_internal.h"

namespace covgame::internal {
namespace {

// ---- the paper's claims (the only literals compared against) ------------

constexpr double kPaperEpsilonCritical = 1.37;  // Sec. 4.1, remark: "epsilon_c ~ 1.37"
constexpr double kPaperHssLimit = 2.0;          // Sec. 4.1, remark: H_ss -> 2 as eps -> inf
constexpr double kPaperDcsDp = -2.0;            // Sec. 4.1: dc^s/dp = -2 at the midpoint

// ---- agreement thresholds ------------------------------------------------

// "epsilon_c ~ 1.37": two decimals, so rounding allows 0.005.
constexpr double kEpsilonTolerance = 0.005;
// Closed-form identities computed two ways agree to rounding of the
// moments (relative 1e-14, reduced_game.h); 1e-10 leaves four digits.
constexpr double kIdentityTolerance = 1e-10;

// epsilon_c and the shape of H_ss(epsilon) (Sec. 4.1, remark).
void EpsilonCriticalRows(double epsilon_c, std::vector<ClaimRow>& rows) {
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
}

// The midpoint Hessian and its determinant, and the local Nash test of the
// midpoint (Sec. 4.1).
void MidpointHessianRows(double epsilon_c, std::vector<ClaimRow>& rows) {
  // Midpoint Hessian (eq. HessianH2) against the exact Hessian at (p, s) = midpoint.
  const double a = 0.0, b = 150.0;  // the paper's interval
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
}

// The Hopf bifurcation of the midpoint and its linear stability (Sec. 4.2).
void HopfRows(double epsilon_c, std::vector<ClaimRow>& rows) {
  // Hopf at gamma = mu4/mu2 - 1: compare with the gamma where the exact
  // Jacobian (EvaluateReducedGame, from the variance of phi-hat) has zero trace.
  const double a = 0.0, b = 150.0;  // the paper's interval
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

void ReducedGameRows(std::vector<ClaimRow>& rows) {
  const double epsilon_c = EpsilonCritical();
  EpsilonCriticalRows(epsilon_c, rows);
  MidpointHessianRows(epsilon_c, rows);
  HopfRows(epsilon_c, rows);
}

}  // namespace covgame::internal
