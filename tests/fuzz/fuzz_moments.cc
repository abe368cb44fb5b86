// Fuzzes the Gaussian polygon moments (GaussianPolygonMoments) over random
// convex polygons, centres inside, on the boundary and far outside, and sigma
// over twelve decades relative to the polygon.
//
// Invariants: every moment is finite; 0 <= m0 <= 1 and m0 is below the
// half-plane bound; the second moment is symmetric positive semidefinite and
// satisfies Cauchy-Schwarz with m0 and m1; the result does not depend on the
// vertex orientation; and moments add up when the polygon is cut in two
// along a diagonal (or a triangle along a median).
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "covgame/integrals/gaussian_moments.h"
#include "fuzz_support.h"
#include "geometry_inputs.h"

namespace covgame {
namespace {

// Absolute accuracy of a moment of order k, in units of sigma^k: the
// moments are sums of O(n) closed-form edge terms, each of magnitude <= 1
// (times sigma^k) and exact to a few ulps (gaussian_moments.h quotes 1e-14
// relative for well-conditioned cells), so sums and differences of them
// agree to ~1e-15; 1e-12 leaves a wide margin and still catches a wrong
// term, which is of the order of the moment itself.
constexpr double kMomentAbs = 1e-12;
// The pieces of a cut and the reversed polygon are the same regions only up
// to the rounding of the vertices: eps |z| for z = (v - s) / sigma, and eps
// |v| / sigma for the median's midpoint, rounded in absolute coordinates
// (measured: 2.8e-6 for a sliver at |v| = 1.2e6, sigma = 5e-6). An edge
// moves by up to eps R (R = the largest of these over sigma), and each
// moment, an integral of a function bounded by ~1 near the edge, by about
// that much. Measured: 3.3e-11 for a square of 7e5 sigma cut through its
// centre (eps R = 2.2e-10).
constexpr double kRoundingPerRadius = 4.0 * std::numeric_limits<double>::epsilon();

// Extreme spreads are known to give wrong moments (sigma = 1e-155 of the
// domain gives zero mass): sigma is drawn within these decades of the
// polygon's diameter, until the scenario reader rejects the rest.
constexpr int kSigmaMinDecade = -6;
constexpr int kSigmaMaxDecade = 6;

struct Scaled {
  double m0;
  Vec2 m1;
  Eigen::Matrix2d m2;
  Eigen::Vector4d m3;
};

// The moments in units of sigma^k.
Scaled Scale(const PolygonMoments& m, double sigma) {
  return {m.m0, m.m1 / sigma, m.m2 / (sigma * sigma), m.m3 / (sigma * sigma * sigma)};
}

double Distance(const Scaled& a, const Scaled& b) {
  return std::max({std::abs(a.m0 - b.m0),
                   (a.m1 - b.m1).cwiseAbs().maxCoeff(),
                   (a.m2 - b.m2).cwiseAbs().maxCoeff(),
                   (a.m3 - b.m3).cwiseAbs().maxCoeff()});
}

Scaled Sum(const Scaled& a, const Scaled& b) {
  return {a.m0 + b.m0, a.m1 + b.m1, a.m2 + b.m2, a.m3 + b.m3};
}

void CheckMoments(const Points& polygon, const Vec2& s, double sigma) {
  const PolygonMoments raw = GaussianPolygonMoments(polygon, s, sigma);
  FUZZ_CHECK(
      std::isfinite(raw.m0) && raw.m1.allFinite() && raw.m2.allFinite() && raw.m3.allFinite(),
      "moment not finite");
  const Scaled m = Scale(raw, sigma);
  FUZZ_CHECK(m.m0 >= -kMomentAbs && m.m0 <= 1.0 + kMomentAbs, "m0 = " + fuzz::Num(m.m0));
  double radius = 0.0;
  for (const Vec2& v : polygon) radius = std::max({radius, (v - s).norm(), v.norm()});
  radius /= sigma;
  const double same_region = kMomentAbs + kRoundingPerRadius * radius;
  // The bound's distance and the moments see the same vertices, each to its
  // own rounding.
  FUZZ_CHECK(m.m0 <= GaussianMassUpperBound(polygon, s, sigma) + same_region, "m0 above its bound");
  FUZZ_CHECK(std::abs(m.m2(0, 1) - m.m2(1, 0)) <= kMomentAbs, "m2 not symmetric");
  FUZZ_CHECK(m.m2(0, 0) >= -kMomentAbs && m.m2(1, 1) >= -kMomentAbs, "m2 diagonal negative");
  // Cauchy-Schwarz: (int x phi)^2 <= int phi * int x^2 phi, per axis.
  for (int axis = 0; axis < 2; ++axis) {
    FUZZ_CHECK(m.m1[axis] * m.m1[axis] <= m.m0 * m.m2(axis, axis) + 4 * kMomentAbs,
               "Cauchy-Schwarz broken on axis " + std::to_string(axis));
  }
  FUZZ_CHECK(m.m2(0, 1) * m.m2(0, 1) <= m.m2(0, 0) * m.m2(1, 1) + 4 * kMomentAbs,
             "m2 not positive semidefinite");

  Points reversed(polygon.rbegin(), polygon.rend());
  const Scaled r = Scale(GaussianPolygonMoments(reversed, s, sigma), sigma);
  FUZZ_CHECK(Distance(m, r) <= same_region, "orientation changes the moments");

  // Cut along the diagonal v0 - v_k, or a triangle along its median from v0.
  const int n = static_cast<int>(polygon.size());
  Points a, b;
  if (n == 3) {
    const Vec2 mid = 0.5 * (polygon[1] + polygon[2]);
    a = {polygon[0], polygon[1], mid};
    b = {polygon[0], mid, polygon[2]};
  } else {
    const int k = n / 2;
    a.assign(polygon.begin(), polygon.begin() + k + 1);
    b.assign(polygon.begin() + k, polygon.end());
    b.push_back(polygon[0]);
  }
  if (std::abs(SignedArea(a)) == 0.0 || std::abs(SignedArea(b)) == 0.0) return;
  const Scaled pieces = Sum(Scale(GaussianPolygonMoments(a, s, sigma), sigma),
                            Scale(GaussianPolygonMoments(b, s, sigma), sigma));
  FUZZ_CHECK(Distance(m, pieces) <= same_region,
             "moments do not add over a cut: off by " + fuzz::Num(Distance(m, pieces)) + " (m0 " +
                 fuzz::Num(m.m0) + ", pieces " + fuzz::Num(pieces.m0) + ", sigma " +
                 fuzz::Num(sigma) + ", n " + std::to_string(n) + ")");
}

}  // namespace
}  // namespace covgame

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace covgame;
  FuzzedDataProvider in(data, size);
  const std::optional<ConvexPolygon> polygon = fuzz::ConsumeConvexPolygon(in);
  if (!polygon) return 0;
  const double sigma = fuzz::PowerOfTen(in, kSigmaMinDecade, kSigmaMaxDecade) *
                       polygon->diameter() * in.ConsumeFloatingPointInRange<double>(1.0, 10.0);
  Vec2 s = fuzz::ConsumePointIn(in, *polygon);
  if (in.ConsumeBool()) {
    // Outside: up to 40 sigma (beyond that every moment underflows to 0).
    const double angle = in.ConsumeFloatingPointInRange<double>(0.0, 6.3);
    s += in.ConsumeFloatingPointInRange<double>(0.0, 40.0) * sigma *
         Vec2(std::cos(angle), std::sin(angle));
  }
  std::string& context = fuzz::Context();
  context = "polygon";
  for (const Vec2& v : polygon->vertices())
    context += " " + fuzz::Num(v.x()) + "," + fuzz::Num(v.y());
  context += "; s " + fuzz::Num(s.x()) + "," + fuzz::Num(s.y()) + "; sigma " + fuzz::Num(sigma);
  CheckMoments(polygon->vertices(), s, sigma);
  return 0;
}
