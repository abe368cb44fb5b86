// The workspace Omega: a bounded convex polygon (paper, Section 2).
#pragma once

#include <string>
#include <vector>

#include "covgame/geometry/types.h"

namespace covgame {

// A closed convex polygon with at least three vertices and positive area.
//
// The constructor accepts the vertices in either orientation and stores them
// counter-clockwise. It throws std::invalid_argument, with a message that says
// what is wrong, when the input is
//   - fewer than 3 vertices, or any non-finite coordinate;
//   - repeated vertices (two consecutive vertices closer than
//     kVertexMergeTolerance times the diameter);
//   - collinear-only or of zero area;
//   - non-convex or self-intersecting.
// Collinear intermediate vertices (interior angle pi) are removed.
class ConvexPolygon {
 public:
  // Relative tolerance (times the diameter) for coincident vertices and for
  // the convexity test: a turn whose cross product is below
  // kVertexMergeTolerance * diameter^2 is treated as straight.
  static constexpr double kVertexMergeTolerance = 1e-12;

  explicit ConvexPolygon(Points vertices);

  // Counter-clockwise vertices v_0 .. v_{n-1}; edge k joins v_k and v_{k+1 mod n}.
  const Points& vertices() const { return vertices_; }
  int size() const { return static_cast<int>(vertices_.size()); }
  double area() const { return area_; }
  double diameter() const { return diameter_; }
  // Area centroid.
  Vec2 centroid() const { return centroid_; }

  // True when q lies in the closed polygon, with a slack of `tolerance`
  // (a length) outside each edge. False for a point with a NaN coordinate.
  bool Contains(const Vec2& q, double tolerance = 0.0) const;

  // Signed distance from q to the line of edge k: positive inside.
  double EdgeDistance(int k, const Vec2& q) const;

 private:
  Points vertices_;
  double area_ = 0.0;
  double diameter_ = 0.0;
  Vec2 centroid_ = Vec2::Zero();
};

// Signed area of a polygon given by its vertices (positive when CCW).
double SignedArea(const Points& polygon);

}  // namespace covgame
