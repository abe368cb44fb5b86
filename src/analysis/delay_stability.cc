#include "covgame/analysis/delay_stability.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "covgame/game/derivatives.h"

namespace covgame {
namespace {

using Complex = std::complex<double>;
using ComplexMatrix = Eigen::MatrixXcd;

// Two refined roots closer than this (relative to 1 + |lambda|) are one root
// reached from two collocation eigenvalues; Newton converges to 1e-12, so
// distinct roots of the paper's cases (separated by > 1e-3) never merge.
constexpr double kSameRootTolerance = 1e-8;

// Collocation eigenvalues refined per root asked for: the spectrum also holds
// the conjugates and a few near-ties, so take some spares.
constexpr int kCandidateFactor = 2;
constexpr int kCandidateSpare = 4;

void Validate(const DelayBlocks& blocks, double tau_p, double tau_s) {
  const Eigen::Index d = blocks.A0.rows();
  if (d == 0 || blocks.A0.cols() != d || blocks.Ap.rows() != d || blocks.Ap.cols() != d ||
      blocks.As.rows() != d || blocks.As.cols() != d) {
    throw std::invalid_argument("delay stability: A_0, A_p and A_s must be square, of one size");
  }
  for (double tau : {tau_p, tau_s}) {
    if (!std::isfinite(tau) || tau < 0.0) {
      throw std::invalid_argument("delay stability: delays must be finite and >= 0, got " +
                                  std::to_string(tau));
    }
  }
}

ComplexMatrix Delta(const DelayBlocks& blocks, double tau_p, double tau_s, Complex lambda) {
  const Eigen::Index d = blocks.A0.rows();
  ComplexMatrix M = lambda * ComplexMatrix::Identity(d, d);
  M -= blocks.A0.cast<Complex>();
  M -= std::exp(-lambda * tau_p) * blocks.Ap.cast<Complex>();
  M -= std::exp(-lambda * tau_s) * blocks.As.cast<Complex>();
  return M;
}

// Newton on det Delta from lambda0.
CharacteristicRoot Refine(const DelayBlocks& blocks,
                          double tau_p,
                          double tau_s,
                          Complex lambda0,
                          const DelayRootOptions& options) {
  const Eigen::Index d = blocks.A0.rows();
  CharacteristicRoot root;
  root.generator_estimate = lambda0;
  Complex lambda = lambda0;
  for (int k = 0; k < options.newton_iterations; ++k) {
    const ComplexMatrix M = Delta(blocks, tau_p, tau_s, lambda);
    ComplexMatrix dM = ComplexMatrix::Identity(d, d);
    dM += tau_p * std::exp(-lambda * tau_p) * blocks.Ap.cast<Complex>();
    dM += tau_s * std::exp(-lambda * tau_s) * blocks.As.cast<Complex>();
    const Eigen::PartialPivLU<ComplexMatrix> lu(M);
    const Complex trace = lu.solve(dM).trace();
    if (!std::isfinite(trace.real()) || !std::isfinite(trace.imag())) {
      // Delta singular to working precision: lambda is a root.
      root.newton_step = 0.0;
      root.converged = true;
      break;
    }
    const Complex step = 1.0 / trace;
    lambda -= step;
    root.newton_step = std::abs(step);
    if (root.newton_step <= options.newton_tol * (1.0 + std::abs(lambda))) {
      root.converged = true;
      break;
    }
  }
  // A real root stays real under Newton from a real start; clean the sign of
  // a zero imaginary part so that it counts as the upper half-plane.
  if (lambda.imag() == 0.0) lambda = Complex(lambda.real(), 0.0);
  root.lambda = lambda;
  return root;
}

// The collocation matrix of the infinitesimal generator (see the header).
Eigen::MatrixXd GeneratorMatrix(const DelayBlocks& blocks, double tau_p, double tau_s, int n) {
  const Eigen::Index d = blocks.A0.rows();
  const double tau_max = std::max(tau_p, tau_s);
  const double pi = std::acos(-1.0);
  Eigen::VectorXd x(n + 1);
  Eigen::VectorXd c(n + 1);  // Trefethen's c_j (-1)^j
  Eigen::VectorXd w(n + 1);  // barycentric weights
  for (int j = 0; j <= n; ++j) {
    x[j] = std::cos(j * pi / n);
    const double end = (j == 0 || j == n) ? 2.0 : 1.0;
    const double sign = j % 2 == 0 ? 1.0 : -1.0;
    c[j] = end * sign;
    w[j] = sign / end;
  }
  // Chebyshev differentiation matrix (Trefethen, Spectral Methods in
  // MATLAB, SIAM 2000, ch. 6), diagonal by the negative-sum trick.
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(n + 1, n + 1);
  for (int i = 0; i <= n; ++i) {
    double row_sum = 0.0;
    for (int j = 0; j <= n; ++j) {
      if (i == j) continue;
      D(i, j) = c[i] / (c[j] * (x[i] - x[j]));
      row_sum += D(i, j);
    }
    D(i, i) = -row_sum;
  }
  // Lagrange basis at x* = 1 - 2 tau / tau_max (theta = -tau).
  auto basis = [&](double tau) {
    Eigen::VectorXd l = Eigen::VectorXd::Zero(n + 1);
    const double xs = 1.0 - 2.0 * tau / tau_max;
    double denominator = 0.0;
    for (int j = 0; j <= n; ++j) {
      if (xs == x[j]) {
        l.setZero();
        l[j] = 1.0;
        return l;
      }
      l[j] = w[j] / (xs - x[j]);
      denominator += l[j];
    }
    return Eigen::VectorXd(l / denominator);
  };
  const Eigen::VectorXd lp = basis(tau_p);
  const Eigen::VectorXd ls = basis(tau_s);
  const Eigen::Index size = d * (n + 1);
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(size, size);
  G.topLeftCorner(d, d) = blocks.A0;
  for (int k = 0; k <= n; ++k) {
    G.block(0, d * k, d, d) += lp[k] * blocks.Ap + ls[k] * blocks.As;
  }
  const double scale = 2.0 / tau_max;
  for (int j = 1; j <= n; ++j) {
    for (int k = 0; k <= n; ++k) {
      const double value = scale * D(j, k);
      for (Eigen::Index i = 0; i < d; ++i) G(d * j + i, d * k + i) = value;
    }
  }
  return G;
}

}  // namespace

DelayBlocks SplitJacobianByDelay(const Eigen::MatrixXd& J, int agent_dims) {
  const Eigen::Index d = J.rows();
  if (J.cols() != d || agent_dims < 0 || agent_dims > d) {
    throw std::invalid_argument("SplitJacobianByDelay: need a square Jacobian and 0 <= " +
                                std::string("agent_dims <= its size"));
  }
  const Eigen::Index np = agent_dims;
  const Eigen::Index ns = d - np;
  DelayBlocks blocks;
  blocks.A0 = Eigen::MatrixXd::Zero(d, d);
  blocks.Ap = Eigen::MatrixXd::Zero(d, d);
  blocks.As = Eigen::MatrixXd::Zero(d, d);
  blocks.A0.topLeftCorner(np, np) = J.topLeftCorner(np, np);
  blocks.A0.bottomRightCorner(ns, ns) = J.bottomRightCorner(ns, ns);
  blocks.Ap.topRightCorner(np, ns) = J.topRightCorner(np, ns);
  blocks.As.bottomLeftCorner(ns, np) = J.bottomLeftCorner(ns, np);
  return blocks;
}

DelayBlocks GameDelayBlocks(const GameParameters& params, const GameState& state) {
  return SplitJacobianByDelay(FieldJacobian(params, state), 2 * state.M());
}

std::complex<double> CharacteristicDeterminant(const DelayBlocks& blocks,
                                               double tau_p,
                                               double tau_s,
                                               std::complex<double> lambda) {
  Validate(blocks, tau_p, tau_s);
  return Delta(blocks, tau_p, tau_s, lambda).determinant();
}

std::vector<CharacteristicRoot> RightmostCharacteristicRoots(const DelayBlocks& blocks,
                                                             double tau_p,
                                                             double tau_s,
                                                             const DelayRootOptions& options) {
  Validate(blocks, tau_p, tau_s);
  if (options.chebyshev_degree < 2 || options.count < 1) {
    throw std::invalid_argument("delay stability: chebyshev_degree must be >= 2 and count >= 1");
  }
  const double tau_max = std::max(tau_p, tau_s);
  const Eigen::MatrixXd G = tau_max > 0.0
                                ? GeneratorMatrix(blocks, tau_p, tau_s, options.chebyshev_degree)
                                : Eigen::MatrixXd(blocks.A0 + blocks.Ap + blocks.As);
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(G, /*computeEigenvectors=*/false);
  std::vector<Complex> eigenvalues;
  for (Eigen::Index k = 0; k < solver.eigenvalues().size(); ++k) {
    const Complex value = solver.eigenvalues()[k];
    if (value.imag() >= 0.0) eigenvalues.push_back(value);
  }
  std::sort(eigenvalues.begin(), eigenvalues.end(), [](Complex a, Complex b) {
    return a.real() > b.real();
  });
  const std::size_t candidates = std::min<std::size_t>(
      eigenvalues.size(),
      static_cast<std::size_t>(kCandidateFactor * options.count + kCandidateSpare));
  std::vector<CharacteristicRoot> roots;
  for (std::size_t k = 0; k < candidates; ++k) {
    CharacteristicRoot root = Refine(blocks, tau_p, tau_s, eigenvalues[k], options);
    // Newton from a far-left collocation eigenvalue (the spectrum's poorly
    // resolved part) may wander off without converging: such a start
    // approximates no root, and is dropped.
    if (!root.converged) continue;
    if (root.lambda.imag() < 0.0) root.lambda = std::conj(root.lambda);
    const bool duplicate =
        std::any_of(roots.begin(), roots.end(), [&](const CharacteristicRoot& r) {
          return std::abs(r.lambda - root.lambda) <=
                 kSameRootTolerance * (1.0 + std::abs(root.lambda));
        });
    if (!duplicate) roots.push_back(root);
  }
  std::sort(
      roots.begin(), roots.end(), [](const CharacteristicRoot& a, const CharacteristicRoot& b) {
        return a.lambda.real() > b.lambda.real();
      });
  if (roots.size() > static_cast<std::size_t>(options.count)) roots.resize(options.count);
  return roots;
}

DelayScan ScanTotalDelay(const DelayBlocks& blocks,
                         double tau_lo,
                         double tau_hi,
                         int points,
                         const DelayScanOptions& options) {
  if (!std::isfinite(tau_lo) || !std::isfinite(tau_hi) || tau_lo < 0.0 || !(tau_hi > tau_lo)) {
    throw std::invalid_argument("delay scan: need 0 <= tau_lo < tau_hi, both finite");
  }
  if (points < 2) throw std::invalid_argument("delay scan: need at least 2 points");
  const auto rightmost = [&](double tau) {
    const std::vector<CharacteristicRoot> roots =
        RightmostCharacteristicRoots(blocks, tau, 0.0, options.roots);
    if (roots.empty()) {
      throw std::runtime_error("delay scan: no characteristic root converged at tau = " +
                               std::to_string(tau));
    }
    return roots;
  };
  DelayScan scan;
  const auto cancelled = [&] {
    if (options.cancel && options.cancel()) scan.cancelled = true;
    return scan.cancelled;
  };
  for (int k = 0; k < points; ++k) {
    if (cancelled()) return scan;
    const double tau = tau_lo + (tau_hi - tau_lo) * k / (points - 1);
    scan.loci.push_back({tau, rightmost(tau)});
  }
  for (std::size_t k = 0; k + 1 < scan.loci.size(); ++k) {
    double lo = scan.loci[k].tau;
    double hi = scan.loci[k + 1].tau;
    const double re_lo = scan.loci[k].roots.front().lambda.real();
    const double re_hi = scan.loci[k + 1].roots.front().lambda.real();
    if ((re_lo < 0.0) == (re_hi < 0.0)) continue;
    Complex at_crossing = scan.loci[k + 1].roots.front().lambda;
    while (hi - lo > options.tau_tol * (1.0 + hi)) {
      if (cancelled()) return scan;
      const double mid = 0.5 * (lo + hi);
      const Complex lambda = rightmost(mid).front().lambda;
      if ((lambda.real() < 0.0) == (re_lo < 0.0)) {
        lo = mid;
      } else {
        hi = mid;
        at_crossing = lambda;
      }
    }
    scan.crossings.push_back({0.5 * (lo + hi), at_crossing.imag(), re_lo < 0.0});
  }
  return scan;
}

}  // namespace covgame
