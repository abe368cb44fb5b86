// Game evaluation and simulation: the core engine's speed.
//   BM_EvaluatePaper3v3        target <= 20 us
//   BM_EvaluatePaper3v3Reused  report only: the same through one
//     GameEvaluator into one GameEvaluation (the ODE field's repeated
//     evaluation, GameField), without the new GameEvaluation of each call
//   BM_EvaluateRandom/100/10      report only
//   BM_EvaluateRandom/1000/100    target <= 5 ms
//   BM_EvaluateRandom/10000/1000  target <= 100 ms, peak RSS <= 200 MB
//   BM_SimulatePaper3v3Gamma3     target <= 0.5 s (t = 0 .. 300)
// Random cases (the issue's): uniform random agents and adversaries in the
// 1000 x 1000 square (seed 42), sigma = 10 for every adversary.
// Anisotropic side by side (target <= 1.5x the isotropic case it mirrors):
//   BM_EvaluatePaper3v3Anisotropic       vs BM_EvaluatePaper3v3
//   BM_EvaluateRandomAnisotropic/1000/100 vs BM_EvaluateRandom/1000/100
// Each covariance has the determinant of the isotropic sigma (standard
// deviations 2 sigma and sigma / 2, aspect 4) and a seeded random orientation,
// so the 1-sigma ellipses have the isotropic discs' area; the tail bounds use
// the major deviation 2 sigma, so more pairs are integrated (counter "pairs").
// BM_EvaluateDense/M/N is an extra, harder case that is not a target: the same
// teams packed into the paper's 150 x 150 square with sigma = 20 sqrt(3 / N), so
// that N sigma^2 is the paper's 3 x 20^2 and every Gaussian overlaps many cells.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cmath>
#include <random>

#include "covgame/dynamics/simulation.h"
#include "covgame/game/game.h"
#include "eval_cases.h"

namespace covgame {
namespace {

using bench::AnisotropicCovariances;
using bench::PaperState;
using bench::RandomTeams;
using bench::SquareParams;

double PeakRssMegabytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // Linux reports kilobytes
}

void BM_EvaluatePaper3v3Anisotropic(benchmark::State& state) {
  GameParameters params = SquareParams(3, 20.0);
  params.covariance = AnisotropicCovariances(3, 20.0, 7);
  const GameState st = PaperState();
  for (auto _ : state) {
    GameEvaluation ev = EvaluateGame(params, st);
    benchmark::DoNotOptimize(ev.H);
  }
}
BENCHMARK(BM_EvaluatePaper3v3Anisotropic)->Unit(benchmark::kMicrosecond);

void BM_EvaluatePaper3v3(benchmark::State& state) {
  const GameParameters params = SquareParams(3, 20.0);
  const GameState st = PaperState();
  for (auto _ : state) {
    GameEvaluation ev = EvaluateGame(params, st);
    benchmark::DoNotOptimize(ev.H);
  }
}
BENCHMARK(BM_EvaluatePaper3v3)->Unit(benchmark::kMicrosecond);

void BM_EvaluatePaper3v3Reused(benchmark::State& state) {
  const GameParameters params = SquareParams(3, 20.0);
  const GameState st = PaperState();
  GameEvaluator evaluator;
  GameEvaluation ev;
  for (auto _ : state) {
    evaluator.Evaluate(params, st, ev);
    benchmark::DoNotOptimize(ev.H);
  }
}
BENCHMARK(BM_EvaluatePaper3v3Reused)->Unit(benchmark::kMicrosecond);

// Uniform random teams in a side x side square, seed 42.
void EvaluateRandomTeams(benchmark::State& state,
                         double side,
                         double sigma,
                         bool anisotropic = false) {
  const int M = static_cast<int>(state.range(0)), N = static_cast<int>(state.range(1));
  GameParameters params = SquareParams(N, sigma, 3.0, side);
  if (anisotropic) params.covariance = AnisotropicCovariances(N, sigma, 7);
  const GameState st = RandomTeams(M, N, side);
  std::size_t pairs = 0;
  for (auto _ : state) {
    GameEvaluation ev = EvaluateGame(params, st);
    pairs = ev.pairs.size();
    benchmark::DoNotOptimize(ev.H);
  }
  state.counters["pairs"] = static_cast<double>(pairs);
  state.counters["peak_rss_MB"] = PeakRssMegabytes();
}

void BM_EvaluateRandom(benchmark::State& state) { EvaluateRandomTeams(state, 1000.0, 10.0); }
BENCHMARK(BM_EvaluateRandom)
    ->Args({100, 10})
    ->Args({1000, 100})
    ->Args({10000, 1000})
    ->Unit(benchmark::kMillisecond);

void BM_EvaluateRandomAnisotropic(benchmark::State& state) {
  EvaluateRandomTeams(state, 1000.0, 10.0, true);
}
BENCHMARK(BM_EvaluateRandomAnisotropic)->Args({1000, 100})->Unit(benchmark::kMillisecond);

void BM_EvaluateDense(benchmark::State& state) {
  EvaluateRandomTeams(state, 150.0, 20.0 * std::sqrt(3.0 / static_cast<double>(state.range(1))));
}
BENCHMARK(BM_EvaluateDense)->Args({1000, 100})->Args({10000, 1000})->Unit(benchmark::kMillisecond);

// Constant density: M agents and N = M/10 adversaries (sigma = 10) in a
// square whose area grows with M (side 1000 at M = 1000, so the same density
// as BM_EvaluateRandom's (1000, 100) case at every M). The cost should grow
// linearly in M; peak_rss_MB is the process's peak so far, so run one M at a
// time (--benchmark_filter=ConstantDensity/100000) for its own peak.
void BM_EvaluateConstantDensity(benchmark::State& state) {
  const double M = static_cast<double>(state.range(0));
  EvaluateRandomTeams(state, 1000.0 * std::sqrt(M / 1000.0), 10.0);
  state.counters["time_per_agent"] =
      benchmark::Counter(M * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_EvaluateConstantDensity)
    ->Args({1000, 100})
    ->Args({10000, 1000})
    ->Args({100000, 10000})
    ->Unit(benchmark::kMillisecond);

void BM_SimulatePaper3v3Gamma3(benchmark::State& state) {
  const GameParameters params = SquareParams(3, 20.0, 3.0);
  SimulationOptions options;
  options.t_end = 300.0;
  options.output_dt = 0.5;
  long evaluations = 0;
  for (auto _ : state) {
    SimulationResult result = Simulate(params, PaperState(), options);
    evaluations = result.field_evaluations;
    benchmark::DoNotOptimize(result.t_final);
  }
  state.counters["field_evaluations"] = static_cast<double>(evaluations);
}
BENCHMARK(BM_SimulatePaper3v3Gamma3)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace covgame

BENCHMARK_MAIN();
