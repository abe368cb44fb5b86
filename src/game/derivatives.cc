// Analytic Jacobian of the field and Hessian of H; derivations in
// docs/derivations-jacobian.md.
//
// Data path: EvaluateGame (cells and the non-negligible pairs) -> per pair
// (i, j) the central moments M0..M3 of phi_j over V_i, the fourth moments
// T = \int w w^T |w|^2 phi_j (w = q - s_j) and the edge integrals of phi_j
// along every edge of V_i (recorded while the moments are computed, see
// RecordedEdges) -> per cell the Voronoi-edge integrals of phibar
// about p_i, per adversary the sums W_j, G_j, Q_j -> blocks.
//
// Fourth moments (divergence theorem, grad phi = -w phi / sigma^2):
//   \int_V w_a g_b phi = sigma^2 ( \int_V d_a g_b phi - \oint g_b n_a phi dl ),
// with g_b = w_b |w|^2:
//   T = sigma^2 ( tr(M2) I + 2 M2 - sum_e n_e K_e^T ),  K_e = \int_e w |w|^2 phi dl.
// K_e needs third line moments; along the edge, d phi / dl = -(w.u) phi / sigma^2
// (u the unit direction), so integrating by parts along the segment,
//   \int_e (w.u) w w^T phi dl = sigma^2 ( u L1^T + L1 u^T - [w w^T phi]_A^B ),
// and w.n = h_e is constant on the edge, so
//   K_e = (\int (w.u) w w^T phi) u + h_e L2 n.
// Anisotropic Sigma_j (docs/derivations.md, "Anisotropic covariances"): with
// P = Sigma^{-1}, grad phi = -P w phi, so the same divergence-theorem step gives
//   T = Sigma ( tr(M2) I + 2 M2 - sum_e n_e K_e^T ),
// and along the edge d phi / dl = -(v.w) phi with v = P u, so
//   \int_e (v.w) w w^T phi dl = u L1^T + L1 u^T - [w w^T phi]_A^B.
// With w = t u + h_e n on the edge, t = (v.w - h_e v.n) / (v.u), hence
//   K_e = (\int t w w^T phi) u + h_e L2 n,
//   \int t w w^T phi = ( \int (v.w) w w^T phi - h_e (v.n) L2 ) / (u^T P u).
// Isotropic P = I / sigma^2 gives back the formulas above. Every 1/sigma^2 of
// the blocks becomes P: a factor P on the right of the integrals that come
// from d phi_j / ds_j = phi_j P w, and H_ss = P Q P - W P.
// Condition: T loses about sigma^2 / R^2 relative digits for a cell of radius
// R small against sigma (the O(sigma^2 R^2 m) terms cancel to O(R^4 m)); for
// R >= 1e-3 sigma this stays below 1e-9 relative, far below the accuracy the
// Jacobian is used at.

#include "covgame/game/derivatives.h"

#include <Eigen/Dense>
#include <boost/math/constants/constants.hpp>
#include <cmath>
#include <vector>

#include "covgame/integrals/anisotropic_gaussian.h"
#include "covgame/integrals/gaussian_moments.h"
#include "game/hessian_assembly.h"
#include "game/importance.h"

