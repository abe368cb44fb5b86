// The workspace Omega as a validated, counter-clockwise convex polygon.
#include "covgame/geometry/convex_polygon.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace covgame {
namespace {

// z-component of the cross product a x b.
double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

std::string Format(const Vec2& v) {
  std::ostringstream out;
  out.precision(17);
  out << "(" << v.x() << ", " << v.y() << ")";
  return out.str();
}

[[noreturn]] void Reject(const std::string& what) {
  throw std::invalid_argument("ConvexPolygon: " + what);
}

// Largest distance between two vertices. O(n^2), which is fine: domains are
// given by hand and have few vertices.
double MaxPairwiseDistance(const Points& v) {
  double diameter = 0.0;
  for (std::size_t a = 0; a < v.size(); ++a) {
    for (std::size_t b = a + 1; b < v.size(); ++b) {
      diameter = std::max(diameter, (v[a] - v[b]).norm());
    }
  }
  return diameter;
}

// True when the open segments [a0, a1] and [b0, b1] cross properly.
bool SegmentsCross(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1) {
  const double d1 = Cross(a1 - a0, b0 - a0);
  const double d2 = Cross(a1 - a0, b1 - a0);
  const double d3 = Cross(b1 - b0, a0 - b0);
  const double d4 = Cross(b1 - b0, a1 - b0);
  return ((d1 > 0) != (d2 > 0)) && d1 != 0 && d2 != 0 && ((d3 > 0) != (d4 > 0)) && d3 != 0 &&
         d4 != 0;
}

// Index pair of two non-adjacent edges that cross, or {-1, -1}.
std::pair<int, int> FindCrossingEdges(const Points& v) {
  const int n = static_cast<int>(v.size());
  for (int a = 0; a < n; ++a) {
    for (int b = a + 2; b < n; ++b) {
      if (a == 0 && b == n - 1) continue;  // adjacent through the wrap-around
      if (SegmentsCross(v[a], v[(a + 1) % n], v[b], v[(b + 1) % n])) return {a, b};
    }
  }
  return {-1, -1};
}

}  // namespace

double SignedArea(const Points& polygon) {
  if (polygon.size() < 3) return 0.0;
  // Shoelace formula about polygon[0], which keeps the products small and the
  // result accurate for polygons far from the origin.
  const Vec2& origin = polygon[0];
  double twice_area = 0.0;
  for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
    twice_area += Cross(polygon[k] - origin, polygon[k + 1] - origin);
  }
  return 0.5 * twice_area;
}

