// The eigenvalues of J(gamma), their loci and the crossings of the imaginary
// axis; see include/covgame/analysis/stability.h.
#include "covgame/analysis/stability.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

#include "covgame/game/derivatives.h"
#include "internal/csv.h"
#include "internal/number_format.h"

namespace covgame {
namespace {

// Real parts sorted in decreasing order (with multiplicity).
std::vector<double> SortedRealParts(const Eigen::VectorXcd& eigenvalues) {
  std::vector<double> re(static_cast<std::size_t>(eigenvalues.size()));
  for (Eigen::Index k = 0; k < eigenvalues.size(); ++k) {
    re[static_cast<std::size_t>(k)] = eigenvalues[k].real();
  }
  std::sort(re.begin(), re.end(), std::greater<>());
  return re;
}

}  // namespace

std::string CrossingDirection(int unstable_below, int unstable_above) {
  const bool decreasing = unstable_below > unstable_above;
  const std::string way = decreasing ? "as_gamma_decreases" : "as_gamma_increases";
  // Stable on one side (no unstable eigenvalue): a change of stability.
  if (std::min(unstable_below, unstable_above) == 0) return "stable_to_unstable_" + way;
  // Unstable on both sides (a saddle): only the count changes.
  return "more_unstable_" + way;
}

namespace {

int CountUnstable(const Eigen::VectorXcd& eigenvalues) {
  int n = 0;
  for (Eigen::Index k = 0; k < eigenvalues.size(); ++k) n += eigenvalues[k].real() > 0.0;
  return n;
}

// Bisection depth limit when one sample interval holds several crossings.
constexpr int kMaxRefineDepth = 40;

class CrossingLocator {
 public:
  CrossingLocator(const GammaSpectrum& spectrum, double gamma_tolerance)
      : spectrum_(spectrum), gamma_tolerance_(gamma_tolerance) {}

  // Finds the crossings in [lo, hi] given the unstable counts at both ends.
  void Locate(
      double lo, double hi, int n_lo, int n_hi, int depth, std::vector<Bifurcation>& out) const {
    if (n_lo == n_hi) return;
    const int change = std::abs(n_hi - n_lo);
    // The (min + 1)-th largest real part changes sign on [lo, hi].
    const std::size_t k = static_cast<std::size_t>(std::min(n_lo, n_hi));
    auto r_k = [&](double gamma) { return SortedRealParts(spectrum_(gamma))[k]; };
    if (change <= 2) {
      std::uintmax_t max_iter = 200;
      auto done = [this](double a, double b) { return b - a <= gamma_tolerance_; };
      const std::pair<double, double> bracket =
          boost::math::tools::toms748_solve(r_k, lo, hi, r_k(lo), r_k(hi), done, max_iter);
      const double gamma = 0.5 * (bracket.first + bracket.second);
      Bifurcation crossing = Classify(gamma, r_k(gamma));
      const int accounted = crossing.type == "hopf" ? 2 : 1;
      if (accounted == change || depth >= kMaxRefineDepth) {
        crossing.unstable_below = n_lo;
        crossing.unstable_above = n_hi;
        crossing.direction = CrossingDirection(n_lo, n_hi);
        out.push_back(crossing);
        return;
      }
    }
    // Several crossings in one interval: split it.
    const double mid = 0.5 * (lo + hi);
    const int n_mid = CountUnstable(spectrum_(mid));
    Locate(lo, mid, n_lo, n_mid, depth + 1, out);
    Locate(mid, hi, n_mid, n_hi, depth + 1, out);
  }

 private:
  // The eigenvalue whose real part is r (the crossing one) at gamma.
  Bifurcation Classify(double gamma, double r) const {
    const Eigen::VectorXcd lambda = spectrum_(gamma);
    Eigen::Index best = 0;
    for (Eigen::Index j = 1; j < lambda.size(); ++j) {
      if (std::abs(lambda[j].real() - r) < std::abs(lambda[best].real() - r)) best = j;
    }
    const double radius = lambda.cwiseAbs().maxCoeff();
    Bifurcation crossing;
    crossing.gamma = gamma;
    crossing.real_part = lambda[best].real();
    const double omega = std::abs(lambda[best].imag());
    if (omega > kRealEigenvalueImagTolerance * radius) {
      crossing.type = "hopf";
      crossing.omega = omega;
    } else {
      crossing.type = "real";
      crossing.omega = 0.0;
    }
    return crossing;
  }

