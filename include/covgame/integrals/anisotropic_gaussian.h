// Exact moments of an anisotropic Gaussian over a convex polygon and along a
// segment (paper, eq. phij with a general covariance Sigma), by whitening.
//
//   phi(q) = exp(-(q - s)^T Sigma^{-1} (q - s) / 2) / (2 pi sqrt(det Sigma)).
//
// With Sigma = L L^T (Cholesky, L lower triangular with a positive diagonal)
// and q - s = L z, dq = det L dz and phi(q) dq = psi2(z) dz, psi2 the standard
// bivariate normal. So for any g,
//   \int_V g(q - s) phi(q) dq = \int_{V'} g(L z) psi2(z) dz,  V' = L^{-1}(V - s),
// and the moments over V are those of psi2 over the convex polygon V' (the
// isotropic closed forms of gaussian_moments.h with sigma = 1) mapped back:
//   M_0 = K_0,  M_1 = L K_1,  M_2 = L K_2 L^T,  M_3 = K_3 x_1 L x_2 L x_3 L.
// Along a segment A -> B, dl = |B - A| / |L^{-1}(B - A)| dl_z and
// phi = psi2 / det L. L^{-1} has det > 0, so orientation is kept and the
// edge numbering of a counter-clockwise polygon carries over to V'.
// See docs/derivations.md, "Anisotropic covariances".
#pragma once

#include <Eigen/Core>
#include <optional>

#include "covgame/geometry/types.h"
#include "covgame/integrals/gaussian_moments.h"

namespace covgame {

// Largest accepted condition number lambda_max / lambda_min of a covariance.
// The whitening map L^{-1} stretches lengths by up to sqrt(condition) in one
// direction relative to the other; the accuracy test covers eigenvalue
// ratios up to 1e4 at <= 1e-12 relative, and the Cholesky factor (computed
// from an fma-accurate determinant) keeps about eps * condition relative
// accuracy in its smaller diagonal entry, so 1e8 still leaves 1e-8 on the
// second-order quantities of the most elongated density, and beyond it the
// matrix is numerically close to singular.
inline constexpr double kMaxCovarianceCondition = 1e8;

// A symmetric positive definite 2x2 covariance with its derived factors.
struct GaussianCovariance {
  Eigen::Matrix2d sigma = Eigen::Matrix2d::Identity();      // Sigma
  Eigen::Matrix2d chol = Eigen::Matrix2d::Identity();       // L, Sigma = L L^T
  Eigen::Matrix2d chol_inv = Eigen::Matrix2d::Identity();   // L^{-1}
  Eigen::Matrix2d precision = Eigen::Matrix2d::Identity();  // Sigma^{-1}
  double det_chol = 1.0;                                    // det L = sqrt(det Sigma)
  double lambda_min = 1.0;                                  // eigenvalues of Sigma
  double lambda_max = 1.0;

