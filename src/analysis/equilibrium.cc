// Newton's method for equilibria, the local Nash test, and the eigenvalue
// loci of the Jacobian versus gamma; see include/covgame/analysis/equilibrium.h.
#include "covgame/analysis/equilibrium.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "covgame/game/derivatives.h"
#include "internal/csv.h"
#include "internal/number_format.h"

namespace covgame {
namespace {

// Field at x, or nullopt when x has no partition (EvaluateGame throws
// std::invalid_argument for an agent outside Omega or coincident agents).
std::optional<Eigen::VectorXd> TryField(const GameParameters& params,
                                        const Eigen::VectorXd& x,
                                        int M,
                                        int N) {
  try {
    return GameField(params, GameState::Unflatten(x, M, N));
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

std::string FormatDouble(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

// Real parts sorted in decreasing order (with multiplicity).
std::vector<double> SortedRealParts(const Eigen::VectorXcd& eigenvalues) {
  std::vector<double> re(static_cast<std::size_t>(eigenvalues.size()));
  for (Eigen::Index k = 0; k < eigenvalues.size(); ++k) {
    re[static_cast<std::size_t>(k)] = eigenvalues[k].real();
  }
  std::sort(re.begin(), re.end(), std::greater<>());
  return re;
}

int CountUnstable(const Eigen::VectorXcd& eigenvalues) {
  int n = 0;
  for (Eigen::Index k = 0; k < eigenvalues.size(); ++k) n += eigenvalues[k].real() > 0.0;
  return n;
}

// Bisection depth limit when one grid interval holds several crossings.
constexpr int kMaxRefineDepth = 40;

class CrossingLocator {
 public:
  CrossingLocator(const Eigen::MatrixXd& D, int agent_coordinates, double k_s)
      : D_(D), agent_coordinates_(agent_coordinates), k_s_(k_s) {}

  Eigen::VectorXcd Eigenvalues(double gamma) const {
    return JacobianEigenvaluesAtGamma(D_, agent_coordinates_, gamma, k_s_);
  }

  // Finds the crossings in [lo, hi] given the unstable counts at both ends.
  void Locate(
      double lo, double hi, int n_lo, int n_hi, int depth, std::vector<Bifurcation>& out) const {
    if (n_lo == n_hi) return;
    const int change = std::abs(n_hi - n_lo);
    // The (min + 1)-th largest real part changes sign on [lo, hi].
    const std::size_t k = static_cast<std::size_t>(std::min(n_lo, n_hi));
    auto r_k = [&](double gamma) { return SortedRealParts(Eigenvalues(gamma))[k]; };
    if (change <= 2) {
      std::uintmax_t max_iter = 200;
      auto done = [](double a, double b) { return b - a <= kBifurcationGammaTolerance; };
      const std::pair<double, double> bracket =
          boost::math::tools::toms748_solve(r_k, lo, hi, r_k(lo), r_k(hi), done, max_iter);
      const double gamma = 0.5 * (bracket.first + bracket.second);
      Bifurcation crossing = Classify(gamma, r_k(gamma));
      const int accounted = crossing.type == "hopf" ? 2 : 1;
      if (accounted == change || depth >= kMaxRefineDepth) {
        crossing.unstable_below = n_lo;
        crossing.unstable_above = n_hi;
        crossing.direction = n_lo > n_hi ? "stable_to_unstable_as_gamma_decreases"
                                         : "stable_to_unstable_as_gamma_increases";
        out.push_back(crossing);
        return;
      }
    }
    // Several crossings in one interval: split it.
    const double mid = 0.5 * (lo + hi);
    const int n_mid = CountUnstable(Eigenvalues(mid));
    Locate(lo, mid, n_lo, n_mid, depth + 1, out);
    Locate(mid, hi, n_mid, n_hi, depth + 1, out);
  }

 private:
  // The eigenvalue whose real part is r (the crossing one) at gamma.
  Bifurcation Classify(double gamma, double r) const {
    const Eigen::VectorXcd lambda = Eigenvalues(gamma);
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

  const Eigen::MatrixXd& D_;
  int agent_coordinates_;
  double k_s_;
};

}  // namespace

const char* ToString(NewtonStatus status) {
  switch (status) {
    case NewtonStatus::kConverged:
      return "converged";
    case NewtonStatus::kMaxIterations:
      return "max_iterations";
    case NewtonStatus::kSingularJacobian:
      return "singular_jacobian";
    case NewtonStatus::kLeftDomain:
      return "left_domain";
    case NewtonStatus::kLineSearchFailed:
      return "line_search_failed";
  }
  return "unknown";
}

const char* ToString(NashClass nash) {
  switch (nash) {
    case NashClass::kLocalNash:
      return "local_nash";
    case NashClass::kNotNash:
      return "not_nash";
    case NashClass::kDegenerate:
      return "degenerate";
  }
  return "unknown";
}

NewtonResult SolveEquilibrium(const GameParameters& params,
                              const GameState& start,
                              const NewtonOptions& options) {
  if (!(options.residual_tol > 0.0) || options.max_iterations < 0 ||
      !(options.armijo > 0.0 && options.armijo < 0.5) || !(options.min_step_length > 0.0)) {
    throw std::invalid_argument(
        "SolveEquilibrium: need residual_tol > 0, max_iterations >= 0, 0 < armijo < 0.5, "
        "min_step_length > 0");
  }
  const int M = start.M();
  const int N = start.N();
  NewtonResult result;
  result.state = start;
  Eigen::VectorXd x = start.Flatten();
  std::optional<Eigen::VectorXd> f = TryField(params, x, M, N);
  if (!f) {
    result.status = NewtonStatus::kLeftDomain;
    result.reason =
        "the start state has no Voronoi partition (agent outside the domain or "
        "coincident agents)";
    result.residual = std::numeric_limits<double>::infinity();
    result.residual_history.push_back(result.residual);
    return result;
  }
  result.residual = f->lpNorm<Eigen::Infinity>();
  result.residual_history.push_back(result.residual);

  while (true) {
    if (result.residual <= options.residual_tol) {
      result.status = NewtonStatus::kConverged;
      return result;
    }
    if (result.iterations >= options.max_iterations) {
      result.status = NewtonStatus::kMaxIterations;
      result.reason = "no convergence in " + std::to_string(options.max_iterations) +
                      " iterations (residual " + FormatDouble(result.residual) + ")";
      return result;
    }
    const Eigen::MatrixXd J = FieldJacobian(params, GameState::Unflatten(x, M, N));
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(J);
    const double rcond = lu.rcond();
    if (!(rcond >= kSingularRcond)) {
      result.status = NewtonStatus::kSingularJacobian;
      result.reason = "Jacobian reciprocal condition number " + FormatDouble(rcond) + " < " +
                      FormatDouble(kSingularRcond);
      return result;
    }
    const Eigen::VectorXd d = lu.solve(-*f);
    const double phi = 0.5 * f->squaredNorm();
    double t = 1.0;
    bool any_inside = false;
    bool accepted = false;
    while (t >= options.min_step_length) {
      const Eigen::VectorXd trial = x + t * d;
      const std::optional<Eigen::VectorXd> f_trial = TryField(params, trial, M, N);
      if (f_trial) {
        any_inside = true;
        if (0.5 * f_trial->squaredNorm() <= (1.0 - 2.0 * options.armijo * t) * phi) {
          x = trial;
          f = f_trial;
          accepted = true;
          break;
        }
      }
      t *= 0.5;
    }
    if (!accepted) {
      result.status = any_inside ? NewtonStatus::kLineSearchFailed : NewtonStatus::kLeftDomain;
      result.reason =
          any_inside ? "no step length >= " + FormatDouble(options.min_step_length) +
                           " decreases ||f||^2 (residual " + FormatDouble(result.residual) + ")"
                     : "every trial point of the line search lies outside the domain of "
                       "the partition";
      return result;
    }
    ++result.iterations;
    result.state = GameState::Unflatten(x, M, N);
    result.residual = f->lpNorm<Eigen::Infinity>();
    result.residual_history.push_back(result.residual);
  }
}

NashClassification ClassifyNash(const GameParameters& params, const GameState& state) {
  const int M = state.M();
  const int N = state.N();
  const Eigen::MatrixXd hessian = HessianH(params, state);
  auto block_eigenvalues = [](const Eigen::MatrixXd& block) -> Eigen::VectorXd {
    const Eigen::MatrixXd symmetric = 0.5 * (block + block.transpose());
    return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(symmetric, Eigen::EigenvaluesOnly)
        .eigenvalues();
  };
  NashClassification out;
  out.pp_eigenvalues = block_eigenvalues(hessian.topLeftCorner(2 * M, 2 * M));
  out.ss_eigenvalues = block_eigenvalues(hessian.bottomRightCorner(2 * N, 2 * N));
  out.pp_tolerance = kNashRelativeTolerance * out.pp_eigenvalues.cwiseAbs().maxCoeff();
  out.ss_tolerance = kNashRelativeTolerance * out.ss_eigenvalues.cwiseAbs().maxCoeff();
  // H_pp must be > 0 (agents minimise), H_ss < 0 (adversaries maximise).
  const bool pp_wrong = out.pp_eigenvalues.minCoeff() < -out.pp_tolerance;
  const bool ss_wrong = out.ss_eigenvalues.maxCoeff() > out.ss_tolerance;
  const bool pp_strict = out.pp_eigenvalues.minCoeff() > out.pp_tolerance;
  const bool ss_strict = out.ss_eigenvalues.maxCoeff() < -out.ss_tolerance;
  if (pp_wrong || ss_wrong) {
    out.nash = NashClass::kNotNash;
  } else if (pp_strict && ss_strict) {
    out.nash = NashClass::kLocalNash;
  } else {
    out.nash = NashClass::kDegenerate;
  }
  return out;
}

Eigen::MatrixXd CentroidOffsetJacobian(const GameParameters& params, const GameState& state) {
  GameParameters unit = params;
  unit.k_p = 1.0;
  unit.k_s = 1.0;
  return FieldJacobian(unit, state);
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

GammaScan ScanGamma(const Eigen::MatrixXd& D,
                    int agent_coordinates,
                    double k_s,
                    const std::vector<double>& gamma_grid) {
  for (std::size_t k = 0; k < gamma_grid.size(); ++k) {
    if (!(gamma_grid[k] > 0.0) || (k > 0 && !(gamma_grid[k] > gamma_grid[k - 1]))) {
      throw std::invalid_argument("ScanGamma: the gamma grid must be positive and increasing");
    }
  }
  const CrossingLocator locator(D, agent_coordinates, k_s);
  GammaScan scan;
  scan.loci.reserve(gamma_grid.size());
  for (double gamma : gamma_grid) scan.loci.push_back({gamma, locator.Eigenvalues(gamma)});
  for (std::size_t k = 1; k < scan.loci.size(); ++k) {
    locator.Locate(scan.loci[k - 1].gamma,
                   scan.loci[k].gamma,
                   CountUnstable(scan.loci[k - 1].eigenvalues),
                   CountUnstable(scan.loci[k].eigenvalues),
                   0,
                   scan.bifurcations);
  }
  return scan;
}

std::string LociCsv(const std::vector<EigenvalueLociPoint>& loci) {
  std::string csv = "gamma,index,re,im\n";
  for (const EigenvalueLociPoint& point : loci) {
    for (Eigen::Index k = 0; k < point.eigenvalues.size(); ++k) {
      csv += internal::CsvRecord({internal::FormatShortest(point.gamma),
                                  std::to_string(k),
                                  internal::FormatShortest(point.eigenvalues[k].real()),
                                  internal::FormatShortest(point.eigenvalues[k].imag())}) +
             "\n";
    }
  }
  return csv;
}

AnalysisResult AnalyzeGame(const GameParameters& params,
                           const GameState& initial,
                           const SimulationOptions& simulation,
                           const std::optional<GameState>& start,
                           const AnalysisOptions& options) {
  if (!(options.presolve_tol > 0.0)) {
    throw std::invalid_argument("AnalyzeGame: presolve_tol must be > 0");
  }
  const std::vector<double> grid =
      LogGammaGrid(options.gamma_lo, options.gamma_hi, options.gamma_points);
  AnalysisResult result;
  if (start) {
    if (start->M() != initial.M() || start->N() != initial.N()) {
      throw std::invalid_argument("AnalyzeGame: the start state has " + std::to_string(start->M()) +
                                  " agents and " + std::to_string(start->N()) +
                                  " adversaries; the scenario has " + std::to_string(initial.M()) +
                                  " and " + std::to_string(initial.N()));
    }
    result.start_kind = StartKind::kGivenState;
    result.start = *start;
    result.start_description = "Newton from the given state";
    result.newton = SolveEquilibrium(params, result.start, options.newton);
  } else {
    SimulationOptions presolve = simulation;
    presolve.convergence_tol = options.presolve_tol;
    presolve.progress = false;
    SimulationResult run = Simulate(params, initial, presolve);
    const std::string run_line =
        std::string("simulation ") + ToString(run.status) + " at t = " + FormatDouble(run.t_final);
    if (run.status == SimulationStatus::kConverged) {
      result.start_kind = StartKind::kSimulationConverged;
      result.start = run.final_state;
      result.start_description = run_line + " (||f|| < " + FormatDouble(options.presolve_tol) +
                                 "); Newton from its final state";
      result.newton = SolveEquilibrium(params, result.start, options.newton);
    } else {
      // Not converged: the trajectory cycles, is slow, or failed. Newton from
      // the centre of the tail, then from the last state.
      result.start_kind = StartKind::kSimulationNotConverged;
      const std::optional<Eigen::VectorXd> tail_mean =
          TrajectoryTailMean(run.samples, kNewtonStartTailFraction);
      result.start =
          tail_mean ? GameState::Unflatten(*tail_mean, initial.M(), initial.N()) : run.final_state;
      result.start_description =
          run_line +
          ", not converged (cycle or slow transient); Newton from the average over "
          "the last quarter of the trajectory";
      result.newton = SolveEquilibrium(params, result.start, options.newton);
      if (result.newton.status != NewtonStatus::kConverged) {
        NewtonResult from_last = SolveEquilibrium(params, run.final_state, options.newton);
        if (from_last.status == NewtonStatus::kConverged) {
          result.start = run.final_state;
          result.start_description =
              run_line + ", not converged; Newton from the tail average failed (" +
              ToString(result.newton.status) + "), from the last state it converged";
          result.newton = std::move(from_last);
        }
      }
    }
    // The samples are kept: `covgame analyze` writes them as trajectory.csv
    // so that plot, animate and view work on an analyze directory.
    result.simulation = std::move(run);
  }
  result.gamma = params.k_p / params.k_s;
  if (result.newton.status != NewtonStatus::kConverged) return result;

  const GameState& equilibrium = result.newton.state;
  result.evaluation = EvaluateGame(params, equilibrium);
  result.nash = ClassifyNash(params, equilibrium);
  const Eigen::MatrixXd D = CentroidOffsetJacobian(params, equilibrium);
  result.eigenvalues = JacobianEigenvaluesAtGamma(D, 2 * equilibrium.M(), result.gamma, params.k_s);
  result.stable = result.eigenvalues.real().maxCoeff() < 0.0;
  result.scan = ScanGamma(D, 2 * equilibrium.M(), params.k_s, grid);
  return result;
}

}  // namespace covgame
