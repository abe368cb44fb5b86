// The games as autonomous systems; see include/covgame/dynamics/autonomous_system.h.
#include "covgame/dynamics/autonomous_system.h"

#include <cmath>

#include "covgame/game/derivatives.h"
#include "covgame/game/reduced_game.h"

namespace covgame {

AutonomousSystem MakeGameSystem(const GameParameters& params, int M, int N) {
  AutonomousSystem system;
  system.field = [params, M, N](const Eigen::VectorXd& x) {
    return GameField(params, GameState::Unflatten(x, M, N));
  };
  system.jacobian = [params, M, N](const Eigen::VectorXd& x) {
    return FieldJacobian(params, GameState::Unflatten(x, M, N));
  };
  return system;
}

AutonomousSystem MakeReducedGameSystem(double a, double b, double sigma, double k_p, double k_s) {
  // Validate once, so a bad parameter is an exception here and not a status later.
  AnalyzeReducedGame(a, b, sigma, k_p, k_s);
  AutonomousSystem system;
  system.field = [=](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return EvaluateReducedGame(a, b, sigma, k_p, k_s, x[0], x[1]).field;
  };
  system.jacobian = [=](const Eigen::VectorXd& x) -> Eigen::MatrixXd {
    return EvaluateReducedGame(a, b, sigma, k_p, k_s, x[0], x[1]).jacobian;
  };
  return system;
}

SystemFamily GameGammaFamily(const GameParameters& params, int M, int N) {
  return [params, M, N](double gamma) {
    GameParameters scaled = params;
    scaled.k_p = gamma * params.k_s;
    AutonomousSystem system = MakeGameSystem(scaled, M, N);
    // F_p = gamma k_s w^p_i (C^p - P) per agent: dF/dgamma = [F_p / gamma; 0].
    // With a speed limit, a saturated velocity u_max (c - p) / |c - p| does
    // not depend on gamma, so its rows of dF/dgamma are 0. Saturated rows are
    // recognised by |F_i| reaching u_max (to rounding: the saturation writes
    // (u_max / |u|) u, whose norm is u_max within a few ulps).
    const int agents = 2 * M;
    const double max_speed = params.agent_max_speed;
    system.parameter_derivative = [gamma, agents, max_speed](
                                      const Eigen::VectorXd&,
                                      const Eigen::VectorXd& f) -> Eigen::VectorXd {
      Eigen::VectorXd d = Eigen::VectorXd::Zero(f.size());
      d.head(agents) = f.head(agents) / gamma;
      if (std::isfinite(max_speed)) {
        constexpr double kSaturatedToRounding = 1.0 - 1e-14;
        for (int k = 0; k < agents; k += 2) {
          if (f.segment<2>(k).norm() >= kSaturatedToRounding * max_speed) {
            d.segment<2>(k).setZero();
          }
        }
      }
      return d;
    };
    return system;
  };
}

SystemFamily ReducedGameGammaFamily(double a, double b, double sigma, double k_s) {
  return [=](double gamma) {
    AutonomousSystem system = MakeReducedGameSystem(a, b, sigma, gamma * k_s, k_s);
    system.parameter_derivative = [gamma](const Eigen::VectorXd&,
                                          const Eigen::VectorXd& f) -> Eigen::VectorXd {
      return Eigen::Vector2d(f[0] / gamma, 0.0);
    };
    return system;
  };
}

Eigen::Vector2d ReducedGameField(const ReducedGameParameters& params, double p, double s) {
  return EvaluateReducedGame(params.a, params.b, params.sigma, params.k_p, params.k_s, p, s).field;
}

}  // namespace covgame
