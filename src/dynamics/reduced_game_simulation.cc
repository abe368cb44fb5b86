// Time integration of the reduced 1-D game; see
// include/covgame/dynamics/reduced_game_simulation.h.
#include "covgame/dynamics/reduced_game_simulation.h"

#include <algorithm>
#include <stdexcept>

#include "covgame/game/reduced_game.h"

namespace covgame {

Eigen::Vector2d ReducedGameField(const ReducedGameParameters& params, double p, double s) {
  return EvaluateReducedGame(params.a, params.b, params.sigma, params.k_p, params.k_s, p, s).field;
}

ReducedSimulationResult SimulateReducedGame(const ReducedGameParameters& params,
                                            double p0,
                                            double s0,
                                            const ReducedSimulationOptions& options) {
  // Validates the parameters (throws std::invalid_argument) before integrating.
  (void)AnalyzeReducedGame(params.a, params.b, params.sigma, params.k_p, params.k_s);

  OdeOptions ode;
  ode.t_start = 0.0;
  ode.t_end = options.t_end;
  ode.output_dt = options.output_dt;
  ode.rtol = options.rtol;
  ode.atol = options.atol;
  ode.convergence_tol = options.convergence_tol;

  const OdeField field = [&params](double /*t*/, const OdeVector& x, OdeVector& dxdt) {
    Eigen::Vector2d f;
    try {
      f = ReducedGameField(params, x[0], x[1]);
    } catch (const std::domain_error& error) {
      // Mass underflow: report through the integrator's failure channel.
      throw std::invalid_argument(error.what());
    }
    dxdt.resize(2);
    dxdt[0] = f[0];
    dxdt[1] = f[1];
  };
  ReducedSimulationResult result;
  OdeVector x0(2);
  x0[0] = p0;
  x0[1] = s0;
  const OdeSummary summary =
      IntegrateDormandPrince(field, x0, ode, [&result](double t, const OdeVector& x) {
        result.t.push_back(t);
        result.p.push_back(x[0]);
        result.s.push_back(x[1]);
      });
  result.status = summary.status;
  result.reason = summary.reason;
  result.t_final = summary.t_final;

  const double t_tail = result.t_final - kReducedTailFraction * (result.t_final - ode.t_start);
  double p_min = 0, p_max = 0, s_min = 0, s_max = 0;
  bool first = true;
  for (std::size_t k = 0; k < result.t.size(); ++k) {
    if (result.t[k] < t_tail) continue;
    if (first) {
      p_min = p_max = result.p[k];
      s_min = s_max = result.s[k];
      first = false;
    }
    p_min = std::min(p_min, result.p[k]);
    p_max = std::max(p_max, result.p[k]);
    s_min = std::min(s_min, result.s[k]);
    s_max = std::max(s_max, result.s[k]);
  }
  result.tail_amplitude_p = 0.5 * (p_max - p_min);
  result.tail_amplitude_s = 0.5 * (s_max - s_min);
  return result;
}

}  // namespace covgame
