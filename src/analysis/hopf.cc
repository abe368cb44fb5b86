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

// The multilinear forms of the header comment, for real directions u, w and
// complex v.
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

}  // namespace covgame
