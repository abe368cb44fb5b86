// Random convex polygons and points drawn from fuzzer bytes, shared by the
// geometry and moment targets.
#pragma once

#include <fuzzer/FuzzedDataProvider.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "covgame/geometry/convex_polygon.h"
#include "covgame/geometry/types.h"

namespace covgame::fuzz {

// A power of ten in [10^lo, 10^hi].
inline double PowerOfTen(FuzzedDataProvider& in, int lo, int hi) {
  return std::pow(10.0, in.ConsumeIntegralInRange<int>(lo, hi));
}

// A convex polygon: a square, a thin rectangle, or 3..12 vertices at sorted
// angles on an ellipse (some angles may repeat or nearly so: near-degenerate
// polygons), at a scale from 1e-6 to 1e6, off the origin. nullopt when the
// vertices do not form a valid polygon (ConvexPolygon's documented error).
inline std::optional<ConvexPolygon> ConsumeConvexPolygon(FuzzedDataProvider& in) {
  const double scale = PowerOfTen(in, -6, 6);
  const Vec2 offset(in.ConsumeFloatingPointInRange<double>(-10.0, 10.0) * scale,
                    in.ConsumeFloatingPointInRange<double>(-10.0, 10.0) * scale);
  Points vertices;
  switch (in.ConsumeIntegralInRange<int>(0, 2)) {
    case 0:
      vertices = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      break;
    case 1: {
      const double aspect = PowerOfTen(in, -6, 0);
      vertices = {{0, 0}, {1, 0}, {1, aspect}, {0, aspect}};
      break;
    }
    default: {
      const int n = in.ConsumeIntegralInRange<int>(3, 12);
      const double ry = in.ConsumeFloatingPointInRange<double>(1e-3, 1.0);
      std::vector<double> angles(n);
      for (double& a : angles)
        a = in.ConsumeFloatingPointInRange<double>(0.0, 2 * std::numbers::pi);
      std::sort(angles.begin(), angles.end());
      for (double a : angles) vertices.emplace_back(std::cos(a), ry * std::sin(a));
      break;
    }
  }
  for (Vec2& v : vertices) v = offset + scale * v;
  try {
    return ConvexPolygon(vertices);
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

// A point of the closed polygon: uniform-ish in the fan triangle (centroid,
// v_k, v_k+1), exactly a vertex, or on an edge.
inline Vec2 ConsumePointIn(FuzzedDataProvider& in, const ConvexPolygon& domain) {
  const Points& v = domain.vertices();
  const int k = in.ConsumeIntegralInRange<int>(0, domain.size() - 1);
  const Vec2& a = v[k];
  const Vec2& b = v[(k + 1) % v.size()];
  switch (in.ConsumeIntegralInRange<int>(0, 3)) {
    case 0:
      return a;
    case 1:
      return a + in.ConsumeProbability<double>() * (b - a);
    default: {
      double u = in.ConsumeProbability<double>();
      double w = in.ConsumeProbability<double>();
      if (u + w > 1.0) {
        u = 1.0 - u;
        w = 1.0 - w;
      }
      const Vec2 c = domain.centroid();
      return c + u * (a - c) + w * (b - c);
    }
  }
}

}  // namespace covgame::fuzz