namespace covgame {
namespace {

using Mat2 = Eigen::Matrix2d;

constexpr double kTwoPi = 2.0 * boost::math::constants::pi<double>();

// phibar-weighted integrals along one Voronoi edge e_ik of V_i, about p_i.
struct VoronoiEdge {
  int k = 0;               // the neighbour across the edge
  double d = 0.0;          // d_ik = |p_k - p_i|
  Vec2 n = Vec2::Zero();   // n_ik = (p_k - p_i) / d_ik, outward normal of V_i
  double e0 = 0.0;         // \int_e phibar dl
  Vec2 e1 = Vec2::Zero();  // \int_e (q - p_i) phibar dl
  Mat2 e2 = Mat2::Zero();  // \int_e (q - p_i)(q - p_i)^T phibar dl
};

// Moments of one (cell i, adversary j) pair, central about s_j.
struct PairMoments {
  int i = 0;
  int j = 0;
  PolygonMoments mom;
  Mat2 t4 = Mat2::Zero();  // \int_{V_i} w w^T |w|^2 phi_j, w = q - s_j
};

// The density of adversary j: sigma_j, or Sigma_j when `cov` is not null.
struct Density {
  double sigma = 1.0;
  const GaussianCovariance* cov = nullptr;
};

// Everything the blocks are assembled from.
struct Assembly {
  std::vector<PairMoments> pairs;
  std::vector<std::vector<VoronoiEdge>> edges;  // per cell
  std::vector<double> mass_p;                   // m_i
  std::vector<Vec2> first_p;                    // F_i = \int_{V_i} (q - p_i) phibar
  std::vector<double> weighted_mass_s;          // W_j = sum_i m_hat_ij
  std::vector<Vec2> first_s;                    // G_j = sum_i \int (q-s_j)|q-p_i|^2 phi_j
  std::vector<Mat2> second_s;                   // Q_j = sum_i \int |q-p_i|^2 w w^T phi_j
  std::vector<GaussianCovariance> covariances;  // Sigma_j; empty: isotropic
  // phi_j; the pointers into `covariances` stay valid because an Assembly is
  // only ever moved (a moved vector keeps its buffer), never copied.
  std::vector<Density> density;
};

double GaussianDensity(const Vec2& w, double sigma) {
  const double var = sigma * sigma;
  return std::exp(-0.5 * w.squaredNorm() / var) / (kTwoPi * var);
}

double GaussianDensity(const Vec2& w, const GaussianCovariance& cov) {
  return std::exp(-0.5 * w.dot(cov.precision * w)) / (kTwoPi * cov.det_chol);
}

// X / (m sigma^2) when isotropic (the expression of the isotropic blocks, to
// the bit), X Sigma^{-1} / m otherwise.
Mat2 TimesPrecision(const Mat2& X, double m, const Density& density) {
  if (density.cov == nullptr) return X / (m * (density.sigma * density.sigma));
  return (X * density.cov->precision) / m;
}

// \int_{V} w w^T (w.a) phi from the third moments m3 = (xxx, xxy, xyy, yyy).
Mat2 ThirdMomentAlong(const Eigen::Vector4d& m3, const Vec2& a) {
  Mat2 r;
  r(0, 0) = a.x() * m3[0] + a.y() * m3[1];
  r(0, 1) = a.x() * m3[1] + a.y() * m3[2];
  r(1, 0) = r(0, 1);
  r(1, 1) = a.x() * m3[2] + a.y() * m3[3];
  return r;
}

// The standardised edge integrals E0, E1, E2 that GaussianPolygonMoments
// computes for each edge of a counter-clockwise cell. They are the line
// integrals the moving-boundary terms need, to the bit:
// GaussianSegmentIntegrals(A, B, s, sigma) is the same computation on the same
// standardised end points (q - s) / sigma, scaled by 1/sigma, 1 and sigma. A
// cell in the Taylor regime, or degenerate, records nothing (its moments do
// not go through the edges).
class RecordedEdges : public internal::EdgeTermSource {
 public:
  void Begin(int edges) {
    recorded_.assign(static_cast<std::size_t>(edges), false);
    terms_.resize(static_cast<std::size_t>(edges));
  }
  internal::GaussianEdgeTerms Terms(int e,
                                    const Vec2& za,
                                    const Vec2& zb,
                                    internal::MassFormula formula) override {
    const internal::GaussianEdgeTerms terms = internal::ComputeGaussianEdgeTerms(za, zb, formula);
    terms_[static_cast<std::size_t>(e)] = terms;
    recorded_[static_cast<std::size_t>(e)] = true;
    return terms;
  }
  // The segment integrals of edge A -> B (edge e of the cell).
  SegmentIntegrals Segment(int e, const Vec2& A, const Vec2& B, const Vec2& s, double sigma) const {
    if (!recorded_[static_cast<std::size_t>(e)]) return GaussianSegmentIntegrals(A, B, s, sigma);
    const internal::GaussianEdgeTerms& t = terms_[static_cast<std::size_t>(e)];
    SegmentIntegrals out;
    out.l0 = t.e0 / sigma;
    out.l1 = t.e1;
    out.l2 = t.e2 * sigma;
    return out;
  }
  // The same for an anisotropic density, whose recorded terms are those of
  // the whitened cell (sigma = 1).
  SegmentIntegrals Segment(
      int e, const Vec2& A, const Vec2& B, const Vec2& s, const GaussianCovariance& cov) const {
    if (!recorded_[static_cast<std::size_t>(e)]) {
      return AnisotropicGaussianSegmentIntegrals(A, B, s, cov);
    }
    const internal::GaussianEdgeTerms& t = terms_[static_cast<std::size_t>(e)];
    SegmentIntegrals standard;
    standard.l0 = t.e0;
    standard.l1 = t.e1;
    standard.l2 = t.e2;
    return internal::UnwhitenSegment(standard, A, B, cov);
  }

