// The reduced 1-D game of the paper's Section 4 as a simulatable scenario:
// one agent p and one adversary s on the interval domain [a, b], integrated
// with the same Dormand-Prince 5(4) integrator as the 2-D game
// (ode_integrator.h). The field is the exact closed form of
// EvaluateReducedGame (reduced_game.h):
//
//   pdot = k_p (c^p(s) - p),  sdot = k_s (c^s(p, s) - s)          (eq. 2d)
//
// with erf / incomplete-gamma interval moments: no quadrature, no grid.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "covgame/dynamics/ode_integrator.h"

namespace covgame {

struct ReducedGameParameters {
  double a = 0.0;  // interval domain [a, b], a < b
  double b = 1.0;
  double sigma = 1.0;  // adversary's Gaussian width, > 0
  double k_p = 1.0;    // gains, > 0 (units 1/time)
  double k_s = 1.0;
};

// (pdot, sdot) at (p, s). Same errors as EvaluateReducedGame.
Eigen::Vector2d ReducedGameField(const ReducedGameParameters& params, double p, double s);

struct ReducedSimulationOptions {
  double t_end = 1000.0;
  double output_dt = 0.1;
  double rtol = 1e-10;
  double atol = 1e-10;
  double convergence_tol = 1e-9;  // ||f||_inf; 0 disables
};

struct ReducedSimulationResult {
  OdeStatus status = OdeStatus::kFailed;
  std::string reason;
  double t_final = 0.0;
  std::vector<double> t, p, s;  // samples at t_start + k output_dt
  // Half the peak-to-peak range of p and of s over the tail: the samples with
  // t >= t_final - kReducedTailFraction (t_final - t_0), i.e. the last 10% of
  // the run. ~0 for a converged run, the cycle's amplitude for a limit cycle.
  double tail_amplitude_p = 0.0;
  double tail_amplitude_s = 0.0;
};

inline constexpr double kReducedTailFraction = 0.1;

// Integrates from (p0, s0). A field failure (the Gaussian mass in [a, b]
// underflowing when s leaves it by ~37 sigma) ends the run with kFailed.
// Throws std::invalid_argument for invalid parameters or options.
ReducedSimulationResult SimulateReducedGame(const ReducedGameParameters& params,
                                            double p0,
                                            double s0,
                                            const ReducedSimulationOptions& options = {});

}  // namespace covgame
