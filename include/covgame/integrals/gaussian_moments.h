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
#include <array>
#include <optional>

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

// The sizes of the sums that form the standardised moments K of
// GaussianPolygonMoments, order by order: sum_e |mass_term| for K_0 and, for
// orders 1..3, the sums over edges of the norms of their contributions (with
// K_0's share in K_2 and K_1's in K_3). A sum's rounding, and its terms'
// relative errors, move K_k by about eps times its size, which exceeds |K_k|
// where the edge terms cancel (a far or thin cell). For a cell taken by the
// Taylor series the sizes are those of the K themselves. In standardised units.
struct EdgeSumSizes {
  std::array<double, 4> order{};
};

// GaussianPolygonMoments that also reports the EdgeSumSizes (same results).
PolygonMoments GaussianPolygonMoments(const Points& polygon,
                                      const Vec2& s,
                                      double sigma,
                                      EdgeTermSource& source,
                                      EdgeSumSizes& sizes);

// Moments of the standard bivariate normal psi2 about a point c over a
// convex polygon (either orientation), in standardised coordinates relative
// to an anchor near the polygon (NearestVertex): `v` the vertices, `o` the
// Gaussian's centre and `c` the expansion point. Returns N_alpha = \int (x - c)^alpha psi2 in the
// layout of PolygonMoments, by the nearest-point frame quadrature of moments_about_point.cc, which
// keeps ~1e-14 relative accuracy however far the centre lies from the polygon (where shifting
// central moments would cancel). Returns nullopt when the centre is inside or on the polygon (there
// the central moments are well conditioned) or the polygon is degenerate; moments that underflow
// are returned as 0.
std::optional<PolygonMoments> StandardMomentsAboutPoint(const Points& v,
                                                        const Vec2& o,
                                                        const Vec2& c);

// Whether the pair integrals should come from moments about the site
// (StandardMomentsAboutPoint) rather than from central moments: when the
// shift's condition number kappa exceeds kShiftConditionLimit, or when the
// central route's rounding of the standardised vertices z_k = (q_k - s) /
// scale (absolute error ~eps |z_k|) would move a far cell's mass, which
// varies as e^{-d^2/2}, by more than ~eps d max|z_k| >
// eps kCentralRoundingLimit (d is bounded above by the nearest vertex's
// distance). `scale` is sigma, or sqrt(lambda_min) of an anisotropic
// covariance.
bool PreferMomentsAboutPoint(double kappa, const Points& polygon, const Vec2& s, double scale);

// A prediction, from the geometry alone, of the shift condition number kappa
// of the pair (polygon, s) for the site p: |p - s|^2 / |p - q0|^2, with q0
// the point of the polygon's boundary nearest to s. A Gaussian far from the
// cell puts its mass within ~sigma^2 / d of q0, so that m_hat ~ |p - q0|^2 m
// while the shift's terms are ~|p - s|^2 m. The game uses it only to choose
// the cheaper route: a pair predicted above kShiftConditionLimit goes to the
// direct route (exact for any centre outside the cell) without the central
// moments first; any other pair still checks the measured kappa.
double PredictedShiftCondition(const Points& polygon, const Vec2& s, const Vec2& p);

// The point of the polygon's boundary nearest to s (the first such point
// in edge order); `polygon` must have a vertex.
Vec2 NearestBoundaryPoint(const Points& polygon, const Vec2& s);

// Moments about c of the isotropic Gaussian at s, in the nearest-point frame
// with coordinates relative to the vertex nearest to s; nullopt when s is
// inside the polygon.
std::optional<PolygonMoments> IsotropicMomentsAboutPoint(const Points& polygon,
                                                         const Vec2& s,
                                                         double sigma,
                                                         const Vec2& c);

// The vertex of `polygon` nearest to s (the anchor of the local coordinates
// above: differences from it keep their relative precision).
Vec2 NearestVertex(const Points& polygon, const Vec2& s);

// Moments about c = s + r from the central moments about s (binomial shift),
// and the shift's condition number for the second order,
//   kappa = (tr M2 + 2 |r.M1| + |r|^2 M0) / |\int |q - c|^2 phi|
// (infinity when that integral rounds to 0 or below). The shifted moments
// carry about kappa times the central moments' relative error.
PolygonMoments ShiftMoments(const PolygonMoments& central, const Vec2& r, double& kappa);

}  // namespace internal

// The four integrals of a (cell, Gaussian) pair of the game for a site p
// (paper, eqs. mij, cpi, mhat, chat), with r = p - s.
struct SitePairIntegrals {
  double m = 0.0;                   // \int phi
  Vec2 first_p = Vec2::Zero();      // \int (q - p) phi
  double m_hat = 0.0;               // \int |q - p|^2 phi
  Vec2 first_s_hat = Vec2::Zero();  // \int (q - s) |q - p|^2 phi
};