 private:
  std::vector<bool> recorded_;
  std::vector<internal::GaussianEdgeTerms> terms_;
};

Assembly Assemble(const GameParameters& params, const GameState& state) {
  const GameEvaluation ev = EvaluateGame(params, state);
  const int M = state.M();
  const int N = state.N();
  Assembly as;
  as.covariances.reserve(params.covariance.size());
  for (const Mat2& matrix : params.covariance) {
    as.covariances.push_back(GaussianCovariance::FromMatrix(matrix));
  }
  as.density.resize(N);
  for (int j = 0; j < N; ++j) {
    if (as.covariances.empty()) {
      as.density[j].sigma = params.sigma[j];
    } else {
      as.density[j].cov = &as.covariances[j];
    }
  }
  as.edges.resize(M);
  as.mass_p.assign(M, 0.0);
  as.first_p.assign(M, Vec2::Zero());
  as.weighted_mass_s.assign(N, 0.0);
  as.first_s.assign(N, Vec2::Zero());
  as.second_s.assign(N, Mat2::Zero());

  // Voronoi edges of every cell, with their geometry.
  for (int i = 0; i < M; ++i) {
    const VoronoiCell& cell = ev.cells[i];
    for (size_t e = 0; e < cell.edge_neighbor.size(); ++e) {
      const int k = cell.edge_neighbor[e];
      if (k == kDomainBoundary) continue;
      VoronoiEdge edge;
      edge.k = k;
      const Vec2 delta = state.p[k] - state.p[i];
      edge.d = delta.norm();
      edge.n = delta / edge.d;
      as.edges[i].push_back(edge);
    }
  }

  as.pairs.reserve(ev.pairs.size());
  RecordedEdges recorded;
  for (const PairQuantities& pq : ev.pairs) {
    const int i = pq.i;
    const int j = pq.j;
    const Points& v = ev.cells[i].vertices;
    const std::vector<int>& neighbor = ev.cells[i].edge_neighbor;
    const Vec2& s = state.s[j];
    const Density& density = as.density[j];
    const GaussianCovariance* cov = density.cov;
    const double sigma = density.sigma;
    const double var = sigma * sigma;
    const Vec2 a = state.p[i] - s;  // p_i - s_j

    PairMoments pm;
    pm.i = i;
    pm.j = j;
    recorded.Begin(static_cast<int>(v.size()));
    pm.mom = cov == nullptr ? internal::GaussianPolygonMoments(v, s, sigma, recorded)
                            : internal::AnisotropicGaussianPolygonMoments(v, s, *cov, recorded);
    const PolygonMoments& mom = pm.mom;

    // Orientation guard: the cells are documented CCW; the outward normal of
    // edge (A, B) is then (u_y, -u_x).
    const double orientation = SignedArea(v) >= 0.0 ? 1.0 : -1.0;
    Mat2 boundary = Mat2::Zero();  // sum_e n_e K_e^T
    int voronoi_edge = 0;          // running index into as.edges[i]
    const int n_vertices = static_cast<int>(v.size());
    for (int e = 0; e < n_vertices; ++e) {
      const bool is_voronoi = neighbor[e] != kDomainBoundary;
      VoronoiEdge* edge = is_voronoi ? &as.edges[i][voronoi_edge++] : nullptr;
      const Vec2& A = v[e];
      const Vec2& B = v[(e + 1) % n_vertices];
      const double length = (B - A).norm();
      if (length == 0.0) continue;
      const Vec2 u = (B - A) / length;
      const Vec2 n = orientation * Vec2(u.y(), -u.x());
      const SegmentIntegrals L =
          cov == nullptr ? recorded.Segment(e, A, B, s, sigma) : recorded.Segment(e, A, B, s, *cov);
      // Third line moments by parts along the edge.
      const Vec2 w_a = A - s;
      const Vec2 w_b = B - s;
      const double h = n.dot(w_a);
      Vec2 k_e;
      if (cov == nullptr) {
        const Mat2 ends = w_b * w_b.transpose() * GaussianDensity(w_b, sigma) -
                          w_a * w_a.transpose() * GaussianDensity(w_a, sigma);
        const Mat2 along_u = var * (u * L.l1.transpose() + L.l1 * u.transpose() - ends);
        k_e = along_u * u + h * (L.l2 * n);
      } else {
        const Mat2 ends = w_b * w_b.transpose() * GaussianDensity(w_b, *cov) -
                          w_a * w_a.transpose() * GaussianDensity(w_a, *cov);
        const Vec2 v_dir = cov->precision * u;  // v = P u
        const Mat2 along_v = u * L.l1.transpose() + L.l1 * u.transpose() - ends;
        const Mat2 along_u = (along_v - h * v_dir.dot(n) * L.l2) / v_dir.dot(u);
        k_e = along_u * u + h * (L.l2 * n);
      }
      boundary += n * k_e.transpose();
      if (edge != nullptr) {
        // Shift from s_j to p_i: q - p_i = w - a.
        edge->e0 += L.l0;
        edge->e1 += L.l1 - a * L.l0;
        edge->e2 += L.l2 - L.l1 * a.transpose() - a * L.l1.transpose() + a * a.transpose() * L.l0;
      }
    }
    const Mat2 bracket = mom.m2.trace() * Mat2::Identity() + 2.0 * mom.m2 - boundary;
    pm.t4 = cov == nullptr ? Mat2(var * bracket) : Mat2(cov->sigma * bracket);
    pm.t4 = 0.5 * (pm.t4 + pm.t4.transpose()).eval();

    // Cell and adversary sums (same shifted forms as game.cc).
    const Vec2 w_w2(mom.m3(0) + mom.m3(2), mom.m3(1) + mom.m3(3));
    as.mass_p[i] += mom.m0;
    as.first_p[i] += mom.m1 - a * mom.m0;
    as.weighted_mass_s[j] += mom.m2.trace() - 2.0 * a.dot(mom.m1) + a.squaredNorm() * mom.m0;
    as.first_s[j] += w_w2 - 2.0 * mom.m2 * a + a.squaredNorm() * mom.m1;
    // \int w w^T |w - a|^2 phi = T - 2 \int w w^T (w.a) phi + |a|^2 M2.
    as.second_s[j] += pm.t4 - 2.0 * ThirdMomentAlong(mom.m3, a) + a.squaredNorm() * mom.m2;
    as.pairs.push_back(pm);
  }

  // The static importance density: part of phibar in every cell's mass,
  // first moment and Voronoi-edge integrals (it does not depend on S, so
  // it enters no adversary sum).
  if (!params.importance.empty()) {
    for (int i = 0; i < M; ++i) {
      const Points& v = ev.cells[i].vertices;
      const Vec2& p = state.p[i];
      const internal::ImportanceCellIntegrals imp =
          internal::ImportanceOverCell(params.importance, v, p);
      as.mass_p[i] += imp.m;
      as.first_p[i] += imp.first_p;
      int voronoi_edge = 0;
      const int n_vertices = static_cast<int>(v.size());
      for (int e = 0; e < n_vertices; ++e) {
        if (ev.cells[i].edge_neighbor[e] == kDomainBoundary) continue;
        VoronoiEdge& edge = as.edges[i][voronoi_edge++];
        const internal::ImportanceEdgeIntegrals L =
            internal::ImportanceAlongEdge(params.importance, v[e], v[(e + 1) % n_vertices], p);
        edge.e0 += L.e0;
        edge.e1 += L.e1;
        edge.e2 += L.e2;
      }
    }
  }
  return as;
}

// Chain rule through the speed limit: the rows [row, row + 2) of df/dx hold
// du/dx for the unsaturated velocity u; sat(u) = u_max u / |u| beyond the
// limit has d sat / du = (u_max / |u|) (I - uhat uhat^T), uhat = u / |u|, so
// those rows are multiplied by it (inside the limit, sat = u: unchanged).
void SaturateRows(Eigen::MatrixXd& jac, int row, const Vec2& u, double max_speed) {
  const double speed = u.norm();
  if (!(speed > max_speed)) return;
  const Vec2 uhat = u / speed;
  const Mat2 dsat = (max_speed / speed) * (Mat2::Identity() - uhat * uhat.transpose());
  const Eigen::MatrixXd rows = jac.middleRows(row, 2);
  jac.middleRows(row, 2) = dsat * rows;
}

int AgentIndex(int i) { return 2 * i; }
int AdversaryIndex(int M, int j) { return 2 * (M + j); }

}  // namespace

Eigen::MatrixXd FieldJacobian(const GameParameters& params, const GameState& state) {
  const Assembly as = Assemble(params, state);
  const int M = state.M();
  const int N = state.N();
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(2 * (M + N), 2 * (M + N));

  // Agents: boundary terms of dc^p_i/dP.
  std::vector<Vec2> offset_p(M, Vec2::Zero());  // b_i = c^p_i - p_i
  for (int i = 0; i < M; ++i) {
    const double m_i = as.mass_p[i];
    if (!(m_i > 0.0)) continue;  // underflow: velocity is identically 0
    const Vec2 b = as.first_p[i] / m_i;
    offset_p[i] = b;
    Mat2 J_cp_pi = Mat2::Zero();
    for (const VoronoiEdge& edge : as.edges[i]) {
      // \int_e (q - c^p_i)(q - p_i)^T phibar dl / d_ik
      const Mat2 outward = (edge.e2 - b * edge.e1.transpose()) / edge.d;
      J_cp_pi += outward / m_i;
      // (p_k - q) = d n - (q - p_i)
      const Mat2 J_cp_pk = ((edge.e1 - b * edge.e0) * edge.n.transpose() - outward) / m_i;
      jac.block<2, 2>(AgentIndex(i), AgentIndex(edge.k)) += params.AgentGain(i) * J_cp_pk;
    }
    jac.block<2, 2>(AgentIndex(i), AgentIndex(i)) +=
        params.AgentGain(i) * (J_cp_pi - Mat2::Identity());
  }

  // Pair terms: dc^p_i/ds_j and dc^s_j/dp_i.
  for (const PairMoments& pm : as.pairs) {
    const int i = pm.i;
    const int j = pm.j;
    const PolygonMoments& mom = pm.mom;
    const Vec2 a = state.p[i] - state.s[j];
    const double m_i = as.mass_p[i];
    if (m_i > 0.0) {
      const Vec2 beta = a + offset_p[i];  // c^p_i - s_j
      const Mat2 J_cp_s = TimesPrecision(mom.m2 - beta * mom.m1.transpose(), m_i, as.density[j]);
      jac.block<2, 2>(AgentIndex(i), AdversaryIndex(M, j)) += params.AgentGain(i) * J_cp_s;
    }
    const double w_j = as.weighted_mass_s[j];
    if (w_j > 0.0) {
      const Vec2 gamma = as.first_s[j] / w_j;  // c^s_j - s_j
      // \int_{V_i} (w - gamma)(w - a)^T phi_j
      const Mat2 cross = mom.m2 - mom.m1 * a.transpose() - gamma * mom.m1.transpose() +
                         gamma * a.transpose() * mom.m0;
      jac.block<2, 2>(AdversaryIndex(M, j), AgentIndex(i)) +=
          params.AdversaryGain(j) * (-2.0 / w_j) * cross;
    }
  }

  // Adversaries: dc^s_j/ds_j.
  for (int j = 0; j < N; ++j) {
    const double w_j = as.weighted_mass_s[j];
    if (!(w_j > 0.0)) continue;
    const Vec2& g = as.first_s[j];
    const Mat2 J_cs_s =
        TimesPrecision(as.second_s[j] - g * g.transpose() / w_j, w_j, as.density[j]);
    jac.block<2, 2>(AdversaryIndex(M, j), AdversaryIndex(M, j)) =
        params.AdversaryGain(j) * (J_cs_s - Mat2::Identity());
  }

  if (params.HasSpeedLimit()) {
    for (int i = 0; i < M; ++i) {
      SaturateRows(jac, AgentIndex(i), params.AgentGain(i) * offset_p[i], params.agent_max_speed);
    }
    for (int j = 0; j < N; ++j) {
      const double w_j = as.weighted_mass_s[j];
      const Vec2 offset = w_j > 0.0 ? Vec2(as.first_s[j] / w_j) : Vec2::Zero();
      SaturateRows(
          jac, AdversaryIndex(M, j), params.AdversaryGain(j) * offset, params.adversary_max_speed);
    }
  }
  return jac;
}

Eigen::MatrixXd internal::UnsymmetrisedHessianH(const GameParameters& params,
                                                const GameState& state) {
  const Assembly as = Assemble(params, state);
  const int M = state.M();
  const int N = state.N();
  Eigen::MatrixXd hess = Eigen::MatrixXd::Zero(2 * (M + N), 2 * (M + N));

  // H_pp: interior term 2 m_i I and the moving-boundary terms.
  for (int i = 0; i < M; ++i) {
    Mat2 H_pi_pi = 2.0 * as.mass_p[i] * Mat2::Identity();
    for (const VoronoiEdge& edge : as.edges[i]) {
      const Mat2 outward = edge.e2 / edge.d;  // \int (q-p_i)(q-p_i)^T phibar / d
      H_pi_pi -= 2.0 * outward;
      const Mat2 H_pi_pk = -2.0 * (edge.e1 * edge.n.transpose() - outward);
      hess.block<2, 2>(AgentIndex(i), AgentIndex(edge.k)) += H_pi_pk;
    }
    hess.block<2, 2>(AgentIndex(i), AgentIndex(i)) += H_pi_pi;
  }

  // H_ps and H_sp = H_ps^T.
  for (const PairMoments& pm : as.pairs) {
    const int i = pm.i;
    const int j = pm.j;
    const Vec2 a = state.p[i] - state.s[j];
    const Density& density = as.density[j];
    const Mat2 H_pi_sj =
        density.cov == nullptr
            ? Mat2((-2.0 / (density.sigma * density.sigma)) *
                   (pm.mom.m2 - a * pm.mom.m1.transpose()))
            : Mat2(-2.0 * (pm.mom.m2 - a * pm.mom.m1.transpose()) * density.cov->precision);
    hess.block<2, 2>(AgentIndex(i), AdversaryIndex(M, j)) += H_pi_sj;
    hess.block<2, 2>(AdversaryIndex(M, j), AgentIndex(i)) += H_pi_sj.transpose();
  }

  // H_ss: block diagonal.
  for (int j = 0; j < N; ++j) {
    const Density& density = as.density[j];
    if (density.cov == nullptr) {
      const double var = density.sigma * density.sigma;
      hess.block<2, 2>(AdversaryIndex(M, j), AdversaryIndex(M, j)) =
          (as.second_s[j] / var - as.weighted_mass_s[j] * Mat2::Identity()) / var;
    } else {
      // P Q_j P - W_j P
      const Mat2& P = density.cov->precision;
      hess.block<2, 2>(AdversaryIndex(M, j), AdversaryIndex(M, j)) =
          P * as.second_s[j] * P - as.weighted_mass_s[j] * P;
    }
  }
  return hess;
}

Eigen::MatrixXd HessianH(const GameParameters& params, const GameState& state) {
  // The two copies of each Voronoi edge (from V_i and from V_k) are clipped
  // separately and agree only to rounding; symmetrise.
  const Eigen::MatrixXd hess = internal::UnsymmetrisedHessianH(params, state);
  return 0.5 * (hess + hess.transpose());
}

}  // namespace covgame
