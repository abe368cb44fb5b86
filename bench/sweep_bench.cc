// Sweep throughput (runs per second) for the paper's 3v3 case on 1 and 2
// worker threads: a 2 x 4 grid over gamma = k_p / k_s and sigma, each run
// simulated to the paper's t_end = 300 (or until it converges or cycles)
// with cycle detection on. items_per_second is runs/s.
#include <unistd.h>

#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>

#include "covgame/sweep.h"

namespace covgame {
namespace {

const char* kSweepText = R"(
base = "paper_3v3_gamma1.toml"
[set]
simulation.t_end = 300.0
[grid]
agents.gain = [1.0, 3.0]
adversaries.sigma = [15.0, 20.0, 25.0, 30.0]
)";

void BM_Sweep3v3(benchmark::State& state) {
  const SweepSpec spec =
      ParseSweep(kSweepText, "sweep_bench", std::string(COVGAME_SOURCE_DIR) + "/examples");
  const auto dir = std::filesystem::temp_directory_path() /
                   ("covgame_sweep_bench_" + std::to_string(::getpid()));
  SweepOptions options;
  options.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    std::filesystem::remove_all(dir);
    const SweepSummary summary = RunSweep(spec, dir.string(), options);
    benchmark::DoNotOptimize(summary.completed);
  }
  std::filesystem::remove_all(dir);
  state.SetItemsProcessed(state.iterations() * spec.size());
  state.SetLabel("runs/s = items_per_second");
}
BENCHMARK(BM_Sweep3v3)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace covgame

BENCHMARK_MAIN();
