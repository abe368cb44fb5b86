// Voronoi partition of the domain by the agent positions, clipped to the
// domain (paper, eq. Voronoi, with f(r) = r^2 from eq. f):
//   V_i = { q in Omega : |q - p_i| <= |q - p_k| for all k != i }.
#pragma once

#include <memory>
#include <vector>

#include "covgame/geometry/convex_polygon.h"
#include "covgame/geometry/types.h"

namespace covgame {

// Label of a cell edge that lies on the domain boundary.
inline constexpr int kDomainBoundary = -1;

// One clipped Voronoi cell: a convex polygon.
struct VoronoiCell {
  // Counter-clockwise vertices. Edge k joins vertices[k] and vertices[k+1 mod n].
  Points vertices;
  // edge_neighbor[k] is the index of the agent on the other side of edge k, or
  // kDomainBoundary when edge k lies on the boundary of Omega.
  std::vector<int> edge_neighbor;
  // For boundary edges, the index of the domain edge it lies on; -1 otherwise.
  std::vector<int> edge_domain_side;
};

// Computes the clipped Voronoi cells of `sites` (one cell per site, same
// order) in `domain`.
//
// Preconditions: every site lies in the closed domain (checked; throws
// std::invalid_argument otherwise). Two sites closer than
// CoincidentSiteDistance(domain) are coincident: the partition
// is then undefined and std::invalid_argument names both indices.
// A cell narrower everywhere than the clipping's resolution (1e-14
// diameters: a site at the tip of a needle-shaped domain, crowded by sites
// a few 1e-10 diameters away) may come back with fewer than 3 vertices; it
// has no area, and the game gives it zero mass.
// Cost: O(M log M) expected, with nearest neighbours from a k-d tree and
// security-radius clipping. Large partitions are built on several threads
// (covgame::SetThreadCount); the result does not depend on their number.
std::vector<VoronoiCell> ComputeClippedVoronoi(const ConvexPolygon& domain, const Points& sites);

// Relative distance (times the domain diameter) below which two sites count as
// coincident.
inline constexpr double kCoincidentSiteTolerance = 1e-12;

// Roundings of the domain's largest coordinate below which two sites count
// as coincident too. The cells come back in absolute coordinates, each
// vertex rounded to eps |v|, and the cells of sites closer than a few such
// roundings cannot be represented: their vertices round across each other
// (sites 5e-10 apart at |v| = 8e5, one rounding 1.2e-10, gave a cell of
// negative area). At 64 roundings a cell's vertices err by under 1 % of its
// size.
inline constexpr double kCoincidentSiteUlps = 64.0;

// The distance below which two sites in `domain` are coincident:
// kCoincidentSiteTolerance diameters or kCoincidentSiteUlps roundings of
// the domain's largest coordinate, whichever is larger.
double CoincidentSiteDistance(const ConvexPolygon& domain);

// Relative distance (times the domain diameter) a site may lie outside the
// domain and still count as inside: absorbs rounding of sites placed on the
// boundary by computation.
inline constexpr double kSiteOutsideTolerance = 1e-9;

namespace internal {

// How ComputeClippedVoronoi finds the candidate neighbours of each site.
enum class NeighborSearch {
  kAuto,        // brute force for few sites, k-d tree otherwise
  kBruteForce,  // all other sites by increasing distance: O(M^2 log M)
  kKdTree,      // k nearest neighbours from a k-d tree, doubled on demand
};

struct VoronoiOptions {
  NeighborSearch search = NeighborSearch::kAuto;
};

// ComputeClippedVoronoi with an explicit strategy; for tests and benchmarks.
std::vector<VoronoiCell> ComputeClippedVoronoi(const ConvexPolygon& domain,
                                               const Points& sites,
                                               const VoronoiOptions& options);

// The scratch space of ComputeClippedVoronoi (the problem in centred
// coordinates, the cell under construction and its neighbour lists), kept
// between calls by a caller that partitions again and again (GameEvaluator).
class VoronoiWorkspace {
 public:
  VoronoiWorkspace();
  ~VoronoiWorkspace();
  VoronoiWorkspace(VoronoiWorkspace&&) noexcept;
  VoronoiWorkspace& operator=(VoronoiWorkspace&&) noexcept;

  struct Buffers;
  std::unique_ptr<Buffers> buffers;
};

// ComputeClippedVoronoi into `cells`, resized to one cell per site; the
// cells it already holds are overwritten in place, so their vectors keep
// their capacity. The cells are bitwise those of ComputeClippedVoronoi, the
// errors the same (on an error `cells` is left partly written). A call
// that searches by brute force (kAuto: up to 16 sites), into cells of
// sufficient capacity and without a label repair (nearly degenerate
// vertices), allocates nothing.
void ComputeClippedVoronoi(const ConvexPolygon& domain,
                           const Points& sites,
                           const VoronoiOptions& options,
                           VoronoiWorkspace& workspace,
                           std::vector<VoronoiCell>& cells);

}  // namespace internal

}  // namespace covgame
