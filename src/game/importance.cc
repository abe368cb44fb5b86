// Importance-density integrals (importance.h).
//
// Uniform part, over a polygon with vertices v_k relative to p (Green's
// theorem on the fan of edge triangles, c_k = v_k x v_{k+1}):
//   \int 1       = 1/2  sum c_k,
//   \int x       = 1/6  sum (x_k + x_{k+1}) c_k,            (y likewise)
//   \int x^2     = 1/12 sum (x_k^2 + x_k x_{k+1} + x_{k+1}^2) c_k,
// (signed by the orientation). Along a segment from a to b (relative to p)
// of length L, with q = a + t (b - a), t in [0, 1]:
//   \int dl = L,  \int q dl = L (a + b) / 2,
//   \int q q^T dl = L ((a a^T + b b^T) / 3 + (a b^T + b a^T) / 6).
// Gaussian parts: the central moments about mu_l (gaussian_moments.h)
// shifted to p with r = p - mu_l, as for the adversaries' pairs (game.cc).
#include "game/importance.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "covgame/integrals/gaussian_moments.h"

namespace covgame::internal {

ImportanceCellIntegrals ImportanceOverCell(const ImportanceDensity& importance,
                                           const Points& cell,
                                           const Vec2& p) {
  ImportanceCellIntegrals out;
  if (importance.uniform > 0.0) {
    const int n = static_cast<int>(cell.size());
    double area2 = 0.0;  // 2 \int 1
    Vec2 first6 = Vec2::Zero();
    double second12 = 0.0;  // 12 \int (x^2 + y^2)
    for (int k = 0; k < n; ++k) {
      const Vec2 a = cell[k] - p;
      const Vec2 b = cell[(k + 1) % n] - p;
      const double c = a.x() * b.y() - a.y() * b.x();
      area2 += c;
      first6 += (a + b) * c;
      second12 += (a.squaredNorm() + a.dot(b) + b.squaredNorm()) * c;
    }
    const double sign = area2 >= 0.0 ? 1.0 : -1.0;
    const double w0 = importance.uniform;
    out.m += w0 * sign * area2 / 2.0;
    out.first_p += w0 * sign * first6 / 6.0;
    out.m_hat += w0 * sign * second12 / 12.0;
  }
  for (std::size_t l = 0; l < importance.centers.size(); ++l) {
    const Vec2& mu = importance.centers[l];
    const PolygonMoments mom = covgame::GaussianPolygonMoments(cell, mu, importance.sigma[l]);
    const Vec2 r = p - mu;
    const double omega = importance.weights[l];
    out.m += omega * mom.m0;
    out.first_p += omega * (mom.m1 - r * mom.m0);
    out.m_hat += omega * (mom.m2.trace() - 2.0 * r.dot(mom.m1) + r.squaredNorm() * mom.m0);
  }
  return out;
}

ImportanceEdgeIntegrals ImportanceAlongEdge(const ImportanceDensity& importance,
                                            const Vec2& a_in,
                                            const Vec2& b_in,
                                            const Vec2& p) {
  ImportanceEdgeIntegrals out;
  if (importance.uniform > 0.0) {
    const Vec2 a = a_in - p;
    const Vec2 b = b_in - p;
    const double length = (b - a).norm();
    const double w = importance.uniform * length;
    out.e0 += w;
    out.e1 += w * 0.5 * (a + b);
    out.e2 += w * ((a * a.transpose() + b * b.transpose()) / 3.0 +
                   (a * b.transpose() + b * a.transpose()) / 6.0);
  }
  for (std::size_t l = 0; l < importance.centers.size(); ++l) {
    const Vec2& mu = importance.centers[l];
    const SegmentIntegrals L =
        covgame::GaussianSegmentIntegrals(a_in, b_in, mu, importance.sigma[l]);
    const Vec2 r = p - mu;  // q - p = (q - mu) - r
    const double omega = importance.weights[l];
    out.e0 += omega * L.l0;
    out.e1 += omega * (L.l1 - r * L.l0);
    out.e2 +=
        omega * (L.l2 - L.l1 * r.transpose() - r * L.l1.transpose() + r * r.transpose() * L.l0);
  }
  return out;
}

void CheckImportance(const ImportanceDensity& importance, double diameter) {
  if (!(importance.uniform >= 0.0) || !std::isfinite(importance.uniform)) {
    throw std::invalid_argument("the uniform importance w0 must be finite and >= 0");
  }
  const std::size_t count = importance.centers.size();
  if (importance.weights.size() != count || importance.sigma.size() != count) {
    throw std::invalid_argument(
        "the importance Gaussians need one weight and one sigma per centre");
  }
  for (std::size_t l = 0; l < count; ++l) {
    const std::string which = "importance Gaussian " + std::to_string(l + 1);
    if (!importance.centers[l].allFinite()) {
      throw std::invalid_argument("the centre of " + which + " is not finite");
    }
    const double w = importance.weights[l];
    if (!(w > 0.0) || !std::isfinite(w)) {
      throw std::invalid_argument("the weight of " + which + " must be finite and > 0");
    }
    const double sigma = importance.sigma[l];
    if (!(sigma >= kMinSigmaToDiameter * diameter && sigma <= kMaxSigmaToDiameter * diameter)) {
      throw std::invalid_argument("the sigma of " + which +
                                  " is outside the accepted range (1e-4 to 1e4 times the domain "
                                  "diameter)");
    }
  }
}

}  // namespace covgame::internal
