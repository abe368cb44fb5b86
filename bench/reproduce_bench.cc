// The whole `covgame reproduce` (Reproduce: the claims of Sections 4 and 5
// and the eight figures rendered by gnuplot) on examples/paper_*.toml.
// Target: < 120 s per run.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "covgame/experiments/reproduce.h"

namespace covgame {
namespace {

void Run(benchmark::State& bench, bool figures) {
  ReproduceOptions options;
  options.out_dir = std::filesystem::temp_directory_path() / "covgame-reproduce-bench";
  options.examples_dir = std::string(COVGAME_SOURCE_DIR) + "/examples";
  options.figures = figures;
  for (auto _ : bench) {
    const ReproduceResult result = Reproduce(options);
    benchmark::DoNotOptimize(result.rows.size());
  }
  std::filesystem::remove_all(options.out_dir);
}

void BM_Reproduce(benchmark::State& bench) { Run(bench, true); }
BENCHMARK(BM_Reproduce)->Unit(benchmark::kSecond)->Iterations(1);

// The report alone (no gnuplot): the numerics of the reproduction.
void BM_ReproduceReportOnly(benchmark::State& bench) { Run(bench, false); }
BENCHMARK(BM_ReproduceReportOnly)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace covgame

BENCHMARK_MAIN();
