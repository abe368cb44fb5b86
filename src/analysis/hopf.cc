// First Lyapunov coefficient at a Hopf point; see include/covgame/analysis/hopf.h.
#include "covgame/analysis/hopf.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "covgame/analysis/finite_difference.h"
#include "internal/number_format.h"

namespace covgame {
namespace {

using Complex = std::complex<double>;

// An eigenvalue with Im <= this times the spectral radius is real, so it
// cannot be the critical pair.
constexpr double kComplexPairTolerance = 1e-10;
// A (or 2 i omega I - A) with reciprocal condition number below this has no
// usable inverse in the formula (l1 would carry no correct digit).
constexpr double kInverseRcond = 1e-13;

// <u, v> = conj(u)^T v.
Complex Inner(const Eigen::VectorXcd& u, const Eigen::VectorXcd& v) { return u.dot(v); }

// B(u, v) for complex u: B(Re u, v) + i B(Im u, v).
Eigen::VectorXcd BilinearComplex(const AutonomousSystem& system,
                                 const Eigen::VectorXd& x0,
                                 const Eigen::VectorXcd& u,
                                 const Eigen::VectorXcd& v,
                                 double h) {
  const Complex i(0.0, 1.0);
  return BilinearForm(system, x0, u.real(), v, h) + i * BilinearForm(system, x0, u.imag(), v, h);
}

}  // namespace

const char* CriticalityName(const HopfAnalysis& analysis) {
  return analysis.supercritical ? "supercritical" : "subcritical";
}

Eigen::VectorXcd BilinearForm(const AutonomousSystem& system,
                              const Eigen::VectorXd& x0,
                              const Eigen::VectorXd& u,
                              const Eigen::VectorXcd& v,
                              double h) {
  if (u.norm() == 0.0) return Eigen::VectorXcd::Zero(x0.size());
  const auto central = [&](double step) -> Eigen::VectorXcd {
    const Eigen::MatrixXd difference =
        system.jacobian(x0 + step * u) - system.jacobian(x0 - step * u);
    return difference.cast<Complex>() * v / (2.0 * step);
  };
  return RichardsonExtrapolation(central, h);
}

Eigen::VectorXcd TrilinearForm(const AutonomousSystem& system,
                               const Eigen::VectorXd& x0,
                               const Eigen::VectorXd& u,
                               const Eigen::VectorXcd& v,
                               const Eigen::VectorXd& w,
                               double h) {
  if (u.norm() == 0.0 || w.norm() == 0.0) return Eigen::VectorXcd::Zero(x0.size());
  const auto cross = [&](double step) -> Eigen::VectorXcd {
    const Eigen::MatrixXd difference =
        system.jacobian(x0 + step * (u + w)) - system.jacobian(x0 + step * (u - w)) -
        system.jacobian(x0 - step * (u - w)) + system.jacobian(x0 - step * (u + w));
    return difference.cast<Complex>() * v / (4.0 * step * step);
  };
  return RichardsonExtrapolation(cross, h);
}

HopfAnalysis AnalyzeHopfPoint(const AutonomousSystem& system,
                              const Eigen::VectorXd& x0,
                              const Eigen::MatrixXd& dA_dgamma,
                              const LyapunovOptions& options) {
  const int n = static_cast<int>(x0.size());
  if (n < 2) throw std::invalid_argument("AnalyzeHopfPoint: a Hopf point needs n >= 2");
  if (!(options.length_scale > 0.0)) {
    throw std::invalid_argument("AnalyzeHopfPoint: length_scale must be positive");
  }
  const Eigen::MatrixXd A = system.jacobian(x0);
  const Complex i(0.0, 1.0);

  // Critical pair: Im > 0 and smallest |Re|.
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> eigen(A.cast<Complex>());
  const Eigen::VectorXcd lambdas = eigen.eigenvalues();
  const double radius = lambdas.cwiseAbs().maxCoeff();
  int critical = -1;
  for (int k = 0; k < n; ++k) {
    if (lambdas[k].imag() <= kComplexPairTolerance * radius) continue;
    if (critical < 0 || std::abs(lambdas[k].real()) < std::abs(lambdas[critical].real())) {
      critical = k;
    }
  }
  if (critical < 0) {
    throw std::invalid_argument("AnalyzeHopfPoint: the Jacobian has no complex eigenvalue pair");
  }
  HopfAnalysis analysis;
  const Complex lambda = lambdas[critical];
  analysis.omega = lambda.imag();
  analysis.real_part = lambda.real();

  // q: <q, q> = 1, phase fixed so that its largest component is real > 0.
  Eigen::VectorXcd q = eigen.eigenvectors().col(critical);
  q.normalize();
  int largest = 0;
  q.cwiseAbs().maxCoeff(&largest);
  q *= std::conj(q[largest]) / std::abs(q[largest]);
  // p: eigenvector of A^T for conj(lambda), the eigenvalue of A^T closest to it.
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> adjoint(A.transpose().cast<Complex>());
  int closest = 0;
  (adjoint.eigenvalues().array() - std::conj(lambda)).abs().minCoeff(&closest);
  Eigen::VectorXcd p = adjoint.eigenvectors().col(closest);
  const Complex pq = Inner(p, q);
  if (std::abs(pq) < std::numeric_limits<double>::epsilon() * p.norm()) {
    throw std::invalid_argument("AnalyzeHopfPoint: critical eigenvalue is not simple");
  }
  p /= std::conj(pq);  // now <p, q> = 1
  analysis.q = q;
  analysis.p = p;

  // Kuznetsov's formula with lambda = i omega (Re lambda dropped: the formula
  // is evaluated at the bifurcation point).
  const double omega = analysis.omega;
  const double hB = options.b_relative_step * options.length_scale;
  const double hC = options.c_relative_step * options.length_scale;
  const Eigen::VectorXcd q_bar = q.conjugate();
  const Eigen::VectorXd qr = q.real(), qi = q.imag();

  // C(q, q, conj q) with q = qr + i qi in the first and third slots.
  const Eigen::VectorXcd C_qqqbar =
      TrilinearForm(system, x0, qr, q, qr, hC) - i * TrilinearForm(system, x0, qr, q, qi, hC) +
      i * TrilinearForm(system, x0, qi, q, qr, hC) + TrilinearForm(system, x0, qi, q, qi, hC);
  const Eigen::VectorXcd B_qqbar = BilinearComplex(system, x0, q, q_bar, hB);
  const Eigen::VectorXcd B_qq = BilinearComplex(system, x0, q, q, hB);

  const Eigen::PartialPivLU<Eigen::MatrixXcd> A_lu(A.cast<Complex>());
  const Eigen::MatrixXcd shifted =
      2.0 * i * omega * Eigen::MatrixXcd::Identity(n, n) - A.cast<Complex>();
  const Eigen::PartialPivLU<Eigen::MatrixXcd> shifted_lu(shifted);
  if (!(A_lu.rcond() >= kInverseRcond) || !(shifted_lu.rcond() >= kInverseRcond)) {
    throw std::invalid_argument(
        "AnalyzeHopfPoint: A or 2 i omega I - A is singular (a zero eigenvalue or a 1:2 "
        "resonance): l1 is not defined");
  }
  const Eigen::VectorXcd a_vec = A_lu.solve(B_qqbar);
  const Eigen::VectorXcd b_vec = shifted_lu.solve(B_qq);
  const Complex bracket = Inner(p, C_qqqbar) -
                          2.0 * Inner(p, BilinearComplex(system, x0, q, a_vec, hB)) +
                          Inner(p, BilinearComplex(system, x0, q_bar, b_vec, hB));
  analysis.l1 = bracket.real() / (2.0 * omega);
  analysis.supercritical = analysis.l1 < 0.0;

  analysis.alpha_prime = std::numeric_limits<double>::quiet_NaN();
  analysis.radius_coefficient = std::numeric_limits<double>::quiet_NaN();
  if (dA_dgamma.size() != 0) {
    if (dA_dgamma.rows() != n || dA_dgamma.cols() != n) {
      throw std::invalid_argument("AnalyzeHopfPoint: dA/dgamma has the wrong size");
    }
    analysis.alpha_prime = Inner(p, dA_dgamma.cast<Complex>() * q).real();
    const double product = analysis.alpha_prime * analysis.l1;
    analysis.cycle_side = product < 0.0 ? 1 : (product > 0.0 ? -1 : 0);
    analysis.radius_coefficient =
        std::sqrt(std::abs(analysis.alpha_prime) / (omega * std::abs(analysis.l1)));
  }
  return analysis;
}

Eigen::VectorXd PredictedAmplitude(const HopfAnalysis& analysis, double gamma_hopf, double gamma) {
  const double offset = gamma - gamma_hopf;
  if (analysis.cycle_side == 0 || offset * analysis.cycle_side <= 0.0) {
    return Eigen::VectorXd::Zero(analysis.q.size());
  }
  const double radius = analysis.radius_coefficient * std::sqrt(std::abs(offset));
  return 2.0 * radius * analysis.q.cwiseAbs();
}

Eigen::MatrixXd JacobianGammaDerivative(const SystemFamily& family,
                                        const Eigen::VectorXd& x,
                                        double gamma) {
  const double h = 1e-4 * std::max(1.0, std::abs(gamma));
  return (family(gamma + h).jacobian(x) - family(gamma - h).jacobian(x)) / (2.0 * h);
}

OrbitBranch ContinueCycleFromHopf(const SystemFamily& family,
                                  const Eigen::VectorXd& x_eq,
                                  double gamma_hopf,
                                  const HopfAnalysis& analysis,
                                  double start_amplitude,
                                  const OrbitContinuationOptions& options) {
  const Eigen::Index n = x_eq.size();
  if (analysis.q.size() != n || !(analysis.omega > 0.0) || !(start_amplitude > 0.0)) {
    throw std::invalid_argument("ContinueCycleFromHopf: bad Hopf analysis or start amplitude");
  }
  const Eigen::VectorXd q_re = analysis.q.real();
  const double q_max = analysis.q.cwiseAbs().maxCoeff();
  // Direction (Re q, 0, 0) in the scaled variables D z.
  Eigen::VectorXd direction = Eigen::VectorXd::Zero(n + 2);
  direction.head(n) = q_re / options.state_scale;
  const double period = 2.0 * std::numbers::pi / analysis.omega;
  OrbitBranch branch;
  double radius = start_amplitude / (2.0 * q_max);
  for (int attempt = 0; attempt < 4; ++attempt, radius *= 0.25) {
    double gamma_guess = gamma_hopf;
    if (analysis.cycle_side != 0 && std::isfinite(analysis.radius_coefficient) &&
        analysis.radius_coefficient > 0.0) {
      const double offset = std::pow(radius / analysis.radius_coefficient, 2);
      gamma_guess += analysis.cycle_side * std::min(offset, 0.1 * options.parameter_scale);
    }
    const Eigen::VectorXd seed = x_eq + 2.0 * radius * q_re;
    branch = ContinuePeriodicOrbits(family, seed, period, gamma_guess, direction, options);
    if (branch.status != ContinuationStatus::kStartFailed) break;
  }
  return branch;
}

namespace {

Eigen::VectorXcd SortedEigenvalues(const Eigen::MatrixXd& J) {
  const Eigen::VectorXcd lambdas = Eigen::EigenSolver<Eigen::MatrixXd>(J, false).eigenvalues();
  std::vector<Complex> sorted(lambdas.data(), lambdas.data() + lambdas.size());
  std::sort(sorted.begin(), sorted.end(), [](Complex lhs, Complex rhs) {
    return lhs.real() != rhs.real() ? lhs.real() > rhs.real() : lhs.imag() > rhs.imag();
  });
  return Eigen::Map<Eigen::VectorXcd>(sorted.data(), lambdas.size());
}

int UnstableCount(const Eigen::VectorXcd& lambdas) {
  return static_cast<int>((lambdas.real().array() > 0.0).count());
}

}  // namespace

BifurcationDiagram ComputeBifurcationDiagram(const SystemFamily& family,
                                             const Eigen::VectorXd& x_eq,
                                             double gamma_lo,
                                             double gamma_hi,
                                             const BifurcationOptions& options) {
  if (!(gamma_lo > 0.0) || !(gamma_hi > gamma_lo) || !std::isfinite(gamma_hi)) {
    throw std::invalid_argument("ComputeBifurcationDiagram: need 0 < gamma_lo < gamma_hi");
  }
  if (options.gamma_points < 2 || options.cycle_points < 1 ||
      !(options.cycle_relative_span > 0.0) || !(options.cycle_start_amplitude > 0.0) ||
      !(options.cycle_max_period_factor > 1.0)) {
    throw std::invalid_argument(
        "ComputeBifurcationDiagram: need gamma_points >= 2, cycle_points >= 1, positive span "
        "and start amplitude, period factor > 1");
  }
  BifurcationDiagram diagram;
  diagram.equilibrium = x_eq;
  const auto eigenvalues_at = [&](double gamma) {
    return SortedEigenvalues(family(gamma).jacobian(x_eq));
  };
  // Equilibrium branch, from hi down to lo (the direction in which the games
  // lose stability), log-spaced.
  for (int k = 0; k < options.gamma_points; ++k) {
    const double fraction = static_cast<double>(k) / (options.gamma_points - 1);
    const double gamma = gamma_hi * std::pow(gamma_lo / gamma_hi, fraction);
    EquilibriumBranchPoint point;
    point.gamma = gamma;
    point.eigenvalues = eigenvalues_at(gamma);
    point.unstable = UnstableCount(point.eigenvalues);
    diagram.equilibrium_branch.push_back(point);
  }
  // Hopf points: bisect every change of the unstable count that a complex
  // pair makes (a real crossing changes it by one with a real eigenvalue at 0).
  for (std::size_t k = 0; k + 1 < diagram.equilibrium_branch.size(); ++k) {
    const EquilibriumBranchPoint& upper = diagram.equilibrium_branch[k];
    const EquilibriumBranchPoint& lower = diagram.equilibrium_branch[k + 1];
    if (upper.unstable == lower.unstable) continue;
    double hi = upper.gamma, lo = lower.gamma;
    const int count_hi = upper.unstable;
    while (hi - lo > options.hopf_gamma_rtol * hi) {
      const double mid = 0.5 * (lo + hi);
      (UnstableCount(eigenvalues_at(mid)) == count_hi ? hi : lo) = mid;
    }
    const double gamma = 0.5 * (lo + hi);
    const AutonomousSystem system = family(gamma);
    try {
      HopfPoint hopf;
      hopf.gamma = gamma;
      hopf.analysis = AnalyzeHopfPoint(
          system, x_eq, JacobianGammaDerivative(family, x_eq, gamma), options.lyapunov);
      // A real eigenvalue crossing has no complex pair near the axis.
      const double radius = eigenvalues_at(gamma).cwiseAbs().maxCoeff();
      if (std::abs(hopf.analysis.real_part) > 1e-6 * radius) continue;
      diagram.hopf_points.push_back(hopf);
    } catch (const std::invalid_argument&) {
      continue;  // not a Hopf point (real crossing or degenerate)
    }
  }
  // Cycle branches.
  for (int h = 0;
       h < static_cast<int>(diagram.hopf_points.size()) && h < options.max_cycle_branches;
       ++h) {
    const HopfPoint& hopf = diagram.hopf_points[static_cast<std::size_t>(h)];
    CycleBranch branch;
    branch.hopf_index = h;
    const double period_hopf = 2.0 * std::numbers::pi / hopf.analysis.omega;
    OrbitContinuationOptions continuation = options.continuation;
    continuation.state_scale = options.lyapunov.length_scale;
    continuation.period_scale = period_hopf;
    continuation.parameter_scale = hopf.gamma;
    continuation.max_points = options.cycle_points;
    continuation.gamma_min = std::max(gamma_lo, hopf.gamma * (1 - options.cycle_relative_span));
    continuation.gamma_max = std::min(gamma_hi, hopf.gamma * (1 + options.cycle_relative_span));
    continuation.max_period = options.cycle_max_period_factor * period_hopf;
    continuation.collapse_amplitude =
        std::min(continuation.collapse_amplitude,
                 1e-3 * options.cycle_start_amplitude * options.lyapunov.length_scale);
    OrbitBranch orbits =
        ContinueCycleFromHopf(family,
                              x_eq,
                              hopf.gamma,
                              hopf.analysis,
                              options.cycle_start_amplitude * options.lyapunov.length_scale,
                              continuation);
    branch.status = orbits.status;
    branch.stop_reason = std::string(ToString(orbits.status)) + ": " + orbits.reason;
    if (orbits.status == ContinuationStatus::kParameterBound) {
      // Say which limit the bound is: the requested gamma range, or the span
      // |gamma - gamma_H| <= cycle_relative_span gamma_H around this Hopf point.
      const bool low = !orbits.points.empty() && orbits.points.back().gamma < hopf.gamma;
      const bool from_span =
          low ? continuation.gamma_min > gamma_lo : continuation.gamma_max < gamma_hi;
      branch.stop_reason += from_span
                                ? " = gamma_H (1 " + std::string(low ? "- " : "+ ") +
                                      internal::FormatSignificant(options.cycle_relative_span, 3) +
                                      "), the cycle span around gamma_H = " +
                                      internal::FormatSignificant(hopf.gamma, 6) + " (--cycle-span)"
                                : std::string(", the end of the requested gamma range");
    }
    branch.folds = orbits.folds;
    branch.stability_changes = orbits.stability_changes;
    for (ContinuationPoint& point : orbits.points) {
      CyclePoint cycle;
      static_cast<ContinuationPoint&>(cycle) = std::move(point);
      cycle.predicted_amplitude = PredictedAmplitude(hopf.analysis, hopf.gamma, cycle.gamma);
      branch.points.push_back(std::move(cycle));
    }
    diagram.cycle_branches.push_back(std::move(branch));
  }
  return diagram;
}

}  // namespace covgame
