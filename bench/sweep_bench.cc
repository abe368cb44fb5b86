// Sweep throughput (runs per second) for the paper's 3v3 case on 1 and 2
// worker threads. items_per_second is runs/s; run with
// --benchmark_repetitions=5 and read the medians (docs/sweeps.md).
//
// BM_Sweep3v3Simulate: a 2 x 4 grid over gamma = k_p / k_s and sigma, each
//   run simulated to t_end = 300 (or until it converges or cycles) with cycle
//   detection on.
// BM_Sweep3v3Analyze: the settings of examples/phase_3v3.toml (task analyze,
//   t_end = 600, converge_tol = 1e-6) on a 4 x 4 subgrid of its 12 x 12
//   (gamma, sigma) grid (11 t_end, 3 periodic, 2 converged runs), whose mean
//   cost, 5692 field evaluations per run, is that of the 12 x 12 grid (5877)
//   and of the 64 x 64 one (5575); this is the rate behind the 64 x 64 phase
//   diagram target.
// BM_RunSimulate / BM_RunSweepRun: one run of each status (periodic,
//   converged, t_end) of the analyze settings, through Simulate() (payoff H
//   evaluated at every output sample) and through RunSweepRun's own loop
//   (H only where the cycle detector reads it) without the analysis: the
//   gain of skipping the per-sample payoff.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "covgame/common/threads.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/experiments/sweep.h"

namespace covgame {
namespace {

const std::string kExamples = std::string(COVGAME_SOURCE_DIR) + "/examples";

const char* kSimulateText = R"(
base = "paper_3v3_gamma1.toml"
[set]
simulation.t_end = 300.0
[grid]
agents.gain = [1.0, 3.0]
adversaries.sigma = [15.0, 20.0, 25.0, 30.0]
)";

// Every third value of phase_3v3.toml's axes (12 values each), so the 16
// runs are runs of that sweep.
const char* kAnalyzeText = R"(
base = "paper_3v3_gamma1.toml"
task = "analyze"
[set]
simulation.t_end = 600.0
simulation.converge_tol = 1e-6
[grid]
adversaries.sigma = [10.0, 18.181818181818183, 26.363636363636363, 34.54545454545455]
agents.gain = [0.25, 1.2727272727272727, 2.2954545454545454, 3.3181818181818183]
)";

// One run per status: periodic, converged, t_end (measured).
const char* kStatusRunsText = R"(
base = "paper_3v3_gamma1.toml"
task = "simulate"
[set]
simulation.t_end = 600.0
simulation.converge_tol = 1e-6
[[runs]]
agents.gain = 1.0
adversaries.sigma = 20.0
[[runs]]
agents.gain = 3.0
adversaries.sigma = 20.0
[[runs]]
agents.gain = 2.0
adversaries.sigma = 12.0
)";

void RunWholeSweep(benchmark::State& state, const char* text) {
  const SweepSpec spec = ParseSweep(text, "sweep_bench", kExamples);
  const auto dir = std::filesystem::temp_directory_path() /
                   ("covgame_sweep_bench_" + std::to_string(::getpid()));
  SweepOptions options;
  SetThreadCount(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    std::filesystem::remove_all(dir);
    const SweepSummary summary = RunSweep(spec, dir.string(), options);
    benchmark::DoNotOptimize(summary.completed);
  }
  std::filesystem::remove_all(dir);
  SetThreadCount(0);
  state.SetItemsProcessed(state.iterations() * spec.size());
  state.SetLabel("runs/s = items_per_second");
}

void BM_Sweep3v3Simulate(benchmark::State& state) { RunWholeSweep(state, kSimulateText); }
BENCHMARK(BM_Sweep3v3Simulate)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

void BM_Sweep3v3Analyze(benchmark::State& state) { RunWholeSweep(state, kAnalyzeText); }
BENCHMARK(BM_Sweep3v3Analyze)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

void BM_RunSimulate(benchmark::State& state) {
  const SweepSpec spec = ParseSweep(kStatusRunsText, "sweep_bench", kExamples);
  const Scenario scenario = BuildRunScenario(spec, static_cast<int>(state.range(0)));
  SimulationOptions options = scenario.simulation;
  options.detect_cycles = true;
  for (auto _ : state) {
    const SimulationResult run = Simulate(scenario.params, scenario.initial, options);
    benchmark::DoNotOptimize(run.t_final);
    state.SetLabel(ToString(run.status));
  }
}
BENCHMARK(BM_RunSimulate)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_RunSweepRun(benchmark::State& state) {
  const SweepSpec spec = ParseSweep(kStatusRunsText, "sweep_bench", kExamples);
  for (auto _ : state) {
    const std::optional<SweepRunResult> row = RunSweepRun(spec, static_cast<int>(state.range(0)));
    benchmark::DoNotOptimize(row->t_final);
    state.SetLabel(row->status);
  }
}
BENCHMARK(BM_RunSweepRun)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace covgame

BENCHMARK_MAIN();
