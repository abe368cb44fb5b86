#include "covgame/geometry/convex_polygon.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace covgame {
namespace {

// Area, centroid and diameter of small hand-made polygons are sums of a few
// products of O(1..100) numbers: exact up to a few ulps.
constexpr double kExact = 1e-12;

Points Square(double side) { return {{0, 0}, {side, 0}, {side, side}, {0, side}}; }

// Expects the constructor to throw std::invalid_argument whose message
// contains `needle`.
::testing::AssertionResult RejectsWith(const Points& vertices, const std::string& needle) {
  try {
    ConvexPolygon polygon(vertices);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    if (what.find(needle) == std::string::npos) {
      return ::testing::AssertionFailure()
             << "message \"" << what << "\" lacks \"" << needle << "\"";
    }
    if (what.find('\n') != std::string::npos) {
      return ::testing::AssertionFailure() << "message is not one line: " << what;
    }
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "no std::invalid_argument thrown";
}

TEST(ConvexPolygon, StoresCounterClockwiseWhateverTheInputOrientation) {
  const Points clockwise = {{0, 0}, {0, 2}, {3, 2}, {3, 0}};
  const ConvexPolygon polygon(clockwise);
  ASSERT_EQ(polygon.size(), 4);
  EXPECT_GT(SignedArea(polygon.vertices()), 0.0);
  EXPECT_NEAR(polygon.area(), 6.0, kExact);
  // Same vertex set as the input.
  for (const Vec2& v : clockwise) {
    bool found = false;
    for (const Vec2& w : polygon.vertices()) found = found || (v - w).norm() == 0.0;
    EXPECT_TRUE(found) << v.transpose();
  }
  const ConvexPolygon ccw(Square(1.0));
  EXPECT_EQ(ccw.vertices(), Square(1.0));  // already CCW: kept as given
}

TEST(ConvexPolygon, SignedAreaSignFollowsOrientation) {
  Points square = Square(2.0);
  EXPECT_NEAR(SignedArea(square), 4.0, kExact);
  std::reverse(square.begin(), square.end());
  EXPECT_NEAR(SignedArea(square), -4.0, kExact);
}

TEST(ConvexPolygon, SquareAreaCentroidDiameter) {
  const ConvexPolygon square(Square(150.0));
  EXPECT_NEAR(square.area(), 22500.0, kExact * 22500.0);
  EXPECT_NEAR(square.centroid().x(), 75.0, kExact * 150.0);
  EXPECT_NEAR(square.centroid().y(), 75.0, kExact * 150.0);
  EXPECT_NEAR(square.diameter(), 150.0 * std::sqrt(2.0), kExact * 150.0);
}

TEST(ConvexPolygon, TriangleAreaCentroidDiameter) {
  // Right triangle with legs 3 and 4, shifted far from the origin: centroid is
  // the vertex mean, diameter the hypotenuse 5.
  const Vec2 shift(1000.0, -2000.0);
  const ConvexPolygon triangle({shift + Vec2(0, 0), shift + Vec2(3, 0), shift + Vec2(0, 4)});
  EXPECT_NEAR(triangle.area(), 6.0, 1e-9);  // 1e-9: products of 1e3-sized numbers
  EXPECT_NEAR((triangle.centroid() - (shift + Vec2(1.0, 4.0 / 3.0))).norm(), 0.0, 1e-9);
  EXPECT_NEAR(triangle.diameter(), 5.0, kExact);
}

TEST(ConvexPolygon, RegularHexagonAreaCentroidDiameter) {
  Points hexagon;
  const Vec2 centre(2.0, -1.0);
  for (int k = 0; k < 6; ++k) {
    const double angle = std::numbers::pi / 3.0 * k;
    hexagon.push_back(centre + Vec2(std::cos(angle), std::sin(angle)));
  }
  const ConvexPolygon polygon(hexagon);
  EXPECT_NEAR(polygon.area(), 1.5 * std::sqrt(3.0), kExact);
  EXPECT_NEAR((polygon.centroid() - centre).norm(), 0.0, kExact);
  EXPECT_NEAR(polygon.diameter(), 2.0, kExact);
}

TEST(ConvexPolygon, RemovesCollinearIntermediateVertices) {
  // Square with a midpoint on every side and a repeated-direction corner run.
  const Points input = {{0, 0}, {1, 0}, {2, 0}, {2, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}};
  const ConvexPolygon polygon(input);
  ASSERT_EQ(polygon.size(), 4);
  EXPECT_NEAR(polygon.area(), 4.0, kExact);
  for (const Vec2& v : polygon.vertices()) {
    EXPECT_TRUE((v.x() == 0.0 || v.x() == 2.0) && (v.y() == 0.0 || v.y() == 2.0)) << v.transpose();
  }
}

TEST(ConvexPolygon, RejectsTooFewVertices) {
  EXPECT_TRUE(RejectsWith({}, "at least 3"));
  EXPECT_TRUE(RejectsWith({{0, 0}, {1, 0}}, "at least 3"));
}

TEST(ConvexPolygon, RejectsNonFinite) {
  EXPECT_TRUE(RejectsWith({{0, 0}, {1, 0}, {0, std::nan("")}}, "non-finite"));
  EXPECT_TRUE(RejectsWith({{0, 0}, {INFINITY, 0}, {0, 1}}, "non-finite"));
}

TEST(ConvexPolygon, RejectsRepeatedVertices) {
  EXPECT_TRUE(RejectsWith({{0, 0}, {1, 0}, {1, 0}, {0, 1}}, "repeated"));
  // Closing vertex repeated at the end, a common input mistake.
  EXPECT_TRUE(RejectsWith({{0, 0}, {1, 0}, {0, 1}, {0, 0}}, "repeated"));
}

TEST(ConvexPolygon, RejectsCollinearAndZeroArea) {
  EXPECT_TRUE(RejectsWith({{0, 0}, {1, 1}, {2, 2}}, "collinear"));
  EXPECT_TRUE(RejectsWith({{0, 0}, {2, 2}, {1, 1}, {3, 3}}, "collinear"));
  EXPECT_TRUE(RejectsWith({{1, 1}, {1, 1}, {1, 1}}, "coincide"));
}

TEST(ConvexPolygon, RejectsNonConvex) {
  // Arrowhead: vertex (1, 0.5) is reflex.
  EXPECT_TRUE(RejectsWith({{0, 0}, {2, 0}, {1, 0.5}, {2, 2}, {0, 2}}, "not convex"));
  // Clockwise input with a reflex vertex is rejected too.
  EXPECT_TRUE(RejectsWith({{0, 2}, {2, 2}, {1, 0.5}, {2, 0}, {0, 0}}, "not convex"));
  // A spike folding back along an edge.
  EXPECT_TRUE(RejectsWith({{0, 0}, {2, 0}, {1, 0}, {0, 1}}, "folds back"));
}

TEST(ConvexPolygon, RejectsSelfIntersecting) {
  // Bow tie.
  EXPECT_TRUE(RejectsWith({{0, 0}, {1, 1}, {1, 0}, {0, 1}}, "self-intersecting"));
  // Pentagram: every turn is to the left but the boundary winds twice.
  Points star;
  for (int k = 0; k < 5; ++k) {
    const double angle = 2.0 * std::numbers::pi * (2 * k) / 5.0;
    star.push_back({std::cos(angle), std::sin(angle)});
  }
  EXPECT_TRUE(RejectsWith(star, "self-intersecting"));
}

TEST(ConvexPolygon, ContainsWithAndWithoutSlack) {
  const ConvexPolygon triangle({{0, 0}, {4, 0}, {0, 4}});
  EXPECT_TRUE(triangle.Contains({1, 1}));
  EXPECT_TRUE(triangle.Contains({0, 0}));  // vertex
  EXPECT_TRUE(triangle.Contains({2, 2}));  // on the hypotenuse
  EXPECT_TRUE(triangle.Contains({2, 0}));  // on an edge
  EXPECT_FALSE(triangle.Contains({3, 3}));
  EXPECT_FALSE(triangle.Contains({-0.1, 1}));
  EXPECT_FALSE(triangle.Contains({1, -1e-9}));
  EXPECT_TRUE(triangle.Contains({1, -1e-9}, 1e-8));
  EXPECT_FALSE(triangle.Contains({1, -1e-7}, 1e-8));
}

// A point so far out that the edge cross products overflow (inf - inf is
// NaN) is outside, and so is a NaN point. Found by tests/fuzz/fuzz_voronoi:
// the clipped Voronoi accepted such a site and built cells for it.
TEST(ConvexPolygon, ContainsIsFalseWhenTheDistanceOverflows) {
  const ConvexPolygon triangle({{408.00456975157812, -480.11510929223738},
                                {247.35137372187177, -432.53989152156737},
                                {226.67769857820366, -515.05254718201923}});
  EXPECT_FALSE(triangle.Contains({-1.4543985649284726e308, -8.217776581336017e307}));
  EXPECT_FALSE(triangle.Contains({-1.4543985649284726e308, -8.217776581336017e307}, 1e-9));
  EXPECT_FALSE(triangle.Contains({std::nan(""), 0.0}));
  EXPECT_TRUE(triangle.Contains(triangle.centroid()));
}

TEST(ConvexPolygon, EdgeDistanceIsSignedPositiveInside) {
  const ConvexPolygon square(Square(2.0));
  // Edge 0 runs along y = 0; edge 1 along x = 2.
  EXPECT_NEAR(square.EdgeDistance(0, {1.0, 0.5}), 0.5, kExact);
  EXPECT_NEAR(square.EdgeDistance(0, {1.0, -0.5}), -0.5, kExact);
  EXPECT_NEAR(square.EdgeDistance(1, {1.5, 1.0}), 0.5, kExact);
}

}  // namespace
}  // namespace covgame