// One pass of checks in a fixed order, each rejecting with its own message;
// every message is true only given the checks before it (e.g. "not convex"
// assumes the boundary does not cross itself), which one function keeps in
// view.
ConvexPolygon::ConvexPolygon(Points vertices) {
  const std::string fix = "; give the vertices of a convex polygon with positive area, in order";
  if (vertices.size() < 3) {
    Reject("needs at least 3 vertices, got " + std::to_string(vertices.size()));
  }
  for (std::size_t k = 0; k < vertices.size(); ++k) {
    if (!vertices[k].allFinite()) {
      Reject("vertex " + std::to_string(k) + " has a non-finite coordinate; use finite numbers");
    }
  }
  const double diameter = MaxPairwiseDistance(vertices);
  if (!(diameter > 0.0) || !std::isfinite(diameter)) {
    Reject("all vertices coincide (or the coordinates overflow)" + fix);
  }
  const double merge_length = kVertexMergeTolerance * diameter;
  // A turn whose |cross product| of the unit-free edge vectors falls below this
  // is straight (see kVertexMergeTolerance in the header).
  const double straight_cross = kVertexMergeTolerance * diameter * diameter;

  const int n_in = static_cast<int>(vertices.size());
  for (int k = 0; k < n_in; ++k) {
    const int next = (k + 1) % n_in;
    if ((vertices[next] - vertices[k]).norm() <= merge_length) {
      Reject("vertices " + std::to_string(k) + " and " + std::to_string(next) +
             " are repeated at " + Format(vertices[k]) + "; remove the duplicate");
    }
  }

  // All vertices on one line: zero area, whatever their order. Measured as
  // the largest distance from the line through a diameter pair.
  {
    int a = 0;
    int b = 1;
    for (int i = 0; i < n_in; ++i) {
      for (int j = i + 1; j < n_in; ++j) {
        if ((vertices[i] - vertices[j]).norm() == diameter) {
          a = i;
          b = j;
        }
      }
    }
    const Vec2 axis = (vertices[b] - vertices[a]) / diameter;
    double off_axis = 0.0;
    for (const Vec2& v : vertices)
      off_axis = std::max(off_axis, std::abs(Cross(axis, v - vertices[a])));
    if (off_axis <= merge_length) Reject("the vertices are collinear (zero area)" + fix);
  }

  // Drop collinear intermediate vertices (interior angle pi). A vertex where
  // the boundary folds back on itself (angle 0) is a degenerate spike.
  std::vector<int> keep(vertices.size());
  for (int k = 0; k < n_in; ++k) keep[k] = k;
  bool removed = true;
  while (removed && keep.size() >= 3) {
    removed = false;
    const int n = static_cast<int>(keep.size());
    for (int k = 0; k < n; ++k) {
      const Vec2& prev = vertices[keep[(k + n - 1) % n]];
      const Vec2& cur = vertices[keep[k]];
      const Vec2& next = vertices[keep[(k + 1) % n]];
      const Vec2 in_edge = cur - prev;
      const Vec2 out_edge = next - cur;
      if (std::abs(Cross(in_edge, out_edge)) > straight_cross) continue;
      if (in_edge.dot(out_edge) < 0.0) {
        Reject("the boundary folds back on itself at vertex " + std::to_string(keep[k]) + " " +
               Format(cur) + fix);
      }
      keep.erase(keep.begin() + k);
      removed = true;
      break;
    }
  }
  Points reduced;
  reduced.reserve(keep.size());
  for (int k : keep) reduced.push_back(vertices[k]);

  const double signed_area = SignedArea(reduced);
  if (reduced.size() < 3) Reject("the vertices are collinear (zero area)" + fix);
  if (std::abs(signed_area) <= straight_cross) {
    // Not all on one line (checked above), so the lobes cancel: a bow tie.
    if (FindCrossingEdges(reduced).first >= 0) Reject("the boundary is self-intersecting" + fix);
    Reject("the polygon has zero area" + fix);
  }
  if (signed_area < 0.0) std::reverse(reduced.begin(), reduced.end());

  // Now counter-clockwise by area. Convex and simple iff every turn is to the
  // left and the boundary winds around exactly once (total turning 2 pi).
  const int n = static_cast<int>(reduced.size());
  double total_turning = 0.0;
  int right_turn = -1;
  for (int k = 0; k < n; ++k) {
    const Vec2 in_edge = reduced[k] - reduced[(k + n - 1) % n];
    const Vec2 out_edge = reduced[(k + 1) % n] - reduced[k];
    const double cross = Cross(in_edge, out_edge);
    if (cross < 0.0 && right_turn < 0) right_turn = k;
    total_turning += std::atan2(cross, in_edge.dot(out_edge));
  }
  // The total turning of a closed polygon is a multiple of 2 pi; 0.5 rad is
  // far below the 2 pi gap between winding numbers and far above rounding.
  constexpr double kTurningSlack = 0.5;
  const bool winds_once = std::abs(total_turning - 2.0 * std::numbers::pi) < kTurningSlack;
  if (right_turn >= 0 || !winds_once) {
    const auto [a, b] = FindCrossingEdges(reduced);
    if (a >= 0 || !winds_once) {
      Reject("the boundary is self-intersecting" +
             (a >= 0 ? " (edges starting at " + Format(reduced[a]) + " and " + Format(reduced[b]) +
                           " cross)"
                     : std::string()) +
             fix);
    }
    Reject("the polygon is not convex at vertex " + Format(reduced[right_turn]) + fix);
  }

  vertices_ = std::move(reduced);
  area_ = std::abs(signed_area);
  diameter_ = MaxPairwiseDistance(vertices_);
  // Area centroid from the triangle fan about v_0.
  const Vec2& origin = vertices_[0];
  Vec2 weighted = Vec2::Zero();
  for (int k = 1; k + 1 < n; ++k) {
    const Vec2 a = vertices_[k] - origin;
    const Vec2 b = vertices_[k + 1] - origin;
    weighted += Cross(a, b) * (a + b);
  }
  centroid_ = origin + weighted / (6.0 * area_);
}

double ConvexPolygon::EdgeDistance(int k, const Vec2& q) const {
  const Vec2& a = vertices_[k];
  const Vec2& b = vertices_[(k + 1) % size()];
  const Vec2 edge = b - a;
  return Cross(edge, q - a) / edge.norm();
}

bool ConvexPolygon::Contains(const Vec2& q, double tolerance) const {
  for (int k = 0; k < size(); ++k) {
    // Written so that a NaN distance is outside: a NaN point, or one so far
    // out that the cross product overflows to inf - inf.
    if (!(EdgeDistance(k, q) >= -tolerance)) return false;
  }
  return true;
}

}  // namespace covgame
