// The states of the evaluation benchmarks, shared by eval_bench (wall time)
// and eval_driver (instruction counts under callgrind), so that both measure
// the same cases.
//   PaperState: the paper's initial 3-vs-3 state in the 150 x 150 square,
//     sigma = 20.
//   RandomTeams: M agents and N adversaries uniform in a side x side square
//     (std::mt19937 seeded 42; agents drawn first, then adversaries).
//   AnisotropicCovariances: N covariances of determinant sigma^4 (standard
//     deviations 2 sigma and sigma / 2), orientations uniform (seed 7).
#ifndef COVGAME_BENCH_EVAL_CASES_H_
#define COVGAME_BENCH_EVAL_CASES_H_

#include <cmath>
#include <random>
#include <vector>

#include "covgame/game/game.h"

namespace covgame {
namespace bench {

inline GameParameters SquareParams(int N, double sigma, double k_p = 3.0, double side = 150.0) {
  return GameParameters{ConvexPolygon({Vec2(0, 0), Vec2(side, 0), Vec2(side, side), Vec2(0, side)}),
                        k_p,
                        1.0,
                        std::vector<double>(N, sigma)};
}

// Covariances of the same determinant as sigma^2 I, aspect 4, random angles.
inline std::vector<Eigen::Matrix2d> AnisotropicCovariances(int N, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(0.0, 3.14159265358979);
  std::vector<Eigen::Matrix2d> out;
  const double major = 4.0 * sigma * sigma, minor = sigma * sigma / 4.0;
  for (int j = 0; j < N; ++j) {
    const double t = angle(rng), c = std::cos(t), s = std::sin(t);
    Eigen::Matrix2d m;
    m(0, 0) = major * c * c + minor * s * s;
    m(1, 1) = major * s * s + minor * c * c;
    m(0, 1) = m(1, 0) = (major - minor) * c * s;
    out.push_back(m);
  }
  return out;
}

inline GameState PaperState() {
  GameState st;
  st.p = {Vec2(33, 17), Vec2(45, 35), Vec2(54, 10)};
  st.s = {Vec2(100, 32), Vec2(45, 33), Vec2(69, 89)};
  return st;
}

inline GameState RandomTeams(int M, int N, double side) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0.0, side);
  GameState st;
  for (int i = 0; i < M; ++i) st.p.emplace_back(u(rng), u(rng));
  for (int j = 0; j < N; ++j) st.s.emplace_back(u(rng), u(rng));
  return st;
}

}  // namespace bench
}  // namespace covgame

#endif  // COVGAME_BENCH_EVAL_CASES_H_
