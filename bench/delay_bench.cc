// Delayed information (docs/delay.md) on the paper's 3v3 case,
// examples/paper_3v3_gamma3.toml, and the reduced game:
//   - the delayed runs to t = 300 (tau_p = 0.5, below the critical delay,
//     and tau_p = 0.01) next to the undelayed one; target: at most 2x;
//   - the rightmost characteristic roots at one (gamma, tau) (collocation
//     degree 20, Newton to 1e-12); target: <= 50 ms;
//   - a 64 x 64 (gamma, tau) stability chart of the reduced game from the
//     closed-form crossings; target: <= 10 s.
#include <benchmark/benchmark.h>

#include <string>

#include "covgame/analysis/delay_stability.h"
#include "covgame/analysis/pipeline.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/game/reduced_game.h"
#include "covgame/io/scenario.h"

namespace covgame {
namespace {

Scenario Paper3v3() {
  return LoadScenario(std::string(COVGAME_SOURCE_DIR) + "/examples/paper_3v3_gamma3.toml");
}

void RunTo300(benchmark::State& bench, double tau_p) {
  const Scenario scenario = Paper3v3();
  SimulationOptions options = scenario.simulation;
  options.t_end = 300.0;
  options.convergence_tol = 0.0;  // the same horizon for both runs
  options.tau_p = tau_p;
  long evaluations = 0;
  for (auto _ : bench) {
    const SimulationResult run = Simulate(scenario.params, scenario.initial, options);
    evaluations = run.field_evaluations;
    if (run.status != SimulationStatus::kTEnd) bench.SkipWithError(run.reason.c_str());
  }
  bench.counters["field_evaluations"] = static_cast<double>(evaluations);
}

void BM_Undelayed3v3To300(benchmark::State& bench) { RunTo300(bench, 0.0); }
BENCHMARK(BM_Undelayed3v3To300)->Unit(benchmark::kMillisecond);

void BM_Delayed3v3To300(benchmark::State& bench) { RunTo300(bench, 0.5); }
BENCHMARK(BM_Delayed3v3To300)->Unit(benchmark::kMillisecond);

// A delay far below the steps (they reach ~1): the overlapping steps' shifted
// form (docs/delay.md); target: at most 2x as well.
void BM_ShortDelay3v3To300(benchmark::State& bench) { RunTo300(bench, 0.01); }
BENCHMARK(BM_ShortDelay3v3To300)->Unit(benchmark::kMillisecond);

void BM_RightmostRoots3v3(benchmark::State& bench) {
  const Scenario scenario = Paper3v3();
  const AnalysisResult result =
      AnalyzeGame(scenario.params, scenario.initial, scenario.simulation, std::nullopt);
  const DelayBlocks blocks = GameDelayBlocks(scenario.params, result.newton.state);
  for (auto _ : bench) {
    benchmark::DoNotOptimize(RightmostCharacteristicRoots(blocks, 0.68, 0.0).front().lambda);
  }
}
BENCHMARK(BM_RightmostRoots3v3)->Unit(benchmark::kMillisecond);

void BM_ReducedChart64(benchmark::State& bench) {
  // [0, 100], sigma = 20 (epsilon = 2.5), gamma in [0.5, 5], tau in [0, 10].
  for (auto _ : bench) {
    int unstable = 0;
    for (int i = 0; i < 64; ++i) {
      const double gamma = 0.5 + 4.5 * i / 63.0;
      const ReducedDelayCrossings crossings =
          ReducedGameDelayCrossings(0.0, 100.0, 20.0, gamma, 1.0, 8);
      for (int j = 0; j < 64; ++j) {
        unstable += ReducedGameUnstableRoots(crossings, 10.0 * j / 63.0) > 0 ? 1 : 0;
      }
    }
    benchmark::DoNotOptimize(unstable);
  }
}
BENCHMARK(BM_ReducedChart64)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace covgame

BENCHMARK_MAIN();
