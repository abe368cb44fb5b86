// Anisotropic Gaussian moments by whitening (covgame/integrals/anisotropic_gaussian.h)
// against a 30-digit reference table, and the covariance checks.
#include "covgame/integrals/anisotropic_gaussian.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "covgame/integrals/gaussian_moments.h"

namespace covgame {
namespace {

// kMomentTolerance: the accuracy the closed forms promise (anisotropic_gaussian.h),
//   error of each order relative to the largest entry of that order in the
//   reference; the reference has 25 significant digits, so all of the
//   difference is the library's.
constexpr double kMomentTolerance = 1e-12;
// kIsotropicAgreement: sigma^2 I through the whitening path against the
//   isotropic closed forms; the two differ only in z = (1/sigma)(q - s)
//   against (q - s)/sigma and in mapping back by multiplication, a few ulps.
constexpr double kIsotropicAgreement = 1e-14;

struct ReferenceRow {
  Points polygon;
  Vec2 s;
  Eigen::Matrix2d sigma;
  // M0, M1 (x, y), M2 (xx, xy, yy), M3 (xxx, xxy, xyy, yyy): each field read
  // as a double and, for shifts that need the reference's extra digits, as a
  // long double.
  std::array<double, 10> moments;
  std::array<long double, 10> precise;
  std::string line;  // the row as written, for failure messages
};

// The leading fields of a reference row: n, the n vertices, s and the
// covariance (a, b, c for [[a, b], [b, c]]).
void ReadCellAndGaussian(std::istream& fields, Points& polygon, Vec2& s, Eigen::Matrix2d& sigma) {
  int n = 0;
  fields >> n;
  for (int k = 0; k < n; ++k) {
    double x = 0, y = 0;
    fields >> x >> y;
    polygon.emplace_back(x, y);
  }
  double a = 0, b = 0, c = 0;
  fields >> s.x() >> s.y() >> a >> b >> c;
  sigma << a, b, b, c;
}

std::vector<ReferenceRow> ReadReference() {
  std::ifstream in(std::string(COVGAME_SOURCE_DIR) +
                   "/tests/data/anisotropic_moments_reference.csv");
  std::vector<ReferenceRow> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    ReferenceRow row;
    ReadCellAndGaussian(fields, row.polygon, row.s, row.sigma);
    for (std::size_t k = 0; k < row.moments.size(); ++k) {
      std::string field;
      fields >> field;
      row.moments[k] = std::strtod(field.c_str(), nullptr);
      row.precise[k] = std::strtold(field.c_str(), nullptr);
    }
    row.line = line;
    if (fields) rows.push_back(row);
  }
  return rows;
}

std::array<double, 10> Flat(const PolygonMoments& m) {
  return {m.m0,
          m.m1.x(),
          m.m1.y(),
          m.m2(0, 0),
          m.m2(0, 1),
          m.m2(1, 1),
          m.m3[0],
          m.m3[1],
          m.m3[2],
          m.m3[3]};
}

// Largest error of each order (0..3) relative to that order's largest
// reference entry; the third moments, which can vanish by symmetry, relative
// to the larger of that and (tr M2)^{3/2} / sqrt(M0), the Hoelder lower bound
// on \int |q - s|^3 phi that bounds every entry (the scale of
// gaussian_moments_test.cc).
std::array<double, 4> OrderErrors(const std::array<double, 10>& actual,
                                  const std::array<double, 10>& expected) {
  constexpr std::array<std::pair<int, int>, 4> kRanges = {{{0, 1}, {1, 3}, {3, 6}, {6, 10}}};
  std::array<double, 4> out{};
  for (int order = 0; order < 4; ++order) {
    double scale = 0.0, err = 0.0;
    for (int k = kRanges[order].first; k < kRanges[order].second; ++k) {
      scale = std::max(scale, std::abs(expected[k]));
      err = std::max(err, std::abs(actual[k] - expected[k]));
    }
    if (order == 3 && expected[0] > 0.0) {
      scale = std::max(scale, std::pow(expected[3] + expected[5], 1.5) / std::sqrt(expected[0]));
    }
    out[order] = scale > 0.0 ? err / scale : err;
  }
  return out;
}

// Rows whose reference mass is at least kFarMass are the cells a Gaussian
// actually weighs (centre inside, near, or a few deviations away); the rows
// below it are far tails (masses 1e-11 down to 1e-110).
constexpr double kFarMass = 1e-6;
// A reference below the double range is written as 0; the library's moments
// must then be at most this (0 or subnormal).
constexpr double kUnderflowed = 1e-300;

// Checks the rows with mass >= kFarMass (near = true) or below it.
void CheckReferenceRows(bool near) {
  const std::vector<ReferenceRow> rows = ReadReference();
  ASSERT_GE(rows.size(), 90u) << "tests/data/anisotropic_moments_reference.csv missing or short";
  double largest_ratio = 0.0;
  int checked = 0;
  int underflowed = 0;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const ReferenceRow& row = rows[r];
    const GaussianCovariance cov = GaussianCovariance::FromMatrix(row.sigma);
    // The rigorous mass bound never falls below the mass.
    EXPECT_GE(AnisotropicGaussianMassUpperBound(row.polygon, row.s, cov), row.moments[0]) << r;
    if ((row.moments[0] >= kFarMass) != near) continue;
    ++checked;
    largest_ratio = std::max(largest_ratio, cov.lambda_max / cov.lambda_min);
    const std::array<double, 10> actual =
        Flat(AnisotropicGaussianPolygonMoments(row.polygon, row.s, cov));
    if (row.moments[0] == 0.0) {
      // Below the double range (the reference writes 0): the moments must
      // underflow, not come out as digits of rounding noise or garbage.
      for (int k = 0; k < 10; ++k) EXPECT_LE(std::abs(actual[k]), kUnderflowed) << r << " " << k;
      ++underflowed;
      continue;
    }
    const std::array<double, 4> err = OrderErrors(actual, row.moments);
    for (int order = 0; order < 4; ++order) {
      EXPECT_LE(err[order], kMomentTolerance) << "row " << r << " order " << order;
    }
  }
  // The far rows reach past the double range (masses 1e-25 .. 1e-110 with
  // digits, then 0), the near rows never.
  EXPECT_EQ(underflowed > 0, !near);
  EXPECT_GE(checked, 20);
  // The rows span eigenvalue ratios up to 1e4 (the accuracy promise).
  EXPECT_GE(largest_ratio, 0.99e4);
}

