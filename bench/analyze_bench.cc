// The whole `covgame analyze` pipeline (AnalyzeGame: simulation to
// ||f|| < 1e-3, Newton, Nash test, 400-point gamma scan with crossing
// location) on the paper's 3v3 case, examples/paper_3v3_gamma3.toml.
// Target: <= 2 s per run.
#include <benchmark/benchmark.h>

#include <string>

#include "covgame/analysis/pipeline.h"
#include "covgame/io/scenario.h"

namespace covgame {
namespace {

void BM_AnalyzePaper3v3(benchmark::State& bench) {
  const Scenario scenario =
      LoadScenario(std::string(COVGAME_SOURCE_DIR) + "/examples/paper_3v3_gamma3.toml");
  for (auto _ : bench) {
    const AnalysisResult result =
        AnalyzeGame(scenario.params, scenario.initial, scenario.simulation, std::nullopt);
    benchmark::DoNotOptimize(result.newton.residual);
    if (result.newton.status != NewtonStatus::kConverged) bench.SkipWithError("Newton failed");
  }
}
BENCHMARK(BM_AnalyzePaper3v3)->Unit(benchmark::kMillisecond);

// The gamma scan alone at the equilibrium (400 eigenvalue problems of size
// 12 plus the crossing root finding).
void BM_ScanGammaPaper3v3(benchmark::State& bench) {
  const Scenario scenario =
      LoadScenario(std::string(COVGAME_SOURCE_DIR) + "/examples/paper_3v3_gamma3.toml");
  const AnalysisResult result =
      AnalyzeGame(scenario.params, scenario.initial, scenario.simulation, std::nullopt);
  const Eigen::MatrixXd D = CentroidOffsetJacobian(scenario.params, result.newton.state);
  const std::vector<double> grid = LogGammaGrid(0.1, 10.0, 400);
  for (auto _ : bench) benchmark::DoNotOptimize(ScanGamma(D, 6, 1.0, grid).bifurcations.size());
}
BENCHMARK(BM_ScanGammaPaper3v3)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace covgame

BENCHMARK_MAIN();