  // Factors `matrix`. Throws std::invalid_argument (message without a
  // prefix, to be prefixed with the adversary by the caller) if an entry is
  // not finite, the matrix is not symmetric, not positive definite (which
  // includes singular), or its condition number exceeds
  // kMaxCovarianceCondition.
  static GaussianCovariance FromMatrix(const Eigen::Matrix2d& matrix);
};

// Moments of orders 0..3 of phi over the convex polygon, central about s
// (same layout as GaussianPolygonMoments). Accuracy: <= 1e-12 relative to
// the size of each order, over eigenvalue ratios up to 1e4 and every
// orientation, for cells near the Gaussian and in its far tail down to
// where the moments underflow (tests/integrals/anisotropic_gaussian_test.cc,
// against 25-digit references: strip quadrature, and polar coordinates
// about s for the far rows). A cell with mass below kAnisotropicFarTailMass
// takes the moments about one of its points, shifted to s (see the .cc).
inline constexpr double kAnisotropicFarTailMass = 1e-6;
PolygonMoments AnisotropicGaussianPolygonMoments(const Points& polygon,
                                                 const Vec2& s,
                                                 const GaussianCovariance& cov);

// Rigorous upper bound on m0 = \int_V phi: the half-plane bound
// Q(d') = erfc(d' / sqrt 2) / 2 in the whitened frame, d' the distance from
// the origin to V' (1 when s lies in V). Never below the true mass.
double AnisotropicGaussianMassUpperBound(const Points& polygon,
                                         const Vec2& s,
                                         const GaussianCovariance& cov);

// The pair integrals for a site p (SitePairIntegrals: \int phi,
// \int (q - p) phi, \int |q - p|^2 phi, \int (q - s) |q - p|^2 phi), the
// anisotropic counterpart of GaussianSitePairIntegrals and the game's route
// (game.cc, IntegratePair): from the whitened central moments unless
// PreferMomentsAboutPoint (with scale sqrt(lambda_min)) or the central
// route's condition number counting the unwhitening (anisotropic_gaussian.cc,
// UnwhitenedPairCondition) asks for the pair integrals about p in the
// whitened nearest-point frame (internal::AnisotropicSitePairAboutPoint); a
// pair predicted ill-conditioned from its geometry alone
// (internal::AnisotropicPredictedShiftCondition) goes to the latter without
// the central moments. Accuracy, relative to each quantity's scale
// (tests/integrals/anisotropic_gaussian_test.cc), over eigenvalue ratios up
// to 1e4: the route about p <= 1e-12 against the 25-digit references shifted
// to p and the 40-digit references about p (measured worst 2.2e-13); the
// game's route <= 2e-12 on the shifted references (worst 1.3e-12: a cell
// containing s, where only the central route applies, its third-order
// quantity from the whitened closed forms mapped back by L) and <= 2e-11 on
// the cells far along the axes of ratio 1e2..1e4 Gaussians (worst 1.4e-11,
// the central route of a pair below the unwhitened condition limit).
SitePairIntegrals AnisotropicGaussianSitePairIntegrals(const Points& polygon,
                                                       const Vec2& s,
                                                       const GaussianCovariance& cov,
                                                       const Vec2& p);

// Line integrals of (q - s)^alpha phi(q) dl along the segment from a to b
// (arc length), |alpha| <= 2.
SegmentIntegrals AnisotropicGaussianSegmentIntegrals(const Vec2& a,
                                                     const Vec2& b,
                                                     const Vec2& s,
                                                     const GaussianCovariance& cov);

namespace internal {

// z = L^{-1} w by forward substitution.
Vec2 Whiten(const Vec2& w, const GaussianCovariance& cov);

// The whitened vertices L^{-1}(v - s) of a polygon.
Points WhitenPolygon(const Points& polygon, const Vec2& s, const GaussianCovariance& cov);

// The moments of u = A u' from the moments K of u' (the same density and
// region, in coordinates u' = A^{-1} u): M0 = K0, M1 = A K1, M2 = A K2 A^T and
// M_abc = sum A_ad A_be A_cf K_def. A rotation takes moments from a local
// frame back to the plane; A = L unwhitens.
PolygonMoments MapMoments(const PolygonMoments& standard, const Eigen::Matrix2d& A);

// Moments over V from the standard moments K of psi2 over V' (the result of
// GaussianPolygonMoments(V', 0, 1)): MapMoments(K, L).
PolygonMoments UnwhitenMoments(const PolygonMoments& standard, const GaussianCovariance& cov);

// Moments about c of the Gaussian with covariance `cov` at s, in the
// nearest-point frame of the whitened polygon (StandardMomentsAboutPoint),
// with coordinates relative to the vertex nearest to s; nullopt when s is
// inside the polygon.
std::optional<PolygonMoments> AnisotropicMomentsAboutPoint(const Points& polygon,
                                                           const Vec2& s,
                                                           const GaussianCovariance& cov,
                                                           const Vec2& c);

// The pair integrals for the site p by the same quadrature, with |q - p|^2
// and (q - p) |q - p|^2 integrated in the original frame node by node
// (internal::StandardSitePairAboutPoint with map = L) rather than from
// AnisotropicMomentsAboutPoint mapped back by L, whose contraction of an
// elongated cell's nearly rank-one second moments with L L^T loses up to
// cond(Sigma) eps (measured 7.3e-12 at eigenvalue ratio 1e4); nullopt when s
// is inside the polygon.
std::optional<SitePairIntegrals> AnisotropicSitePairAboutPoint(const Points& polygon,
                                                               const Vec2& s,
                                                               const GaussianCovariance& cov,
                                                               const Vec2& p);

// Segment integrals along A -> B from the standard ones (sigma = 1, s = 0)
// along L^{-1}(A - s) -> L^{-1}(B - s).
SegmentIntegrals UnwhitenSegment(const SegmentIntegrals& standard,
                                 const Vec2& a,
                                 const Vec2& b,
                                 const GaussianCovariance& cov);

// PredictedShiftCondition for an anisotropic density:
// (|p - s| + |q0 - s|)^2 / |p - q0|^2 with q0 the point of the polygon
// nearest to s in the Mahalanobis metric (q0 = s + L z0, z0 the point of the
// whitened polygon `whitened` = L^{-1}(V - s) nearest to the origin), near
// which a far Gaussian puts its mass: then M1 ~ (q0 - s) m, tr M2 ~
// |q0 - s|^2 m and m_hat ~ |p - q0|^2 m, so the shift's terms
// tr M2 + 2 |r.M1| + |r|^2 M0 are about (|r| + |q0 - s|)^2 m. (The
// isotropic prediction keeps only |r|^2; a far anisotropic pair lies along
// the major axis, where tr M2 is as large as |r|^2 M0: in the M = 1000
// benchmark case |r|^2 alone predicts 187 of the 1839 pairs that end on the
// direct route, this form 917, and 14 that would not.)
// Only chooses the cheaper route.
double AnisotropicPredictedShiftCondition(const Points& whitened,
                                          const Vec2& s,
                                          const GaussianCovariance& cov,
                                          const Vec2& p);

// AnisotropicGaussianSitePairIntegrals with the whitened edge terms of the
// central route taken from `source` (as AnisotropicGaussianPolygonMoments).
SitePairIntegrals AnisotropicSitePairIntegrals(const Points& polygon,
                                               const Vec2& s,
                                               const GaussianCovariance& cov,
                                               const Vec2& p,
                                               EdgeTermSource& source);

// AnisotropicGaussianPolygonMoments with the whitened edge terms taken from
// `source` (see internal::GaussianPolygonMoments: the edge indices are those
// of `polygon` when it is counter-clockwise).
PolygonMoments AnisotropicGaussianPolygonMoments(const Points& polygon,
                                                 const Vec2& s,
                                                 const GaussianCovariance& cov,
                                                 EdgeTermSource& source);

}  // namespace internal

}  // namespace covgame
