// Seeded random teams (random_team.h).
#include "random_team.h"

#include "covgame/geometry/clipped_voronoi.h"
#include "covgame/io/scenario.h"

namespace covgame::internal {
namespace {

// Random draws per position before giving up (rejection sampling in the
// domain's bounding box; a convex polygon fills at least a few percent of
// it unless it is a sliver).
constexpr int kMaxDrawsPerPoint = 100'000;

// SplitMix64 (Steele, Lea, Flood, "Fast splittable pseudorandom number
// generators", OOPSLA 2014): a tiny generator whose output is fixed by its
// seed on every platform, unlike std::uniform_real_distribution.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t state_;
};

}  // namespace

std::uint64_t RunSeed(std::uint64_t seed, int index, int team) {
  SplitMix64 mix(seed);
  std::uint64_t h = mix.Next();
  SplitMix64 mix_index(h ^
                       (static_cast<std::uint64_t>(index) * 2 + static_cast<std::uint64_t>(team)));
  return mix_index.Next();
}

Points RandomTeam(const ConvexPolygon& domain,
                  int count,
                  std::uint64_t seed,
                  bool distinct,
                  const std::string& key) {
  Vec2 lo = domain.vertices()[0];
  Vec2 hi = lo;
  for (const Vec2& v : domain.vertices()) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  // Keep random sites clear of coincidence: the scenario validator's gap.
  const double min_gap = CoincidentSiteDistance(domain);
  SplitMix64 rng(seed);
  Points team;
  for (int k = 0; k < count; ++k) {
    bool placed = false;
    for (int draw = 0; draw < kMaxDrawsPerPoint && !placed; ++draw) {
      const Vec2 q(lo.x() + (hi.x() - lo.x()) * rng.Uniform(),
                   lo.y() + (hi.y() - lo.y()) * rng.Uniform());
      if (!domain.Contains(q)) continue;
      bool clear = true;
      for (const Vec2& other : team) clear = clear && (!distinct || (q - other).norm() > min_gap);
      if (!clear) continue;
      team.push_back(q);
      placed = true;
    }
    if (!placed) {
      throw ScenarioError(key + ": could not place " + std::to_string(count) +
                          " random points in the domain; use a fatter domain or fewer points");
    }
  }
  return team;
}

}  // namespace covgame::internal