  const GammaSpectrum& spectrum_;
  double gamma_tolerance_;
};

}  // namespace

Eigen::MatrixXd CentroidOffsetJacobian(const GameParameters& params, const GameState& state) {
  GameParameters unit = params;
  unit.k_p = 1.0;
  unit.k_s = 1.0;
  return FieldJacobian(unit, state);
}

Eigen::VectorXcd SortedEigenvalues(const Eigen::MatrixXd& J) {
  Eigen::VectorXcd lambda =
      Eigen::EigenSolver<Eigen::MatrixXd>(J, /*computeEigenvectors=*/false).eigenvalues();
  std::sort(lambda.data(),
            lambda.data() + lambda.size(),
            [](const std::complex<double>& a, const std::complex<double>& b) {
              if (a.real() != b.real()) return a.real() > b.real();
              return a.imag() > b.imag();
            });
  return lambda;
}

Eigen::VectorXcd JacobianEigenvaluesAtGamma(const Eigen::MatrixXd& D,
                                            int agent_coordinates,
                                            double gamma,
                                            double k_s) {
  if (D.rows() != D.cols() || agent_coordinates < 0 || agent_coordinates > D.rows()) {
    throw std::invalid_argument(
        "JacobianEigenvaluesAtGamma: D must be square with at least "
        "agent_coordinates rows");
  }
  Eigen::MatrixXd J = k_s * D;
  J.topRows(agent_coordinates) *= gamma;
  return SortedEigenvalues(J);
}

std::vector<double> LogGammaGrid(double lo, double hi, int points) {
  if (!(lo > 0.0) || !(hi > lo) || !std::isfinite(hi) || points < 2) {
    throw std::invalid_argument("gamma grid: need 0 < lo < hi (finite) and at least 2 points");
  }
  std::vector<double> grid(static_cast<std::size_t>(points));
  const double log_lo = std::log(lo);
  const double log_hi = std::log(hi);
  for (int k = 0; k < points; ++k) {
    grid[static_cast<std::size_t>(k)] = std::exp(log_lo + (log_hi - log_lo) * k / (points - 1.0));
  }
  grid.front() = lo;
  grid.back() = hi;
  return grid;
}

std::vector<Bifurcation> LocateCrossings(const GammaSpectrum& spectrum,
                                         const std::vector<EigenvalueLociPoint>& loci,
                                         double gamma_tolerance) {
  for (std::size_t k = 0; k < loci.size(); ++k) {
    if (!(loci[k].gamma > 0.0) || (k > 0 && !(loci[k].gamma > loci[k - 1].gamma))) {
      throw std::invalid_argument(
          "LocateCrossings: the gamma samples must be positive and "
          "increasing");
    }
  }
  if (!(gamma_tolerance > 0.0)) {
    throw std::invalid_argument("LocateCrossings: gamma_tolerance must be positive");
  }
  const CrossingLocator locator(spectrum, gamma_tolerance);
  std::vector<Bifurcation> crossings;
  for (std::size_t k = 1; k < loci.size(); ++k) {
    locator.Locate(loci[k - 1].gamma,
                   loci[k].gamma,
                   CountUnstable(loci[k - 1].eigenvalues),
                   CountUnstable(loci[k].eigenvalues),
                   0,
                   crossings);
  }
  return crossings;
}

GammaScan ScanGamma(const Eigen::MatrixXd& D,
                    int agent_coordinates,
                    double k_s,
                    const std::vector<double>& gamma_grid) {
  for (std::size_t k = 0; k < gamma_grid.size(); ++k) {
    if (!(gamma_grid[k] > 0.0) || (k > 0 && !(gamma_grid[k] > gamma_grid[k - 1]))) {
      throw std::invalid_argument("ScanGamma: the gamma grid must be positive and increasing");
    }
  }
  const GammaSpectrum spectrum = [&](double gamma) {
    return JacobianEigenvaluesAtGamma(D, agent_coordinates, gamma, k_s);
  };
  GammaScan scan;
  scan.loci.reserve(gamma_grid.size());
  for (double gamma : gamma_grid) scan.loci.push_back({gamma, spectrum(gamma)});
  scan.bifurcations = LocateCrossings(spectrum, scan.loci);
  return scan;
}

}  // namespace covgame