TEST(AnisotropicGaussianTest, MomentsMatchHighPrecisionReference) { CheckReferenceRows(true); }

// Far tails (mass below kFarMass, the centre outside the cell): the
// reference rows come from the polar-coordinate route of
// anisotropic_moments_reference.py (--far), which agrees with the strip
// quadrature to 1e-25 wherever that converges; the strip quadrature alone was
// off by up to 4e-5 here.
TEST(AnisotropicGaussianTest, FarTailMomentsMatchHighPrecisionReference) {
  CheckReferenceRows(false);
}

// The largest error of the four pair integrals, each relative to its scale
// (those of SitePairIntegralsMatchShiftedReference): m and m_hat themselves,
// sqrt(m m_hat) for \int (q - p) phi, |r| m_hat + m_hat^{3/2} / sqrt(m) for
// \int (q - s) |q - p|^2 phi.
double PairError(const SitePairIntegrals& got, const std::array<double, 6>& ref, const Vec2& r) {
  const double m = ref[0], hat = ref[3];
  const double first_scale = std::sqrt(m * hat);
  const double third_scale = r.norm() * hat + hat * std::sqrt(hat / m);
  return std::max({std::abs(got.m - m) / m,
                   (got.first_p - Vec2(ref[1], ref[2])).norm() / first_scale,
                   std::abs(got.m_hat - hat) / hat,
                   (got.first_s_hat - Vec2(ref[4], ref[5])).norm() / third_scale});
}

