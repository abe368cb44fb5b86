// Seeded random teams, shared by sweeps (agents.count in a sweep grid) and
// scenarios (agents.count + agents.seed): the same seed gives the same
// points on every platform.
#pragma once

#include <cstdint>
#include <string>

#include "covgame/geometry/convex_polygon.h"
#include "covgame/geometry/types.h"

namespace covgame::internal {

// Seed of run `index`, team `team` (0 agents, 1 adversaries): distinct
// streams for distinct (seed, index, team), independent of any other run.
// A scenario's own draw is run 0 of its seed.
std::uint64_t RunSeed(std::uint64_t seed, int index, int team);

// `count` points uniform in `domain` (rejection sampling in its bounding
// box) from the stream `seed`; with `distinct`, no two closer than the
// coincidence gap of the scenario validator. Throws ScenarioError naming
// `key` when the points cannot be placed.
Points RandomTeam(const ConvexPolygon& domain,
                  int count,
                  std::uint64_t seed,
                  bool distinct,
                  const std::string& key);

}  // namespace covgame::internal
