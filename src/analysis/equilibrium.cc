// Newton's method for equilibria and the local Nash test; see
// include/covgame/analysis/equilibrium.h.
#include "covgame/analysis/equilibrium.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "covgame/game/derivatives.h"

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
    case NewtonStatus::kCancelled:
      return "cancelled";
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
  const auto cancelled = [&] {
    if (!options.cancel || !options.cancel()) return false;
    result.status = NewtonStatus::kCancelled;
    result.reason = "cancelled after " + std::to_string(result.iterations) +
                    " iterations (residual " + FormatDouble(result.residual) + ")";
    return true;
  };

  while (true) {
    if (result.residual <= options.residual_tol) {
      result.status = NewtonStatus::kConverged;
      return result;
    }
    if (cancelled()) return result;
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
      if (cancelled()) return result;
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

}  // namespace covgame
