// Analytic Jacobian versus the field and a finite-difference Jacobian on the
// paper's 3v3 case (Section 5: square of side 150, sigma = 20).
//
// Read the ratio BM_FieldJacobian / BM_GameField (target <= 5x): the analytic
// Jacobian costs one field evaluation (for the cells and pairs) plus one more
// set of polygon moments and one segment integral per (pair, edge). The
// Richardson FD Jacobian costs 4 (2M + 2N) + 1 = 25 field evaluations.
#include <benchmark/benchmark.h>

#include "covgame/analysis/finite_difference.h"
#include "covgame/game/derivatives.h"
#include "covgame/game/game.h"

namespace covgame {
namespace {

struct PaperCase {
  GameParameters params;
  GameState state;
};

PaperCase ThreeVersusThree() {
  return PaperCase{
      GameParameters{
          ConvexPolygon({{0, 0}, {150, 0}, {150, 150}, {0, 150}}), 1.0, 1.0, {20.0, 20.0, 20.0}},
      GameState{{{33, 17}, {45, 35}, {54, 10}}, {{100, 32}, {45, 33}, {69, 89}}}};
}

void BM_GameField(benchmark::State& bench) {
  const PaperCase c = ThreeVersusThree();
  for (auto _ : bench) benchmark::DoNotOptimize(GameField(c.params, c.state).data());
}
BENCHMARK(BM_GameField)->Unit(benchmark::kMicrosecond);

void BM_FieldJacobian(benchmark::State& bench) {
  const PaperCase c = ThreeVersusThree();
  for (auto _ : bench) benchmark::DoNotOptimize(FieldJacobian(c.params, c.state).data());
}
BENCHMARK(BM_FieldJacobian)->Unit(benchmark::kMicrosecond);

void BM_HessianH(benchmark::State& bench) {
  const PaperCase c = ThreeVersusThree();
  for (auto _ : bench) benchmark::DoNotOptimize(HessianH(c.params, c.state).data());
}
BENCHMARK(BM_HessianH)->Unit(benchmark::kMicrosecond);

void BM_FiniteDifferenceJacobian(benchmark::State& bench) {
  const PaperCase c = ThreeVersusThree();
  const Eigen::VectorXd x = c.state.Flatten();
  // 1e-3 sigma absolute step, as in derivatives_test.
  const double rel_step = 1e-3 * 20.0 / 150.0;
  for (auto _ : bench) {
    const Eigen::MatrixXd jac = FiniteDifferenceJacobian(
        [&](const Eigen::VectorXd& y) {
          return GameField(c.params, GameState::Unflatten(y, 3, 3));
        },
        x,
        rel_step);
    benchmark::DoNotOptimize(jac.data());
  }
}
BENCHMARK(BM_FiniteDifferenceJacobian)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace covgame

BENCHMARK_MAIN();