// The pair integrals for a site p (AnisotropicGaussianSitePairIntegrals, the
// game's route) against the 25-digit reference moments shifted from s to p in
// long double. The shift multiplies the reference's own error (25 digits)
// and the long double rounding (1.1e-19 relative per operation, a few
// operations) by its condition number kappa, so a row whose reference kappa
// exceeds kReferenceKappa (1e-14 / 1e-18) is not a reference and is skipped.
// kDirectPairTolerance: the contract of the moments about p
//   (internal::AnisotropicSitePairAboutPoint), checked on every row with s
//   outside the cell; measured worst 2.2e-13 here (4.7e-14 on the rows of
//   SitePairIntegralsMatchDirectReference). Mapping the whitened moments
//   about p back by L instead (as before the pointwise form) measured 7.3e-12
//   (\int (q - s) |q - p|^2 phi, eigenvalue ratio 1e4, mass 2e-8) and fails it.
// kPairTolerance: the game's route; measured worst 5.0e-13 (1.3e-12 on the
//   scalar path, COVGAME_SCALAR_MATH=1): the third-order quantity of a cell
//   containing s at ratio 100, where the central route is the only one (the
//   whitened closed forms' third moments mapped back by L), so 2e-12. The
//   other rows are within 1e-12, the pair contract, since the route choice
//   counts the edge sums' sizes (SitePairIntegralsMatchDirectReference).
//   Sending every pair to the central route fails it (9e-10 on a far row at
//   ratio 100): the test sees the route choice.
constexpr double kDirectPairTolerance = 1e-12;
constexpr double kPairTolerance = 2e-12;
constexpr long double kReferenceKappa = 1e4L;

TEST(AnisotropicGaussianTest, SitePairIntegralsMatchShiftedReference) {
  int checked = 0, ill_conditioned = 0, far = 0, outside = 0;
  long double largest_kappa = 0.0L;
  for (const ReferenceRow& row : ReadReference()) {
    const std::array<long double, 10>& m = row.precise;
    if (m[0] == 0.0L) continue;  // below the double range
    const Points& polygon = row.polygon;
    Vec2 centroid = Vec2::Zero();
    for (const Vec2& v : polygon) centroid += v / static_cast<double>(polygon.size());
    const Vec2 s = row.s;
    const double sx = s.x(), sy = s.y();
    const Vec2 p = centroid;  // a site inside the convex cell
    const GaussianCovariance cov = GaussianCovariance::FromMatrix(row.sigma);
    const std::string& line = row.line;
    // The shift to p, r = p - s, in long double (SitePairFromCentral's forms).
    const long double rx = static_cast<long double>(p.x()) - sx;
    const long double ry = static_cast<long double>(p.y()) - sy;
    const long double r2 = rx * rx + ry * ry;
    const long double ref_m = m[0];
    const long double ref_fx = m[1] - rx * m[0], ref_fy = m[2] - ry * m[0];
    const long double ref_hat = m[3] + m[5] - 2.0L * (rx * m[1] + ry * m[2]) + r2 * m[0];
    const long double ref_sx =
        m[6] + m[8] - 2.0L * (m[3] * rx + m[4] * ry) + r2 * m[1];  // \int w_x |q - p|^2 phi
    const long double ref_sy = m[7] + m[9] - 2.0L * (m[4] * rx + m[5] * ry) + r2 * m[2];
    const long double kappa =
        (m[3] + m[5] + 2.0L * std::fabs(rx * m[1] + ry * m[2]) + r2 * m[0]) / ref_hat;
    if (!(kappa <= kReferenceKappa)) {
      ++ill_conditioned;
      continue;
    }
    largest_kappa = std::max(largest_kappa, kappa);
    if (ref_m < kFarMass) ++far;
    ++checked;
    const SitePairIntegrals got = AnisotropicGaussianSitePairIntegrals(polygon, s, cov, p);
    // Each quantity relative to its own scale: m and m_hat themselves;
    // \int (q - p) phi relative to sqrt(m m_hat) (Cauchy-Schwarz bound of its
    // entries, finite where symmetry makes an entry vanish);
    // \int (q - s) |q - p|^2 phi = \int u |u|^2 phi + r m_hat (u = q - p)
    // relative to |r| m_hat + m_hat^{3/2} / sqrt(m) (the second term the
    // Hoelder lower bound on \int |u|^3 phi, as for the third moments above).
    const double sm = static_cast<double>(ref_m), shat = static_cast<double>(ref_hat);
    const double first_scale = std::sqrt(sm * shat);
    const double third_scale = (p - s).norm() * shat + shat * std::sqrt(shat / sm);
    if (const std::optional<SitePairIntegrals> about =
            internal::AnisotropicSitePairAboutPoint(polygon, s, cov, p)) {
      const std::array<double, 6> ref = {sm,
                                         static_cast<double>(ref_fx),
                                         static_cast<double>(ref_fy),
                                         shat,
                                         static_cast<double>(ref_sx),
                                         static_cast<double>(ref_sy)};
      EXPECT_LE(PairError(*about, ref, p - s), kDirectPairTolerance) << line;
      ++outside;
    }
    EXPECT_LE(std::abs(got.m - sm), kPairTolerance * sm) << line;
    EXPECT_LE(std::abs(got.m_hat - shat), kPairTolerance * shat) << line;
    EXPECT_LE((got.first_p - Vec2(static_cast<double>(ref_fx), static_cast<double>(ref_fy))).norm(),
              kPairTolerance * first_scale)
        << line;
    EXPECT_LE(
        (got.first_s_hat - Vec2(static_cast<double>(ref_sx), static_cast<double>(ref_sy))).norm(),
        kPairTolerance * third_scale)
        << line;
  }
  // Near and far rows, and shifts past kShiftConditionLimit (the direct
  // route) among them.
  EXPECT_GE(checked, 60);
  EXPECT_GE(far, 10);
  EXPECT_GE(outside, 40);
  EXPECT_GT(largest_kappa, 2.0L * kShiftConditionLimit);
  EXPECT_LE(ill_conditioned, 30);
}

