// The (gamma, tau) stability chart of an equilibrium of the delayed 2-D
// game (docs/delay.md): for each gain ratio gamma = k_p / k_s (at fixed k_s)
// the critical total delay tau_p + tau_s at which the equilibrium first
// loses stability. The equilibrium does not depend on the gains (f = 0 iff
// C^p = P and C^s = S), so one equilibrium serves the whole chart; only the
// blocks A_0, A_p, A_s (delay_stability.h) scale with gamma.
#pragma once

#include <optional>
#include <vector>

#include "covgame/analysis/delay_stability.h"
#include "covgame/game/game.h"

namespace covgame {

struct DelayChartColumn {
  double gamma = 0.0;
  double re_without_delay = 0.0;  // max Re lambda at tau = 0
  // The first destabilising crossing in the scanned delays (ScanTotalDelay):
  // the critical delay and its frequency. Empty when the equilibrium is
  // unstable without delay or stays stable over the whole range.
  std::optional<DelayCrossing> critical;
  std::vector<DelayCrossing> crossings;  // all crossings found in the range
};

// One column per gamma: ScanTotalDelay over [tau_lo, tau_hi] at tau_points
// points with params.k_p = gamma params.k_s. Throws std::invalid_argument
// for a non-positive gamma and as ScanTotalDelay / FieldJacobian. When
// options.cancel stops a scan, returns the columns finished before it
// (fewer than gammas.size()).
std::vector<DelayChartColumn> GameDelayChart(const GameParameters& params,
                                             const GameState& equilibrium,
                                             const std::vector<double>& gammas,
                                             double tau_lo,
                                             double tau_hi,
                                             int tau_points,
                                             const DelayScanOptions& options = {});

}  // namespace covgame