namespace internal {

// The pair integrals from central moments about s, each in the form that is
// well conditioned when s is inside or near the cell:
//   first_p = M1 - r M0,  m_hat = tr M2 - 2 r.M1 + |r|^2 M0,
//   first_s_hat = \int w |w|^2 - 2 M2 r + |r|^2 M1   (w = q - s),
// with kappa the condition number of m_hat (ShiftMoments).
SitePairIntegrals SitePairFromCentral(const PolygonMoments& central, const Vec2& r, double& kappa);

// The condition number of the pair integrals formed from central moments by
// SitePairFromCentral, counting the moments' own rounding: `standard` the
// standardised moments K (GaussianPolygonMoments with sigma = 1, s = 0) and
// `sizes` their EdgeSumSizes, mapped back to the plane by a linear map of
// norm at most l (sigma, or sqrt(lambda_max) of an anisotropic covariance),
// r = p - s and `pair` the pair integrals they gave. K_k carries errors of
// some eps times S_k = max(size_k, |K_k|), the map multiplies an order-k entry
// by at most l^k and the shift to p adds terms of up to |r|^j times those, so
// each pair quantity carries about eps times
//   first:  (l S1 + |r| S0) / sqrt(m m_hat),
//   second: (l^2 S2 + 2 |r| l S1 + |r|^2 S0) / m_hat,
//   third:  (l^3 S3 + 2 |r| l^2 S2 + |r|^2 l S1) / (|r| m_hat + m_hat^{3/2} / sqrt(m)),
// relative to its scale (those of the pair contract); returns the largest of
// the three (S2 as tr K2 in the second, |K2| in the third; S3 as sum|K3|).
// Without the sizes (|K_k| alone) it would be about the shift's kappa, which
// runs low by up to ~15x where the edge terms cancel (far or thin cells).
double CentralRouteCondition(const PolygonMoments& standard,
                             const EdgeSumSizes& sizes,
                             const Vec2& r,
                             double l,
                             const SitePairIntegrals& pair);

// The pair integrals for the site p of the isotropic Gaussian (s, sigma)
// over `polygon`: the moments about p (IsotropicMomentsAboutPoint) for a
// pair predicted above kShiftConditionLimit, else the central moments (edge
// terms from `source`) unless PreferMomentsAboutPoint sends the pair to the
// moments about p after all. The game's route (game.cc) and
// GaussianSitePairIntegrals'.
SitePairIntegrals IsotropicSitePairIntegrals(
    const Points& polygon, const Vec2& s, double sigma, const Vec2& p, EdgeTermSource& source);

// The pair integrals from moments N about the site (u = q - p): the form
// that is well conditioned when s is far from the cell,
//   first_p = N1,  m_hat = tr N2,  first_s_hat = \int u |u|^2 + r m_hat.
SitePairIntegrals SitePairFromAbout(const PolygonMoments& about, const Vec2& r);

// The pair integrals for the site p = c of a Gaussian whose density over the
// plane is that of psi2 over `v` under q - anchor = map z (map = L, the
// Cholesky factor, for an anisotropic covariance): `v`, `o` and `c` as for
// StandardMomentsAboutPoint (standardised, relative to the anchor), and
// r = p - s in the plane. The quadrature of StandardMomentsAboutPoint, with
// the weights |q - p|^2 and (q - p) |q - p|^2 integrated in the plane node by
// node (the square completed along each chord, moments_about_point.cc)
// instead of mapping the moments about c back by `map`, which loses up to
// cond(map)^2 eps for an elongated map. nullopt as StandardMomentsAboutPoint.
std::optional<SitePairIntegrals> StandardSitePairAboutPoint(
    const Points& v, const Vec2& o, const Vec2& c, const Eigen::Matrix2d& map, const Vec2& r);

}  // namespace internal

// Moments of phi about the point c (orders 0..3),
//   N_alpha = \int_V (q - c)^alpha phi(q) dq,
// in the layout of PolygonMoments. Shifted from the central moments when
// that is well conditioned, else computed in the nearest-point frame, so
// they keep ~1e-13 relative accuracy for s anywhere outside V (checked to
// 40 sigma in tests/integrals/moments_about_point_test.cc).
PolygonMoments GaussianPolygonMomentsAbout(const Points& polygon,
                                           const Vec2& s,
                                           double sigma,
                                           const Vec2& c);

// The pair integrals for a site p, to ~1e-13 relative for s anywhere (inside
// the cell or up to where they underflow): from the central moments when
// their condition number is at most kShiftConditionLimit, else from the
// moments about p in the nearest-point frame.
SitePairIntegrals GaussianSitePairIntegrals(const Points& polygon,
                                            const Vec2& s,
                                            double sigma,
                                            const Vec2& p);

// Largest shift condition number (internal::ShiftMoments) accepted before
// the moments about a point are recomputed directly. The shifted integrals
// carry about kappa * 2e-15 relative error in the far regime (measured
// against the long-double reference: 6.1e-12 at kappa = 2.9e3), so 200
// keeps them within ~4e-13 of the 1e-12 contract. Not everywhere: on the
// M = 1000 benchmark's pairs (cells ~3 sigma wide, bench/eval_cases.h),
// against the moments about the site, the central route's error reaches
// 8.7e-15 kappa, and 1.4e-12 to 1.6e-12 on a few pairs with kappa in
// 100..200 and in CentralRouteCondition 200..1000; the isotropic route does
// not use that condition (it does not tighten the isotropic error per unit
// of condition, unlike the anisotropic one, and costs +26 % on the 3v3 case).
inline constexpr double kShiftConditionLimit = 200.0;
// Largest d * max|z_k| (sigma units) for which the central route's vertex
// rounding is accepted: 500 eps ~ 6e-14 relative.
inline constexpr double kCentralRoundingLimit = 500.0;

}  // namespace covgame