// One row of tests/data/anisotropic_pair_reference.csv: a cell outside the
// centre, a site p in it and the four pair integrals about p, from the
// polar-coordinate moments of anisotropic_moments_reference.py shifted to p in
// 40-digit arithmetic (anisotropic_pair_reference.py), so that rows whose
// shift from s is ill-conditioned (kappa up to ~1e5, the direct route's
// pairs) have references too.
struct PairReferenceRow {
  Points polygon;
  Vec2 s, p;
  Eigen::Matrix2d sigma;
  std::array<double, 6> pair;  // m, first_p (x, y), m_hat, first_s_hat (x, y)
  std::string line;
};

std::vector<PairReferenceRow> ReadPairReference() {
  std::ifstream in(std::string(COVGAME_SOURCE_DIR) + "/tests/data/anisotropic_pair_reference.csv");
  std::vector<PairReferenceRow> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    PairReferenceRow row;
    ReadCellAndGaussian(fields, row.polygon, row.s, row.sigma);
    fields >> row.p.x() >> row.p.y();
    for (double& v : row.pair) fields >> v;
    row.line = line;
    if (fields) rows.push_back(row);
  }
  return rows;
}

// Cells far along the major and the minor axis of Gaussians with eigenvalue
// ratios 1e2, 1e3 and 1e4 in four orientations, at Mahalanobis distances 3
// and 10, and cells placed diagonally (along L (1, +-1) in the eigenframe, at
// distance 3 or 6), with the site at the centroid or 5% of the way from the
// cell's Mahalanobis-nearest point to it (where the shift from s is worst
// conditioned): pairs whose whitened cells are strongly elongated.
// The moments about p within kDirectPairTolerance: measured worst 4.7e-14
// (mapped back by L instead, 6.7e-13 here; the shifted reference's ratio-1e4
// row is the one that fails that). The game's route within
// kElongatedPairTolerance, the pair contract: measured worst 5.1e-14. When
// the route choice measured the whitened moments by their own sizes instead
// of the sizes of their edge sums, the central route of a ratio-1e3 cell at
// Mahalanobis distance 3 (m = 6e-6, shift kappa 2.2) passed it with an
// unwhitened condition of 377 and erred by 1.4e-11, and this test failed;
// without the unwhitened condition at all, 6.3e-9.
constexpr double kElongatedPairTolerance = 1e-12;

TEST(AnisotropicGaussianTest, SitePairIntegralsMatchDirectReference) {
  const std::vector<PairReferenceRow> rows = ReadPairReference();
  ASSERT_GE(rows.size(), 140u) << "tests/data/anisotropic_pair_reference.csv missing or short";
  int direct = 0;
  double largest_ratio = 0.0;
  for (const PairReferenceRow& row : rows) {
    const GaussianCovariance cov = GaussianCovariance::FromMatrix(row.sigma);
    largest_ratio = std::max(largest_ratio, cov.lambda_max / cov.lambda_min);
    const SitePairIntegrals got =
        AnisotropicGaussianSitePairIntegrals(row.polygon, row.s, cov, row.p);
    EXPECT_LE(PairError(got, row.pair, row.p - row.s), kElongatedPairTolerance) << row.line;
    // The direct route on its own (the game's route for most of these pairs).
    const std::optional<SitePairIntegrals> about =
        internal::AnisotropicSitePairAboutPoint(row.polygon, row.s, cov, row.p);
    ASSERT_TRUE(about.has_value()) << row.line;
    EXPECT_LE(PairError(*about, row.pair, row.p - row.s), kDirectPairTolerance) << row.line;
    const Points z = internal::WhitenPolygon(row.polygon, row.s, cov);
    if (internal::AnisotropicPredictedShiftCondition(z, row.s, cov, row.p) > kShiftConditionLimit)
      ++direct;
  }
  EXPECT_GE(largest_ratio, 0.99e4);
  EXPECT_GE(direct, 30);  // the game sends these pairs to the direct route
}

