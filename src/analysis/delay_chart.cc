#include "covgame/analysis/delay_chart.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace covgame {

std::vector<DelayChartColumn> GameDelayChart(const GameParameters& params,
                                             const GameState& equilibrium,
                                             const std::vector<double>& gammas,
                                             double tau_lo,
                                             double tau_hi,
                                             int tau_points,
                                             const DelayScanOptions& options) {
  std::vector<DelayChartColumn> chart;
  for (double gamma : gammas) {
    if (!std::isfinite(gamma) || !(gamma > 0.0)) {
      throw std::invalid_argument("GameDelayChart: gamma must be positive and finite, got " +
                                  std::to_string(gamma));
    }
    GameParameters at = params;
    at.k_p = gamma * params.k_s;
    const DelayBlocks blocks = GameDelayBlocks(at, equilibrium);
    DelayChartColumn column;
    column.gamma = gamma;
    column.re_without_delay =
        RightmostCharacteristicRoots(blocks, 0.0, 0.0, options.roots).front().lambda.real();
    const DelayScan scan = ScanTotalDelay(blocks, tau_lo, tau_hi, tau_points, options);
    if (scan.cancelled) break;
    column.crossings = scan.crossings;
    const bool stable_at_lo = scan.loci.front().roots.front().lambda.real() < 0.0;
    if (stable_at_lo && !scan.crossings.empty() && scan.crossings.front().destabilising) {
      column.critical = scan.crossings.front();
    }
    chart.push_back(std::move(column));
  }
  return chart;
}

}  // namespace covgame
