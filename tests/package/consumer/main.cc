// A C++ controller step with covgame: the paper's 3-vs-3 state, the game
// evaluated, and the agents' Lloyd velocities. Prints H and exits 0 when
// the cell masses are positive and add up to at most N = 3 (the mixture's
// mass inside the square; some of it lies outside).
#include <cmath>
#include <cstdio>

#include "covgame/game/game.h"

int main() {
  using covgame::Vec2;
  const covgame::ConvexPolygon square({{0, 0}, {150, 0}, {150, 150}, {0, 150}});
  const covgame::GameParameters params{square, /*k_p=*/3.0, /*k_s=*/1.0, {20.0, 20.0, 20.0}};
  const covgame::GameState state{{Vec2(33, 17), Vec2(45, 35), Vec2(54, 10)},
                                 {Vec2(100, 32), Vec2(45, 33), Vec2(69, 89)}};
  const covgame::GameEvaluation game = covgame::EvaluateGame(params, state);
  double total_mass = 0.0;
  for (const double m : game.mass_p) total_mass += m;
  std::printf("H = %.10g, total mass = %.15g\n", game.H, total_mass);
  for (const Vec2& u : game.velocity_p) std::printf("u_p = (%.6g, %.6g)\n", u.x(), u.y());
  return game.H > 0.0 && total_mass > 0.0 && total_mass <= 3.0 ? 0 : 1;
}