// For Sigma = sigma^2 I the direct route of the anisotropic pair integrals
// sees the same whitened cell, frame and chords as the isotropic one
// (Whiten divides by sigma exactly as the isotropic standardisation does) and
// differs only in forming |q - p|^2 from the completed square instead of
// from the rotated moments: kIsotropicAgreement (a few ulps of each
// quantity's scale).
TEST(AnisotropicGaussianTest, IsotropicCovarianceSitePairMatchesIsotropicRoute) {
  const Points polygon = {{10, 5}, {60, 12}, {70, 55}, {30, 70}, {5, 40}};
  int checked = 0;
  for (const double sigma : {3.0, 20.0, 150.0}) {
    const GaussianCovariance cov =
        GaussianCovariance::FromMatrix(sigma * sigma * Eigen::Matrix2d::Identity());
    for (const Vec2& s : {Vec2(75, 20), Vec2(-40, 90), Vec2(35, -60), Vec2(200, 200)}) {
      for (const Vec2& p : {Vec2(35, 35), Vec2(58, 20), Vec2(12, 38)}) {
        const std::optional<PolygonMoments> iso =
            internal::IsotropicMomentsAboutPoint(polygon, s, sigma, p);
        const std::optional<SitePairIntegrals> aniso =
            internal::AnisotropicSitePairAboutPoint(polygon, s, cov, p);
        ASSERT_TRUE(iso.has_value() && aniso.has_value());
        const SitePairIntegrals want = internal::SitePairFromAbout(*iso, p - s);
        if (want.m == 0.0) continue;  // underflowed
        const std::array<double, 6> ref = {want.m,
                                           want.first_p.x(),
                                           want.first_p.y(),
                                           want.m_hat,
                                           want.first_s_hat.x(),
                                           want.first_s_hat.y()};
        EXPECT_LE(PairError(*aniso, ref, p - s), kIsotropicAgreement)
            << sigma << " " << s.transpose();
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 30);
}

TEST(AnisotropicGaussianTest, IsotropicCovarianceMatchesIsotropicClosedForms) {
  const Points polygon = {{10, 5}, {60, 12}, {70, 55}, {30, 70}, {5, 40}};
  for (const double sigma : {3.0, 20.0, 150.0}) {
    for (const Vec2& s : {Vec2(35, 35), Vec2(75, 20), Vec2(-40, 90)}) {
      Eigen::Matrix2d matrix = sigma * sigma * Eigen::Matrix2d::Identity();
      const GaussianCovariance cov = GaussianCovariance::FromMatrix(matrix);
      const std::array<double, 10> iso = Flat(GaussianPolygonMoments(polygon, s, sigma));
      const std::array<double, 4> err =
          OrderErrors(Flat(AnisotropicGaussianPolygonMoments(polygon, s, cov)), iso);
      for (int order = 0; order < 4; ++order) {
        EXPECT_LE(err[order], kIsotropicAgreement) << sigma << " order " << order;
      }
      const SegmentIntegrals a = GaussianSegmentIntegrals(polygon[0], polygon[2], s, sigma);
      const SegmentIntegrals b =
          AnisotropicGaussianSegmentIntegrals(polygon[0], polygon[2], s, cov);
      EXPECT_NEAR(b.l0, a.l0, kIsotropicAgreement * a.l0);
      EXPECT_LE((b.l1 - a.l1).norm(), kIsotropicAgreement * a.l1.norm());
      EXPECT_LE((b.l2 - a.l2).norm(), kIsotropicAgreement * a.l2.norm());
    }
  }
}

// Line integrals against composite Gauss-Legendre on the segment (the
// integrand is smooth, so 200 panels of 8 points converge to rounding).
TEST(AnisotropicGaussianTest, SegmentIntegralsMatchQuadrature) {
  // kSegmentQuadrature: 1600 nodes over a segment a few sigma long resolve
  //   the integrand to ~1e-15; the sums add 1e-15 relative rounding.
  constexpr double kSegmentQuadrature = 1e-12;
  Eigen::Matrix2d matrix;
  matrix << 400.0, -150.0, -150.0, 90.0;
  const GaussianCovariance cov = GaussianCovariance::FromMatrix(matrix);
  const Vec2 s(20, 30), a(-10, 5), b(45, 60);
  const SegmentIntegrals got = AnisotropicGaussianSegmentIntegrals(a, b, s, cov);
  // Gauss-Legendre 8-point nodes and weights on [-1, 1].
  const std::array<double, 4> x = {
      0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
  const std::array<double, 4> w = {
      0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  const int panels = 200;
  const double length = (b - a).norm();
  double l0 = 0.0;
  Vec2 l1 = Vec2::Zero();
  Eigen::Matrix2d l2 = Eigen::Matrix2d::Zero();
  for (int p = 0; p < panels; ++p) {
    const double mid = (p + 0.5) / panels, half = 0.5 / panels;
    for (int k = 0; k < 8; ++k) {
      const double t = mid + half * (k < 4 ? -x[k] : x[k - 4]);
      const double weight = half * w[k % 4] * length;
      const Vec2 q = a + t * (b - a);
      const Vec2 d = q - s;
      const double phi = std::exp(-0.5 * d.dot(cov.precision * d)) / (2 * M_PI * cov.det_chol);
      l0 += weight * phi;
      l1 += weight * phi * d;
      l2 += weight * phi * d * d.transpose();
    }
  }
  EXPECT_NEAR(got.l0, l0, kSegmentQuadrature * l0);
  EXPECT_LE((got.l1 - l1).norm(), kSegmentQuadrature * l1.norm());
  EXPECT_LE((got.l2 - l2).norm(), kSegmentQuadrature * l2.norm());
}

TEST(AnisotropicGaussianTest, FactorsAreConsistent) {
  Eigen::Matrix2d matrix;
  matrix << 900.0, 299.85, 299.85, 100.0;  // condition ~ 1e4 (nearly singular)
  const GaussianCovariance cov = GaussianCovariance::FromMatrix(matrix);
  // kFactorRounding: products of two or three factors, each a few ulps off,
  //   relative to the matrix scale times the condition number (whose square
  //   root each factor's small entry carries).
  const double tol = 1e-15 * (cov.lambda_max / cov.lambda_min);
  EXPECT_LE((cov.chol * cov.chol.transpose() - matrix).norm(), tol * matrix.norm());
  EXPECT_LE((cov.chol * cov.chol_inv - Eigen::Matrix2d::Identity()).norm(), tol);
  EXPECT_LE((cov.precision * matrix - Eigen::Matrix2d::Identity()).norm(), tol);
  EXPECT_NEAR(cov.lambda_min * cov.lambda_max, matrix.determinant(), tol * matrix.squaredNorm());
}

TEST(AnisotropicGaussianTest, RejectsMatricesThatAreNotCovariances) {
  auto message = [](double a, double b, double c, double d) {
    Eigen::Matrix2d m;
    m << a, b, c, d;
    try {
      GaussianCovariance::FromMatrix(m);
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message(1, 2, 2, 1).find("not positive definite"), std::string::npos);
  EXPECT_NE(message(1, 1, 1, 1).find("not positive definite"), std::string::npos);  // singular
  EXPECT_NE(message(-1, 0, 0, -1).find("not positive definite"), std::string::npos);
  EXPECT_NE(message(1, 0.5, 0.4, 1).find("not symmetric"), std::string::npos);
  EXPECT_NE(message(1, 0, 0, 1e-9).find("ill-conditioned"), std::string::npos);
  EXPECT_NE(message(1, 0, 0, NAN).find("not finite"), std::string::npos);
  EXPECT_EQ(message(1, 0, 0, 1e-7), "accepted");  // condition 1e7 <= 1e8
}

}  // namespace
}  // namespace covgame
