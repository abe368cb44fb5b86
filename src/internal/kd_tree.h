// The one k-d tree of covgame: nearest-neighbour queries over a fixed set of
// planar points (the Voronoi sites of ComputeClippedVoronoi, the agents and
// adversaries of EvaluateGame). A thin layer over nanoflann, built once per
// point set with leaves of at most kKdTreeLeafSize points.
//
// Queries are const and may run concurrently. Ties in distance come back in
// nanoflann's order, which depends only on the points, never on the caller
// or the thread.
#pragma once

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "covgame/geometry/types.h"

namespace covgame::internal {

// Largest leaf: nanoflann's recommended range is 10-50; 10 favours the
// single-neighbour and small-k queries made here.
inline constexpr int kKdTreeLeafSize = 10;

class KdTree {
 public:
  // Builds the tree over `points`, which must outlive it and not change.
  explicit KdTree(const Points& points);
  ~KdTree();
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  // Index of the point nearest to q. Precondition: at least one point.
  int Nearest(const Vec2& q) const;

  // The min(k, size) points nearest to q, by increasing distance: their
  // indices and squared distances in the first entries of `index` and
  // `distance2` (room for k each). Returns how many were found.
  std::size_t KNearest(const Vec2& q, std::size_t k, std::uint32_t* index, double* distance2) const;

  // Every point with squared distance below radius2 from q, as
  // (index, squared distance), in no particular order; replaces `matches`.
  void WithinRadius(const Vec2& q,
                    double radius2,
                    std::vector<std::pair<std::uint32_t, double>>& matches) const;

 private:
  struct Index;
  std::unique_ptr<Index> index_;
};

}  // namespace covgame::internal
