// Anisotropic Gaussian moments by whitening (derivation in
// docs/derivations.md, "Anisotropic covariances").
//
// Accuracy. The whitened polygon V' is computed vertex by vertex,
// z_k = L^{-1}(v_k - s), with a relative error of a few eps in each vertex;
// the isotropic closed forms then keep their accuracy (gaussian_moments.cc),
// and mapping back multiplies by L once per order, which adds a few eps of
// the order's size. The Cholesky factor is computed from an fma-accurate
// determinant, so a nearly singular Sigma does not lose its smaller factor
// to the cancellation in a c - b^2.

#include "covgame/integrals/anisotropic_gaussian.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include "internal/number_format.h"

namespace covgame {
namespace {

std::string Format(double value) { return internal::FormatSignificant(value, 6); }

// a c - b^2 with one rounding (Kahan's fma algorithm for 2x2 determinants).
double AccurateDeterminant(double a, double b, double c) {
  const double bb = b * b;
  const double bb_error = std::fma(-b, b, bb);  // bb - b^2 exactly
  const double ac_minus_bb = std::fma(a, c, -bb);
  return ac_minus_bb + bb_error;
}

// Third-moment index (xxx, xxy, xyy, yyy) of the product of three axes.
int ThirdIndex(int a, int b, int c) { return a + b + c; }

// Above this condition (internal::CentralRouteCondition with l = sqrt(lambda_max))
// a pair with s outside its cell takes the
// pair integrals about p. The central route's error, measured against the
// pair integrals about p, stays below 2.6e-15 times the condition: 2.5e-15 on
// the 4055 pairs of the M = 1000 anisotropic benchmark (eigenvalue ratio 16),
// 1.4e-15 on the reference rows (ratios 1..1e4; anisotropic_gaussian_test.cc).
// The limit keeps it within half the pair contract (1e-12 of each quantity's
// scale): 200 x 2.6e-15 = 5.2e-13, the shift's own limit kShiftConditionLimit.
// Measuring the whitened moments by their own sizes instead of their edge
// sums' underestimated the condition of far and thin cells, whose edge terms
// cancel: the error per unit of condition then reached 3.7e-14, and the
// former limit of 2000 left 1.4e-11 on the reference rows and 1.55e-11 on
// benchmark-like pairs (AnisotropicGame.EveryPairRouteMeetsThePairContract).
constexpr double kUnwhitenedConditionLimit = kShiftConditionLimit;

}  // namespace

GaussianCovariance GaussianCovariance::FromMatrix(const Eigen::Matrix2d& matrix) {
  if (!matrix.allFinite()) throw std::invalid_argument("has an entry that is not finite");
  if (matrix(0, 1) != matrix(1, 0)) {
    throw std::invalid_argument("is not symmetric (off-diagonal entries " + Format(matrix(0, 1)) +
                                " and " + Format(matrix(1, 0)) + " differ)");
  }
  const double a = matrix(0, 0);
  const double b = matrix(0, 1);
  const double c = matrix(1, 1);
  const double det = AccurateDeterminant(a, b, c);
  if (!(a > 0.0) || !(c > 0.0) || !(det > 0.0)) {
    throw std::invalid_argument("is not positive definite (diagonal " + Format(a) + ", " +
                                Format(c) + ", determinant " + Format(det) +
                                "; a covariance needs a > 0 and a c - b^2 > 0)");
  }
  GaussianCovariance cov;
  cov.sigma = matrix;
  const double mean = 0.5 * (a + c);
  const double radius = std::hypot(0.5 * (a - c), b);
  cov.lambda_max = mean + radius;
  cov.lambda_min = det / cov.lambda_max;  // no cancellation, unlike mean - radius
  const double condition = cov.lambda_max / cov.lambda_min;
  if (!(condition <= kMaxCovarianceCondition)) {
    throw std::invalid_argument("is ill-conditioned (eigenvalues " + Format(cov.lambda_min) +
                                " and " + Format(cov.lambda_max) + ", condition number " +
                                Format(condition) +
                                " > 1e8, numerically too close to singular for the "
                                "whitened closed forms)");
  }
  const double l00 = std::sqrt(a);
  const double l10 = b / l00;
  const double l11 = std::sqrt(det / a);  // c - l10^2 without cancellation
  cov.chol << l00, 0.0, l10, l11;
  cov.chol_inv << 1.0 / l00, 0.0, -l10 / (l00 * l11), 1.0 / l11;
  cov.precision << c / det, -b / det, -b / det, a / det;
  cov.det_chol = l00 * l11;
  return cov;
}

namespace internal {

Vec2 Whiten(const Vec2& w, const GaussianCovariance& cov) {
  // Forward substitution L z = w (divisions, not the product with L^{-1}):
  // for a diagonal Sigma = sigma^2 I this is (q - s) / sigma to the bit, the
  // isotropic standardisation, since sqrt(fl(sigma^2)) = sigma.
  const double zx = w.x() / cov.chol(0, 0);
  return Vec2(zx, (w.y() - cov.chol(1, 0) * zx) / cov.chol(1, 1));
}

Points WhitenPolygon(const Points& polygon, const Vec2& s, const GaussianCovariance& cov) {
  Points z(polygon.size());
  for (std::size_t k = 0; k < polygon.size(); ++k) z[k] = Whiten(polygon[k] - s, cov);
  return z;
}

PolygonMoments MapMoments(const PolygonMoments& k, const Eigen::Matrix2d& A) {
  PolygonMoments out;
  out.m0 = k.m0;
  out.m1 = A * k.m1;
  out.m2 = A * k.m2 * A.transpose();
  out.m2(1, 0) = out.m2(0, 1);  // exactly symmetric, as the isotropic moments are
  // M_abc = sum_{d,e,f} A_ad A_be A_cf K_def; output index by the number of y's.
  constexpr std::array<std::array<int, 3>, 4> kAxes = {
      {{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {1, 1, 1}}};
  for (int out_index = 0; out_index < 4; ++out_index) {
    const auto& [a, b, c] = kAxes[out_index];
    double sum = 0.0;
    for (int d = 0; d < 2; ++d) {
      if (A(a, d) == 0.0) continue;
      for (int e = 0; e < 2; ++e) {
        if (A(b, e) == 0.0) continue;
        for (int f = 0; f < 2; ++f) {
          sum += A(a, d) * A(b, e) * A(c, f) * k.m3[ThirdIndex(d, e, f)];
        }
      }
    }
    out.m3[out_index] = sum;
  }
  return out;
}

PolygonMoments UnwhitenMoments(const PolygonMoments& k, const GaussianCovariance& cov) {
  return MapMoments(k, cov.chol);
}

SegmentIntegrals UnwhitenSegment(const SegmentIntegrals& standard,
                                 const Vec2& a,
                                 const Vec2& b,
                                 const GaussianCovariance& cov) {
  SegmentIntegrals out;
  const Vec2 d = b - a;
  const double length = d.norm();
  if (length == 0.0) return out;
  const double length_z = (cov.chol_inv * d).norm();
  // dl = (length / length_z) dl_z and phi = psi2 / det L.
  const double scale = length / (length_z * cov.det_chol);
  const Eigen::Matrix2d& L = cov.chol;
  out.l0 = scale * standard.l0;
  out.l1 = scale * (L * standard.l1);
  out.l2 = scale * (L * standard.l2 * L.transpose());
  out.l2(1, 0) = out.l2(0, 1);
  return out;
}

PolygonMoments AnisotropicGaussianPolygonMoments(const Points& polygon,
                                                 const Vec2& s,
                                                 const GaussianCovariance& cov,
                                                 EdgeTermSource& source) {
  const Points z = WhitenPolygon(polygon, s, cov);
  // s = 0 and sigma = 1: the isotropic code's (z - 0) / 1 is z to the bit,
  // so a caching source sees the same end points for a shared edge.
  const PolygonMoments standard = GaussianPolygonMoments(z, Vec2::Zero(), 1.0, source);
  return UnwhitenMoments(standard, cov);
}

double AnisotropicPredictedShiftCondition(const Points& whitened,
                                          const Vec2& s,
                                          const GaussianCovariance& cov,
                                          const Vec2& p) {
  if (whitened.empty()) return 1.0;
  // The whitened Gaussian is centred at the origin.
  const Vec2 z0 = NearestBoundaryPoint(whitened, Vec2::Zero());
  const Vec2 r = p - s;
  const Vec2 q0 = cov.chol * z0;                // q0 - s
  const double near2 = (r - q0).squaredNorm();  // |p - q0|^2
  const double terms = r.norm() + q0.norm();
  return near2 > 0.0 ? terms * terms / near2 : std::numeric_limits<double>::infinity();
}

SitePairIntegrals AnisotropicSitePairIntegrals(const Points& polygon,
                                               const Vec2& s,
                                               const GaussianCovariance& cov,
                                               const Vec2& p,
                                               EdgeTermSource& source) {
  const Vec2 r = p - s;
  // Whitened once: the prediction and the central route share the vertices.
  const Points z = WhitenPolygon(polygon, s, cov);
  // The pair integrals about p come first for a pair predicted above
  // kShiftConditionLimit, and for one that meets the vertex-rounding test of
  // PreferMomentsAboutPoint (with kappa = 1, under the limit, it is that test
  // alone): it does not depend on the central moments, so such a pair would
  // take the moments about p whatever kappa is, and its central route is not
  // computed. Without moments about p (s on or inside the polygon) the pair
  // takes the central route, as it would after it too.
  // The vertex-rounding test in Euclidean distances over sqrt(lambda_min),
  // not in whitened ones: besides the rounding of z_k, a far cell's whitened
  // central moments keep only ~1e-13 of their size, and mapping back by L
  // amplifies that by up to sqrt(lambda_max / lambda_min) (whitened
  // distances sent a reference row at ratio 100, mass 5e-27, to this route
  // with 5.6e-12 error in m_hat, against 1.2e-14 by the moments about p).
  const double scale = std::sqrt(cov.lambda_min);
  const bool predicted = AnisotropicPredictedShiftCondition(z, s, cov, p) > kShiftConditionLimit;
  const bool rounding = !predicted && PreferMomentsAboutPoint(1.0, polygon, s, scale);
  if (predicted || rounding) {
    if (const std::optional<SitePairIntegrals> about =
            AnisotropicSitePairAboutPoint(polygon, s, cov, p)) {
      return *about;
    }
  }
  // s = 0 and sigma = 1, as in AnisotropicGaussianPolygonMoments.
  EdgeSumSizes sizes;
  const PolygonMoments standard = GaussianPolygonMoments(z, Vec2::Zero(), 1.0, source, sizes);
  const PolygonMoments central = UnwhitenMoments(standard, cov);
  double kappa = 1.0;
  SitePairIntegrals pair = SitePairFromCentral(central, r, kappa);
  // A pair whose central route the unwhitening makes ill-conditioned takes
  // the moments about p too (kUnwhitenedConditionLimit).
  if (CentralRouteCondition(standard, sizes, r, std::sqrt(cov.lambda_max), pair) >
      kUnwhitenedConditionLimit) {
    kappa = std::numeric_limits<double>::infinity();
  }
  // The other test of PreferMomentsAboutPoint(kappa, polygon, s, scale): the
  // shift's condition (a pair sent by the prediction or the rounding test has
  // tried the moments about p already).
  if (!predicted && !rounding && kappa > kShiftConditionLimit) {
    if (const std::optional<SitePairIntegrals> about =
            AnisotropicSitePairAboutPoint(polygon, s, cov, p)) {
      pair = *about;
    }
  }
  return pair;
}

}  // namespace internal

SitePairIntegrals AnisotropicGaussianSitePairIntegrals(const Points& polygon,
                                                       const Vec2& s,
                                                       const GaussianCovariance& cov,
                                                       const Vec2& p) {
  internal::EdgeTermSource plain;
  return internal::AnisotropicSitePairIntegrals(polygon, s, cov, p, plain);
}

PolygonMoments AnisotropicGaussianPolygonMoments(const Points& polygon,
                                                 const Vec2& s,
                                                 const GaussianCovariance& cov) {
  internal::EdgeTermSource plain;
  const PolygonMoments central =
      internal::AnisotropicGaussianPolygonMoments(polygon, s, cov, plain);
  if (!(central.m0 < kAnisotropicFarTailMass) || polygon.size() < 3) return central;
  // A far tail: the whitened central moments keep ~1e-13 of their own size,
  // but mapping back by L amplifies that by up to cond(L) = sqrt(lambda_max /
  // lambda_min) in the smaller components (measured 4.5e-11 at ratio 1e4
  // against the polar-coordinate reference). Instead: the moments N about a
  // point p of the cell, in the nearest-point frame (accurate however far s
  // is, ~1e-14), mapped back, then shifted to s. The shift's dominant terms
  // (p - s)^k N0 are formed in the original frame and the mapped N enter
  // only as the smaller corrections, so the amplification no longer reaches
  // the result.
  // p: the vertex nearest to s in the Mahalanobis metric, near where the
  // tail's mass sits, so that the corrections are small.
  Vec2 p = polygon.front();
  double nearest = std::numeric_limits<double>::infinity();
  for (const Vec2& v : polygon) {
    const double d = internal::Whiten(v - s, cov).squaredNorm();
    if (d < nearest) nearest = d, p = v;
  }
  const std::optional<PolygonMoments> about =
      internal::AnisotropicMomentsAboutPoint(polygon, s, cov, p);
  if (!about) return central;  // s on or inside the polygon: central is well conditioned
  double kappa = 1.0;
  return internal::ShiftMoments(*about, s - p, kappa);
}

double AnisotropicGaussianMassUpperBound(const Points& polygon,
                                         const Vec2& s,
                                         const GaussianCovariance& cov) {
  // The whitened vertices in a buffer kept per thread: the pair listing asks
  // this for every candidate pair, and a new vector each time cost more than
  // the whitening.
  thread_local Points z;
  z.resize(polygon.size());
  for (std::size_t k = 0; k < polygon.size(); ++k) z[k] = internal::Whiten(polygon[k] - s, cov);
  return GaussianMassUpperBound(z, Vec2::Zero(), 1.0);
}

SegmentIntegrals AnisotropicGaussianSegmentIntegrals(const Vec2& a,
                                                     const Vec2& b,
                                                     const Vec2& s,
                                                     const GaussianCovariance& cov) {
  const SegmentIntegrals standard = GaussianSegmentIntegrals(
      internal::Whiten(a - s, cov), internal::Whiten(b - s, cov), Vec2::Zero(), 1.0);
  return internal::UnwhitenSegment(standard, a, b, cov);
}

}  // namespace covgame
