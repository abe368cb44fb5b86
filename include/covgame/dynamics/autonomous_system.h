// Autonomous vector fields x' = F(x) with their Jacobians, one-parameter
// families of them, and the two games as such fields: the interface that
// Simulate (simulation.h), the periodic-orbit solvers, the Hopf analysis
// and the bifurcation diagram (covgame/analysis) share.
#pragma once

#include <Eigen/Core>
#include <functional>

#include "covgame/game/game.h"

namespace covgame {

// An autonomous vector field and its Jacobian. `field` and `jacobian` may
// throw std::invalid_argument or std::domain_error for a state outside their
// domain; the solvers below turn that into a status.
struct AutonomousSystem {
  std::function<Eigen::VectorXd(const Eigen::VectorXd&)> field;     // F(x)
  std::function<Eigen::MatrixXd(const Eigen::VectorXd&)> jacobian;  // DF(x)
  // Optional, for a member of a one-parameter family F(x, gamma) (used by
  // IntegrateWithSensitivities and the continuation of analysis/): dF/dgamma at x, given
  // x and f = F(x) (so a field linear in a gain can reuse f). Empty: the
  // continuation falls back to a central difference of the family in gamma.
  std::function<Eigen::VectorXd(const Eigen::VectorXd& x, const Eigen::VectorXd& f)>
      parameter_derivative;
};

// A one-parameter family of fields, gamma -> F(., gamma).
using SystemFamily = std::function<AutonomousSystem(double gamma)>;

// The 2-D game at fixed parameters, in GameState::Flatten() layout:
// F = GameField, DF = FieldJacobian (analytic, derivatives.h).
AutonomousSystem MakeGameSystem(const GameParameters& params, int M, int N);

// The reduced 1-D game on [a, b] (reduced_game.h), state (p, s):
// F = EvaluateReducedGame(...).field, DF = its exact Jacobian.
AutonomousSystem MakeReducedGameSystem(double a, double b, double sigma, double k_p, double k_s);

// The games as families in the gain ratio gamma = k_p / k_s at fixed k_s
// (params.k_s, resp. k_s): F(x, gamma) = [gamma k_s (C^p - P); k_s (C^s - S)],
// so dF/dgamma = [k_s (C^p - P); 0] = [F_p / gamma; 0] exactly (the agents'
// block of the field divided by gamma); each member carries that
// parameter_derivative. params.k_p is ignored.
SystemFamily GameGammaFamily(const GameParameters& params, int M, int N);
SystemFamily ReducedGameGammaFamily(double a, double b, double sigma, double k_s);

// The reduced 1-D game of the paper's Section 4 (reduced_game.h): one agent p
// and one adversary s on the interval domain [a, b].
struct ReducedGameParameters {
  double a = 0.0;  // interval domain [a, b], a < b
  double b = 1.0;
  double sigma = 1.0;  // adversary's Gaussian width, > 0
  double k_p = 1.0;    // gains, > 0 (units 1/time)
  double k_s = 1.0;
};

// (pdot, sdot) at (p, s): EvaluateReducedGame(...).field (eq. 2d). Same
// errors as EvaluateReducedGame.
Eigen::Vector2d ReducedGameField(const ReducedGameParameters& params, double p, double s);

}  // namespace covgame
