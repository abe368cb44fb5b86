// Exact moments of an isotropic Gaussian over a convex polygon and along a
// segment (paper, eq. phij with Sigma = sigma^2 I).
//
//   phi(q) = exp(-|q - s|^2 / (2 sigma^2)) / (2 pi sigma^2).
//
// All moments are central about the Gaussian centre s:
//   polygon:  M_alpha = \int_V (q - s)^alpha phi(q) dq,   |alpha| <= 3,
//   segment:  L_alpha = \int_{[a,b]} (q - s)^alpha phi(q) dl, |alpha| <= 2.
// The computation is closed-form (Owen's T function, erf, exp); no grid, no
// fixed-order cubature. See docs/derivations.md, "Gaussian moments".
#pragma once

#include <Eigen/Core>

#include "covgame/geometry/types.h"

namespace covgame {

struct PolygonMoments {
  double m0 = 0.0;                               // \int_V phi
  Vec2 m1 = Vec2::Zero();                        // \int_V (q-s) phi
  Eigen::Matrix2d m2 = Eigen::Matrix2d::Zero();  // \int_V (q-s)(q-s)^T phi
  // \int_V (q-s)_x^a (q-s)_y^b phi for (a,b) = (3,0), (2,1), (1,2), (0,3).
  Eigen::Vector4d m3 = Eigen::Vector4d::Zero();
};

// Moments of orders 0..3 of phi over the convex polygon `polygon` (CCW or CW
// vertices; the result is for the unsigned region). sigma > 0.
// Accuracy: relative error of order 1e-14 for well-conditioned cells, see the
// header of gaussian_moments.cc for the condition bound; values that
// underflow are returned as 0 with absolute error below 1e-300.
PolygonMoments GaussianPolygonMoments(const Points& polygon, const Vec2& s, double sigma);

// Upper bound on m0 = \int_V phi for the polygon, from the distance d between s
// and the polygon: m0 <= exp(-d^2 / (2 sigma^2)) / 2 (half-plane bound).
// Used to skip negligible (cell, adversary) pairs.
double GaussianMassUpperBound(const Points& polygon, const Vec2& s, double sigma);

struct SegmentIntegrals {
  double l0 = 0.0;                               // \int phi dl
  Vec2 l1 = Vec2::Zero();                        // \int (q-s) phi dl
  Eigen::Matrix2d l2 = Eigen::Matrix2d::Zero();  // \int (q-s)(q-s)^T phi dl
};

// Line integrals of (q - s)^alpha phi(q) along the segment from a to b, with
// dl the arc length (so the result does not depend on the direction).
SegmentIntegrals GaussianSegmentIntegrals(const Vec2& a,
                                          const Vec2& b,
                                          const Vec2& s,
                                          double sigma);

namespace internal {

// Edge-level pieces of GaussianPolygonMoments, exposed so that a caller
// holding many polygons that share edges (a Voronoi partition) can compute the
// terms of a shared edge once. Everything is in the standardised frame
// z = (q - s) / sigma of one Gaussian.

// How the polygon's mass K_0 is split over its edges (see gaussian_moments.cc):
// kFan sums the signed fan triangles (O, A, B), kBeyondEdge minus the signed
// masses beyond each edge inside its wedge.
enum class MassFormula { kFan, kBeyondEdge };

// Terms of the edge A -> B. Reversing the edge (B -> A) negates mass_term and
// leaves e0, e1, e2 (arc-length integrals) unchanged.
struct GaussianEdgeTerms {
  double mass_term = 0.0;                        // the edge's signed share of K_0
  double e0 = 0.0;                               // \int_e psi2 dl
  Vec2 e1 = Vec2::Zero();                        // \int_e z psi2 dl
  Eigen::Matrix2d e2 = Eigen::Matrix2d::Zero();  // \int_e z z^T psi2 dl
};

GaussianEdgeTerms ComputeGaussianEdgeTerms(const Vec2& za, const Vec2& zb, MassFormula formula);

// Supplies the terms of edge e (from z[e] to z[e+1 mod n] of the standardised
// counter-clockwise polygon). The default computes them; a caching source must
// return exactly what ComputeGaussianEdgeTerms(za, zb, formula) would.
class EdgeTermSource {
 public:
  virtual ~EdgeTermSource() = default;
  virtual GaussianEdgeTerms Terms(int e, const Vec2& za, const Vec2& zb, MassFormula formula) {
    (void)e;
    return ComputeGaussianEdgeTerms(za, zb, formula);
  }
};

// GaussianPolygonMoments with the edge terms taken from `source`. The edge
// indices passed to the source are those of `polygon` when it is counter-
// clockwise; for a clockwise polygon the source is bypassed (the vertex order
// is reversed internally, so indices would not match).
PolygonMoments GaussianPolygonMoments(const Points& polygon,
                                      const Vec2& s,
                                      double sigma,
                                      EdgeTermSource& source);

}  // namespace internal

}  // namespace covgame
