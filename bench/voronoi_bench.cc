// Clipped Voronoi partition of uniform random sites in a 1000 x 1000 square.
#include <benchmark/benchmark.h>

#include <random>

#include "covgame/common/threads.h"
#include "covgame/geometry/clipped_voronoi.h"
#include "covgame/geometry/convex_polygon.h"

namespace covgame {
namespace {

Points RandomSites(int m, double side, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, side);
  Points sites(static_cast<std::size_t>(m));
  for (Vec2& p : sites) p = Vec2(u(rng), u(rng));
  return sites;
}

// `threads` as for covgame::SetThreadCount (0: the default).
void RunVoronoi(benchmark::State& state, internal::VoronoiOptions options, int threads) {
  SetThreadCount(threads);
  constexpr double kSide = 1000.0;
  const ConvexPolygon domain({{0, 0}, {kSide, 0}, {kSide, kSide}, {0, kSide}});
  const int m = static_cast<int>(state.range(0));
  const Points sites = RandomSites(m, kSide, 42);
  for (auto _ : state) {
    auto cells = internal::ComputeClippedVoronoi(domain, sites, options);
    benchmark::DoNotOptimize(cells.data());
  }
  SetThreadCount(0);
  state.SetItemsProcessed(state.iterations() * m);
  state.SetComplexityN(m);
}

// Default strategy (k-d tree above 16 sites, threads for large M).
void BM_ClippedVoronoi(benchmark::State& state) { RunVoronoi(state, {}, 0); }
BENCHMARK(BM_ClippedVoronoi)
    ->Arg(100)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();

// One thread, to show the per-core cost.
void BM_ClippedVoronoiOneThread(benchmark::State& state) {
  internal::VoronoiOptions options;
  options.search = internal::NeighborSearch::kKdTree;
  RunVoronoi(state, options, 1);
}
BENCHMARK(BM_ClippedVoronoiOneThread)
    ->Arg(100)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();

// Brute-force neighbour order, for comparison at small M.
void BM_ClippedVoronoiBruteForce(benchmark::State& state) {
  internal::VoronoiOptions options;
  options.search = internal::NeighborSearch::kBruteForce;
  RunVoronoi(state, options, 1);
}
BENCHMARK(BM_ClippedVoronoiBruteForce)->Arg(16)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace covgame

BENCHMARK_MAIN();
