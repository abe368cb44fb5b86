// Game quantities at a state (P, S): paper, Sections 2-3 and Appendix A.
//
// Data path: Voronoi cells V_i -> for every non-negligible (i, j) pair the
// exact central Gaussian moments of phi_j over V_i (orders 0..3) -> pair
// integrals m_ij, \int (q - p_i) phi_j, m_hat_ij, \int (q - s_j) f(r_i) phi_j
// -> sums over j (cells) and over i (adversaries) in a fixed order.
//
// Offsets such as c^p_i - p_i are accumulated directly from the shifted
// integrals rather than as differences of centroids and positions, so the
// field keeps its relative accuracy near equilibria.
//
// Skipping negligible pairs. For cell i and adversary j let d_ij be the
// distance from s_j to V_i and R_i = max_{q in V_i} |q - p_i|. Then
//   m_ij     <= Q(d_ij / sigma_j)           (a half-plane holds V_i),
//   m_hat_ij <= R_i^2 Q(d_ij / sigma_j),
// with Q(x) = erfc(x / sqrt2) / 2 <= exp(-x^2/2) / 2. Lower bounds of the
// totals come from pairs computed exactly first: L_i = m_{i j0} for the
// adversary j0 nearest to p_i, and Lhat_j = m_hat_{i* j} for the cell i* that
// contains s_j (with covariances, j0 is nearest to p_i in the Mahalanobis
// metric of Sigma_j0). Pair (i, j) is skipped when both upper bounds are below
// kPairSkipRatio times L_i and Lhat_j respectively, so every skipped pair
// changes m_i and sum_i m_hat_ij by less than kPairSkipRatio relative.
//
// Anisotropic covariances. With Sigma_j given, the pair moments are the
// whitened closed forms (anisotropic_gaussian.h); every formula above holds
// with sigma_j replaced by sqrt(lambda_max(Sigma_j)) in the tail bounds, since
// (q - s)^T Sigma^{-1} (q - s) >= |q - s|^2 / lambda_max, and the polygon
// bound is the half-plane bound in the whitened frame. Without covariances
// the isotropic path is unchanged.

#include "covgame/game/game.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "covgame/integrals/anisotropic_gaussian.h"
#include "covgame/integrals/gaussian_moments.h"
#include "game/importance.h"
#include "internal/kd_tree.h"
#include "internal/number_format.h"
#include "internal/parallel_for.h"

namespace covgame {
namespace {

// Integrals of one pair, in the shifted forms used by the sums.
struct PairIntegrals {
  int j = 0;
  double m = 0.0;                   // \int phi_j
  Vec2 first_p = Vec2::Zero();      // \int (q - p_i) phi_j
  double m_hat = 0.0;               // \int |q - p_i|^2 phi_j
  Vec2 first_s_hat = Vec2::Zero();  // \int (q - s_j) |q - p_i|^2 phi_j
  bool integrated = true;           // false: listed, to be integrated in pass 3
};

// The density phi_j of one adversary: isotropic with sigma, or the
// covariance `cov` when it is not null.
struct AdversaryDensity {
  double sigma = 1.0;
  const GaussianCovariance* cov = nullptr;
};

PairIntegrals IntegratePair(const Points& cell,
                            const Vec2& p,
                            const Vec2& s,
                            const AdversaryDensity& density,
                            int j,
                            internal::EdgeTermSource& source) {
  PairIntegrals out;
  out.j = j;
  auto take = [&out](const SitePairIntegrals& pair) {
    out.m = pair.m;
    out.first_p = pair.first_p;
    out.m_hat = pair.m_hat;
    out.first_s_hat = pair.first_s_hat;
    return out;
  };
  // An anisotropic density: the same choice of routes in the whitened frame
  // (internal::AnisotropicSitePairIntegrals).
  if (density.cov != nullptr) {
    return take(internal::AnisotropicSitePairIntegrals(cell, s, *density.cov, p, source));
  }
  // The central moments when well conditioned, else the moments about the
  // site computed directly in the nearest-point frame (moments_about_point.cc),
  // so that every pair keeps its relative accuracy however far s lies from
  // the cell.
  return take(internal::IsotropicSitePairIntegrals(cell, s, density.sigma, p, source));
}

// Shared edges. Two neighbouring cells list their common edge with bitwise
// identical end points (ComputeClippedVoronoi computes each vertex once), so
// for one adversary the terms of that edge are the same in both cells up to
// orientation (internal::GaussianEdgeTerms). Cell edges are numbered
// globally, offset[i] + e; twin[g] is the global number of the same edge in
// the neighbouring cell, or -1 (boundary edge, or end points that differ).
struct EdgeTable {
  std::vector<int> offset;
  std::vector<int> twin;
};

// Fills `table` for `cells` (its vectors keep their capacity).
void BuildEdgeTable(const std::vector<VoronoiCell>& cells, EdgeTable& table) {
  const int M = static_cast<int>(cells.size());
  table.offset.assign(M + 1, 0);
  for (int i = 0; i < M; ++i) {
    table.offset[i + 1] = table.offset[i] + static_cast<int>(cells[i].vertices.size());
  }
  table.twin.assign(table.offset[M], -1);
  for (int i = 0; i < M; ++i) {
    const VoronoiCell& cell = cells[i];
    const int n = static_cast<int>(cell.vertices.size());
    for (int e = 0; e < n; ++e) {
      const int k = cell.edge_neighbor[e];
      if (k < i) continue;  // boundary, or already paired from cell k
      const VoronoiCell& other = cells[k];
      const int m = static_cast<int>(other.vertices.size());
      for (int f = 0; f < m; ++f) {
        if (other.edge_neighbor[f] != i) continue;
        if (other.vertices[f] == cell.vertices[(e + 1) % n] &&
            other.vertices[(f + 1) % m] == cell.vertices[e]) {
          table.twin[table.offset[i] + e] = table.offset[k] + f;
          table.twin[table.offset[k] + f] = table.offset[i] + e;
        }
        break;
      }
    }
  }
}

// Edge terms of one adversary's pairs, cached per shared edge. A shared edge
// is always computed in the orientation of its lower-numbered copy, so the
// value does not depend on which cell asks first: results are the same for
// any processing order and thread count. A cache outlives its evaluation
// (GameEvaluator): Prepare() fits it to the current table, and entries of
// slot_of_ left from an earlier evaluation or adversary are harmless, since
// an entry counts only when edge_of_ points back to it, which only the
// current adversary's edges do.
class SharedEdgeCache : public internal::EdgeTermSource {
 public:
  explicit SharedEdgeCache(const EdgeTable& table) : table_(table) {
    slots_.reserve(256);
    edge_of_.reserve(256);
  }

  // Fits slot_of_ to the current edge table.
  void Prepare() {
    if (slot_of_.size() < table_.twin.size()) slot_of_.resize(table_.twin.size(), 0);
  }

  struct Slot {
    std::array<internal::GaussianEdgeTerms, 2> terms;  // by MassFormula
    std::array<bool, 2> has = {false, false};
  };
  // Cached edges of one adversary, as (canonical global edge, terms).
  using Saved = std::vector<std::pair<int, Slot>>;

  // Starts the pairs of a new adversary with the edges saved earlier for it
  // (the cache forgets every other edge).
  void BeginAdversary(const Saved& saved = {}) {
    slots_.clear();
    edge_of_.clear();
    for (const auto& [canonical, slot] : saved) {
      slot_of_[canonical] = static_cast<int>(slots_.size());
      slots_.push_back(slot);
      edge_of_.push_back(canonical);
    }
  }
  // The edges cached since BeginAdversary, written over `saved`.
  void SaveTo(Saved& saved) const {
    saved.clear();
    for (std::size_t k = 0; k < slots_.size(); ++k) saved.emplace_back(edge_of_[k], slots_[k]);
  }
  void BeginCell(int i) { first_edge_ = table_.offset[i]; }

  internal::GaussianEdgeTerms Terms(int e,
                                    const Vec2& za,
                                    const Vec2& zb,
                                    internal::MassFormula formula) override {
    const int g = first_edge_ + e;
    const int twin = table_.twin[g];
    if (twin < 0) return internal::ComputeGaussianEdgeTerms(za, zb, formula);
    const int canonical = std::min(g, twin);
    const bool reversed = canonical != g;
    const int known = slot_of_[canonical];
    if (known >= static_cast<int>(slots_.size()) || edge_of_[known] != canonical) {
      slot_of_[canonical] = static_cast<int>(slots_.size());
      slots_.emplace_back();
      edge_of_.push_back(canonical);
    }
    Slot& slot = slots_[slot_of_[canonical]];
    const int f = static_cast<int>(formula);
    if (!slot.has[f]) {
      slot.terms[f] = reversed ? internal::ComputeGaussianEdgeTerms(zb, za, formula)
                               : internal::ComputeGaussianEdgeTerms(za, zb, formula);
      slot.has[f] = true;
    }
    internal::GaussianEdgeTerms out = slot.terms[f];
    if (reversed) out.mass_term = -out.mass_term;
    return out;
  }

 private:
  const EdgeTable& table_;
  // Index into slots_ per global edge; valid only if edge_of_ points back.
  std::vector<int> slot_of_;
  std::vector<Slot> slots_;
  std::vector<int> edge_of_;  // canonical global edge of each slot
  int first_edge_ = 0;        // global number of the current cell's edge 0
};

// Largest x with exp(-x^2/2)/2 >= y, i.e. the distance (sigma units) beyond
// which Q(x) <= exp(-x^2/2)/2 < y.
double TailCutoff(double y) {
  if (!(y > 0.0)) return std::numeric_limits<double>::infinity();
  if (y >= 0.5) return 0.0;
  return std::sqrt(-2.0 * std::log(2.0 * y));
}

// Threads pay off only for many cells: a pass takes at most one thread per
// kMinCellsPerThread cells of the game.
constexpr int kMinCellsPerThread = 128;
// Chunks per thread of a parallel pass: cells and adversaries differ in cost
// (cell size, pairs per adversary), so threads claim several chunks each.
constexpr int kChunksPerThread = 4;

// How a pass over n items of a game with M cells is cut for ParallelFor:
// every pass grows with M, so it gets at most ceil(M / kMinCellsPerThread)
// threads whatever n is (n = M for the cells, N for the adversaries). A pass
// too small for two threads is one call on the calling thread.
struct PassShape {
  int chunk = 1;
  int min_items_per_thread = 1;
};

PassShape ShapeOf(int n, int M) {
  const long threads = (static_cast<long>(M) + kMinCellsPerThread - 1) / kMinCellsPerThread;
  PassShape shape;
  shape.min_items_per_thread = static_cast<int>((n + threads - 1) / threads);
  shape.chunk = n <= shape.min_items_per_thread
                    ? n
                    : std::max(1, shape.min_items_per_thread / kChunksPerThread);
  return shape;
}

// The edge caches, one per chunk running at a time: a chunk leases one for
// its adversaries and gives it back at its end. The caches' contents never
// reach a result (SharedEdgeCache), so which chunk gets which cache, and
// what an earlier evaluation left in it, does not matter.
class EdgeCachePool {
 public:
  explicit EdgeCachePool(const EdgeTable& table) : table_(table) {}

  class Lease {
   public:
    explicit Lease(EdgeCachePool& pool) : pool_(pool), cache_(pool.Acquire()) { cache_->Prepare(); }
    ~Lease() { pool_.Release(cache_); }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    SharedEdgeCache& cache() { return *cache_; }

   private:
    EdgeCachePool& pool_;
    SharedEdgeCache* cache_;
  };

 private:
  SharedEdgeCache* Acquire() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (free_.empty()) return &caches_.emplace_back(table_);
    SharedEdgeCache* cache = free_.back();
    free_.pop_back();
    return cache;
  }
  void Release(SharedEdgeCache* cache) {
    std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(cache);
  }

  const EdgeTable& table_;
  std::mutex mutex_;
  std::deque<SharedEdgeCache> caches_;  // stable addresses
  std::vector<SharedEdgeCache*> free_;
};

std::string FormatValue(double value) { return internal::FormatSignificant(value, 6); }

// Gain weights: none, or one per member whose gain factor * weight lies in
// [kMinGain, kMaxGain] (game.h says why).
void CheckGainWeights(const std::vector<double>& weights,
                      std::size_t members,
                      double factor,
                      const char* member) {
  if (weights.empty()) return;
  if (weights.size() != members) {
    throw std::invalid_argument(std::string("there are ") + std::to_string(weights.size()) + " " +
                                member + " gain weights for " + std::to_string(members) + " " +
                                member + "s");
  }
  for (std::size_t k = 0; k < weights.size(); ++k) {
    const double gain = factor * weights[k];
    if (!(weights[k] > 0.0) || !(gain >= kMinGain && gain <= kMaxGain)) {
      throw std::invalid_argument(std::string("the gain of ") + member + " " +
                                  std::to_string(k + 1) + " is " + FormatValue(gain) +
                                  ", outside the accepted range [1e-100, 1e100]");
    }
  }
}

void CheckSizes(const GameParameters& params, const GameState& state) {
  if (state.p.empty()) throw std::invalid_argument("the game needs at least one agent");
  if (state.s.empty()) throw std::invalid_argument("the game needs at least one adversary");
  const bool anisotropic = !params.covariance.empty();
  if (anisotropic && params.covariance.size() != state.s.size()) {
    throw std::invalid_argument("covariance has " + std::to_string(params.covariance.size()) +
                                " entries but there are " + std::to_string(state.s.size()) +
                                " adversaries");
  }
  if (!anisotropic && params.sigma.size() != state.s.size()) {
    throw std::invalid_argument("sigma has " + std::to_string(params.sigma.size()) +
                                " entries but there are " + std::to_string(state.s.size()) +
                                " adversaries");
  }
  const double diameter = params.domain.diameter();
  const double sigma_lo = kMinSigmaToDiameter * diameter;
  const double sigma_hi = kMaxSigmaToDiameter * diameter;
  for (size_t j = 0; j < params.covariance.size(); ++j) {
    GaussianCovariance cov;
    try {
      cov = GaussianCovariance::FromMatrix(params.covariance[j]);
    } catch (const std::invalid_argument& error) {
      throw std::invalid_argument("the covariance of adversary " + std::to_string(j + 1) + " " +
                                  error.what());
    }
    const double lo = std::sqrt(cov.lambda_min);
    const double hi = std::sqrt(cov.lambda_max);
    if (!(lo >= sigma_lo && hi <= sigma_hi)) {
      throw std::invalid_argument(
          "the covariance of adversary " + std::to_string(j + 1) +
          " has standard deviations (square roots of its eigenvalues) " + FormatValue(lo) +
          " and " + FormatValue(hi) + ", outside the accepted range [" + FormatValue(sigma_lo) +
          ", " + FormatValue(sigma_hi) +
          "] (1e-4 to 1e4 times the domain diameter, where the closed forms are accurate)");
    }
  }
  for (size_t j = 0; j < (anisotropic ? 0 : params.sigma.size()); ++j) {
    const double sigma = params.sigma[j];
    if (!(sigma >= sigma_lo && sigma <= sigma_hi)) {
      throw std::invalid_argument(
          "sigma of adversary " + std::to_string(j + 1) + " is " + FormatValue(sigma) +
          ", outside the accepted range [" + FormatValue(sigma_lo) + ", " + FormatValue(sigma_hi) +
          "] (1e-4 to 1e4 times the domain diameter, where the closed forms are accurate)");
    }
  }
  for (const auto& [name, gain] : {std::pair{"k_p", params.k_p}, std::pair{"k_s", params.k_s}}) {
    if (!(gain >= kMinGain && gain <= kMaxGain)) {
      throw std::invalid_argument(std::string("the gain ") + name + " is " + FormatValue(gain) +
                                  ", outside the accepted range [1e-100, 1e100]");
    }
  }
  internal::CheckImportance(params.importance, diameter);
  CheckGainWeights(params.agent_gain_weight, state.p.size(), params.k_p, "agent");
  CheckGainWeights(params.adversary_gain_weight, state.s.size(), params.k_s, "adversary");
  for (const auto& [name, limit] : {std::pair{"agents", params.agent_max_speed},
                                    std::pair{"adversaries", params.adversary_max_speed}}) {
    if (!(limit > 0.0)) {
      throw std::invalid_argument(std::string("the speed limit of the ") + name + " is " +
                                  FormatValue(limit) + "; it must be > 0 (+inf for none)");
    }
  }
  for (const Vec2& v : state.s) {
    if (!v.allFinite()) throw std::invalid_argument("an adversary position is not finite");
  }
}

// The buffers of the passes, kept from one evaluation to the next by a
// GameEvaluator: every pass overwrites what it uses (assign, clear), so the
// vectors keep their capacity and nothing an earlier evaluation left
// reaches a result.
struct PassBuffers {
  internal::VoronoiWorkspace voronoi;
  EdgeTable edge_table;
  EdgeCachePool caches{edge_table};
  std::vector<GaussianCovariance> covariances;
  std::vector<AdversaryDensity> density;
  std::vector<double> tail_sigma;
  std::vector<double> reach;
  std::vector<int> owner;
  std::vector<int> nearest;
  std::vector<SharedEdgeCache::Saved> saved_edges;
  std::vector<PairIntegrals> first_pair;
  std::vector<PairIntegrals> owner_pair;
  std::vector<double> weighted_lower;
  std::vector<std::vector<PairIntegrals>> per_cell;
  std::vector<internal::ImportanceCellIntegrals> importance;
  std::vector<std::vector<int>> first_cells;                   // pass 1, per adversary
  std::vector<std::vector<std::pair<int, int>>> by_adversary;  // pass 3, per adversary
  std::vector<Vec2> first_s_hat;                               // Reduce, per adversary
  std::vector<std::pair<std::uint32_t, double>> matches;       // neighbour queries
  std::vector<int> candidates;                                 // pass 2 on one thread
};

// Small games: with at most kKdTreeLeafSize agents and adversaries, a k-d
// tree is a single leaf, which nanoflann scans in index order, keeping the
// first of equally near points (KNNResultSet inserts only strictly nearer
// points), with squared distances summed as (0 + dx^2) + dy^2. The scans
// below do the same, so they pick the same points as the trees, without
// building them (and allocating their nodes) on every evaluation.
bool ScanWithoutTrees(int M, int N) {
  return M <= internal::kKdTreeLeafSize && N <= internal::kKdTreeLeafSize;
}

// Squared distance from q to point k, in nanoflann's order of operations.
double TreeDistance2(const Points& points, std::size_t k, const Vec2& q) {
  double d2 = 0.0;
  const double dx = q.x() - points[k].x();
  d2 += dx * dx;
  const double dy = q.y() - points[k].y();
  d2 += dy * dy;
  return d2;
}

// internal::KdTree::Nearest of a single-leaf tree over `points`.
int NearestByScan(const Points& points, const Vec2& q) {
  int best = 0;
  double best_d2 = std::numeric_limits<double>::max();
  for (std::size_t k = 0; k < points.size(); ++k) {
    const double d2 = TreeDistance2(points, k, q);
    if (d2 < best_d2) best = static_cast<int>(k), best_d2 = d2;
  }
  return best;
}

// internal::KdTree::WithinRadius of a single-leaf tree over `points`
// (strictly inside), in index order.
void WithinRadiusByScan(const Points& points,
                        const Vec2& q,
                        double radius2,
                        std::vector<std::pair<std::uint32_t, double>>& matches) {
  matches.clear();
  for (std::size_t k = 0; k < points.size(); ++k) {
    const double d2 = TreeDistance2(points, k, q);
    if (d2 < radius2) matches.emplace_back(static_cast<std::uint32_t>(k), d2);
  }
}

// Inputs and intermediate results of one evaluation, shared by its passes;
// the intermediate results live in the PassBuffers.
struct Passes {
  Passes(const GameParameters& params_in,
         const GameState& state_in,
         const std::vector<VoronoiCell>& cells_in,
         PassBuffers& buffers)
      : params(params_in),
        state(state_in),
        cells(cells_in),
        M(state_in.M()),
        N(state_in.N()),
        scan(ScanWithoutTrees(M, N)),
        edge_table(buffers.edge_table),
        caches(buffers.caches),
        covariances(buffers.covariances),
        density(buffers.density),
        tail_sigma(buffers.tail_sigma),
        reach(buffers.reach),
        owner(buffers.owner),
        nearest(buffers.nearest),
        saved_edges(buffers.saved_edges),
        first_pair(buffers.first_pair),
        owner_pair(buffers.owner_pair),
        weighted_lower(buffers.weighted_lower),
        per_cell(buffers.per_cell),
        importance(buffers.importance),
        first_cells(buffers.first_cells),
        by_adversary(buffers.by_adversary),
        first_s_hat(buffers.first_s_hat),
        matches(buffers.matches),
        candidates(buffers.candidates) {
    if (!scan) {
      agent_tree.emplace(state_in.p);
      adversary_tree.emplace(state_in.s);
    }
    BuildEdgeTable(cells_in, edge_table);
    covariances.clear();
    for (const Eigen::Matrix2d& matrix : params_in.covariance) {
      covariances.push_back(GaussianCovariance::FromMatrix(matrix));
    }
    density.assign(N, AdversaryDensity{});
    tail_sigma.assign(N, 0.0);
    for (int j = 0; j < N; ++j) {
      if (covariances.empty()) {
        density[j].sigma = params_in.sigma[j];
        tail_sigma[j] = params_in.sigma[j];
      } else {
        density[j].cov = &covariances[j];
        tail_sigma[j] = std::sqrt(covariances[j].lambda_max);
      }
    }
  }

  // The agent nearest to q (the owner of an adversary at q).
  int NearestAgent(const Vec2& q) const {
    return scan ? NearestByScan(state.p, q) : agent_tree->Nearest(q);
  }
  // The adversary nearest to q.
  int NearestAdversary(const Vec2& q) const {
    return scan ? NearestByScan(state.s, q) : adversary_tree->Nearest(q);
  }
  // The adversaries strictly within sqrt(radius2) of q, into `out`.
  void AdversariesWithin(const Vec2& q,
                         double radius2,
                         std::vector<std::pair<std::uint32_t, double>>& out) const {
    if (scan) {
      WithinRadiusByScan(state.s, q, radius2, out);
    } else {
      adversary_tree->WithinRadius(q, radius2, out);
    }
  }

  const GameParameters& params;
  const GameState& state;
  const std::vector<VoronoiCell>& cells;
  const int M;
  const int N;
  const bool scan;  // ScanWithoutTrees: no k-d trees
  std::optional<internal::KdTree> agent_tree;
  std::optional<internal::KdTree> adversary_tree;
  EdgeTable& edge_table;
  EdgeCachePool& caches;
  std::vector<GaussianCovariance>& covariances;  // empty: isotropic
  std::vector<AdversaryDensity>& density;        // phi_j
  // The sigma of the tail bounds: sigma_j, or sqrt(lambda_max(Sigma_j)).
  std::vector<double>& tail_sigma;
  std::vector<double>& reach;                        // R_i = max_{q in V_i} |q - p_i|
  std::vector<int>& owner;                           // cell containing s_j (nearest agent)
  std::vector<int>& nearest;                         // adversary nearest to p_i
  std::vector<SharedEdgeCache::Saved>& saved_edges;  // per adversary, from pass 1
  std::vector<PairIntegrals>& first_pair;            // (i, nearest(i))
  std::vector<PairIntegrals>& owner_pair;            // (owner(j), j)
  std::vector<double>& weighted_lower;               // Lhat_j = m_hat_{owner(j), j}
  double weighted_lower_min = 0.0;
  std::vector<std::vector<PairIntegrals>>& per_cell;  // pass 2 lists, sorted by j
  // Per cell, the integrals of the importance density (empty without one).
  std::vector<internal::ImportanceCellIntegrals>& importance;
  std::vector<std::vector<int>>& first_cells;
  std::vector<std::vector<std::pair<int, int>>>& by_adversary;
  std::vector<Vec2>& first_s_hat;
  // Scratch of the neighbour queries made on this thread.
  std::vector<std::pair<std::uint32_t, double>>& matches;
  std::vector<int>& candidates;
};

// Runs body(begin, end) over [0, n) as internal::ParallelFor(n, shape.chunk,
// shape.min_items_per_thread, body) does. A pass of one chunk is the one
// call body(0, n) on this thread there too; it is made directly, without
// wrapping the body in a std::function (which allocates for a lambda of
// more than two captures).
template <class Body>
void RunPass(int n, const PassShape& shape, const Body& body) {
  if (shape.chunk >= n) {
    body(0, n);
    return;
  }
  internal::ParallelFor(n, shape.chunk, shape.min_items_per_thread, body);
}

// Anisotropic densities: nearest(i) becomes the adversary j that minimises
// the Mahalanobis distance (p_i - s_j)^T Sigma_j^{-1} (p_i - s_j). Any j
// gives a valid lower bound L_i = m_{i j}; the Euclidean nearest one can lie
// across its minor axis from the cell while another, along its major axis,
// puts far more mass there, and a small L_i lists pairs that are negligible
// (at aspect 4, one pair in seven of the benchmark case). Since
// (p - s)^T Sigma^{-1} (p - s) >= |p - s|^2 / lambda_max, every j that beats
// the Euclidean nearest j0's distance D0 lies within
// sqrt(max_j lambda_max(Sigma_j) D0) of p_i; ties go to the smaller j.
void NearestInMahalanobisMetric(Passes& ps) {
  double lambda_max = 0.0;
  for (const GaussianCovariance& cov : ps.covariances) {
    lambda_max = std::max(lambda_max, cov.lambda_max);
  }
  auto distance2 = [&ps](int i, int j) {
    const Vec2 w = ps.state.p[i] - ps.state.s[j];
    return w.dot(ps.covariances[j].precision * w);
  };
  for (int i = 0; i < ps.M; ++i) {
    int best = ps.nearest[i];
    double best_d2 = distance2(i, best);
    // Slightly widened so that rounding in the radius never drops a winner
    // (an extra candidate only costs its distance).
    ps.AdversariesWithin(ps.state.p[i], 1.0001 * lambda_max * best_d2, ps.matches);
    for (const auto& match : ps.matches) {
      const int j = static_cast<int>(match.first);
      const double d2 = distance2(i, j);
      if (d2 < best_d2 || (d2 == best_d2 && j < best)) best = j, best_d2 = d2;
    }
    ps.nearest[i] = best;
  }
}

// Pass 1: the nearest adversary of every cell and the nearest agent (the
// owner cell) of every adversary. The exact pairs of these give the lower
// bounds L_i = m_{i, nearest(i)} and Lhat_j = m_hat_{owner(j), j}. They are
// grouped by adversary and integrated with shared edges; each adversary's
// cached edges are kept for pass 3.
void IntegrateFirstPairs(Passes& ps) {
  const int M = ps.M;
  const int N = ps.N;
  ps.reach.assign(M, 0.0);
  for (int i = 0; i < M; ++i) {
    for (const Vec2& v : ps.cells[i].vertices) {
      ps.reach[i] = std::max(ps.reach[i], (v - ps.state.p[i]).norm());
    }
  }
  ps.owner.assign(N, 0);
  ps.nearest.assign(M, 0);
  for (int j = 0; j < N; ++j) ps.owner[j] = ps.NearestAgent(ps.state.s[j]);
  for (int i = 0; i < M; ++i) ps.nearest[i] = ps.NearestAdversary(ps.state.p[i]);
  if (!ps.covariances.empty()) NearestInMahalanobisMetric(ps);
  std::vector<std::vector<int>>& first_cells = ps.first_cells;  // sorted cell indices
  first_cells.resize(N);
  for (std::vector<int>& cells : first_cells) cells.clear();
  for (int i = 0; i < M; ++i) first_cells[ps.nearest[i]].push_back(i);
  for (int j = 0; j < N; ++j) {
    std::vector<int>& cells = first_cells[j];
    if (!std::binary_search(cells.begin(), cells.end(), ps.owner[j])) {
      cells.insert(std::upper_bound(cells.begin(), cells.end(), ps.owner[j]), ps.owner[j]);
    }
  }
  ps.saved_edges.resize(N);  // each one overwritten below
  ps.first_pair.assign(M, {});
  ps.owner_pair.assign(N, {});
  const PassShape shape = ShapeOf(N, M);
  RunPass(N, shape, [&](int begin, int end) {
    EdgeCachePool::Lease lease(ps.caches);
    SharedEdgeCache& cache = lease.cache();
    for (int j = begin; j < end; ++j) {
      cache.BeginAdversary();
      for (int i : first_cells[j]) {
        cache.BeginCell(i);
        const PairIntegrals pr = IntegratePair(
            ps.cells[i].vertices, ps.state.p[i], ps.state.s[j], ps.density[j], j, cache);
        if (ps.nearest[i] == j) ps.first_pair[i] = pr;
        if (ps.owner[j] == i) ps.owner_pair[j] = pr;
      }
      cache.SaveTo(ps.saved_edges[j]);
    }
  });
  ps.weighted_lower.assign(N, 0.0);
  for (int j = 0; j < N; ++j) ps.weighted_lower[j] = ps.owner_pair[j].m_hat;
  ps.weighted_lower_min = *std::min_element(ps.weighted_lower.begin(), ps.weighted_lower.end());
}

// Pass 2 for cell i: the pairs that are not provably negligible, sorted by
// j, written over `out`. Pairs already integrated (nearest, owner) are
// stored; the others are marked for pass 3. `matches` and `candidates` are
// scratch.
void ListCellPairs(const Passes& ps,
                   double sigma_max,
                   int i,
                   std::vector<PairIntegrals>& out,
                   std::vector<std::pair<std::uint32_t, double>>& matches,
                   std::vector<int>& candidates) {
  out.clear();
  const Points& cell = ps.cells[i].vertices;
  const Vec2& p = ps.state.p[i];
  const double reach = ps.reach[i];
  const PairIntegrals& first = ps.first_pair[i];
  const double cell_lower = first.m;
  // Every pair beyond this radius is provably negligible for both totals.
  const double r2 = std::max(reach * reach, 1e-300);
  const double need = kPairSkipRatio * std::min(cell_lower, ps.weighted_lower_min / r2);
  const double radius = reach + sigma_max * TailCutoff(need);
  auto consider = [&](int j) {
    if (j == ps.nearest[i]) {
      out.push_back(first);
      return;
    }
    if (ps.owner[j] == i) {
      out.push_back(ps.owner_pair[j]);
      return;
    }
    const auto negligible = [&](double bound) {
      return bound < kPairSkipRatio * cell_lower &&
             reach * reach * bound < kPairSkipRatio * ps.weighted_lower[j];
    };
    // Cheap test first: V_i lies in the disc of radius R_i about p_i, so
    // dist(s_j, V_i) >= |s_j - p_i| - R_i and the mass bound is at most
    // exp(-x^2/2)/2 for x = (|s_j - p_i| - R_i)/sigma_j. A pair this
    // rejects is rejected by the polygon bound as well.
    const Vec2& s = ps.state.s[j];
    const double sigma = ps.tail_sigma[j];
    const double x = ((s - p).norm() - reach) / sigma;
    if (x > 0.0 && negligible(0.5 * std::exp(-0.5 * x * x))) return;
    const AdversaryDensity& density = ps.density[j];
    const double bound = density.cov == nullptr
                             ? GaussianMassUpperBound(cell, s, sigma)
                             : AnisotropicGaussianMassUpperBound(cell, s, *density.cov);
    if (negligible(bound)) return;
    PairIntegrals pending;
    pending.j = j;
    pending.integrated = false;
    out.push_back(pending);
  };
  // Few adversaries: all of them; otherwise those within `radius` of p_i.
  constexpr int kMaxAdversariesWithoutTree = 8;
  if (!std::isfinite(radius) || ps.N <= kMaxAdversariesWithoutTree) {
    for (int j = 0; j < ps.N; ++j) consider(j);
    return;
  }
  ps.AdversariesWithin(p, radius * radius, matches);
  candidates.clear();
  for (const auto& match : matches) candidates.push_back(static_cast<int>(match.first));
  if (std::find(candidates.begin(), candidates.end(), ps.nearest[i]) == candidates.end()) {
    candidates.push_back(ps.nearest[i]);
  }
  std::sort(candidates.begin(), candidates.end());
  for (int j : candidates) consider(j);
}

// Pass 3, per adversary: the listed pairs, cells in increasing order, with
// the terms of each shared edge computed once (SharedEdgeCache, seeded with
// the edges of the adversary's first pairs).
void IntegrateListedPairs(Passes& ps) {
  std::vector<std::vector<std::pair<int, int>>>& by_adversary = ps.by_adversary;  // (cell, slot)
  by_adversary.resize(ps.N);
  for (auto& listed : by_adversary) listed.clear();
  for (int i = 0; i < ps.M; ++i) {
    for (int slot = 0; slot < static_cast<int>(ps.per_cell[i].size()); ++slot) {
      const PairIntegrals& pr = ps.per_cell[i][slot];
      if (!pr.integrated) by_adversary[pr.j].emplace_back(i, slot);
    }
  }
  const PassShape shape = ShapeOf(ps.N, ps.M);
  RunPass(ps.N, shape, [&](int begin, int end) {
    EdgeCachePool::Lease lease(ps.caches);
    SharedEdgeCache& cache = lease.cache();
    for (int j = begin; j < end; ++j) {
      if (by_adversary[j].empty()) continue;
      cache.BeginAdversary(ps.saved_edges[j]);
      for (const auto& [i, slot] : by_adversary[j]) {
        cache.BeginCell(i);
        ps.per_cell[i][slot] = IntegratePair(
            ps.cells[i].vertices, ps.state.p[i], ps.state.s[j], ps.density[j], j, cache);
      }
    }
  });
}

// The sums over the pairs, in a fixed order (results do not depend on the
// thread count), and the quantities derived from them.
void Reduce(const Passes& ps, GameEvaluation& ev) {
  const GameParameters& params = ps.params;
  const GameState& state = ps.state;
  const int M = ps.M;
  const int N = ps.N;
  std::size_t total_pairs = 0;
  for (int i = 0; i < M; ++i) total_pairs += ps.per_cell[i].size();
  ev.pairs.clear();
  ev.pairs.reserve(total_pairs);
  ev.underflow_cells = 0;
  ev.mass_p.assign(M, 0.0);
  ev.centroid_p.assign(M, Vec2::Zero());
  ev.velocity_p.assign(M, Vec2::Zero());
  ev.grad_H_p.assign(M, Vec2::Zero());
  ev.weighted_mass_s.assign(N, 0.0);
  ev.centroid_s.assign(N, Vec2::Zero());
  ev.velocity_s.assign(N, Vec2::Zero());
  ev.grad_H_s.assign(N, Vec2::Zero());
  std::vector<Vec2>& first_s_hat = ps.first_s_hat;
  first_s_hat.assign(N, Vec2::Zero());
  double H = 0.0;
  double agents_sum = 0.0;        // sum_i w^p_i m_i |c^p_i - p_i|^2
  double dHdt_agents = 0.0;       // sum_i dH/dp_i . u^p_i
  double dHdt_adversaries = 0.0;  // sum_j dH/ds_j . u^s_j
  for (int i = 0; i < M; ++i) {
    double m_i = 0.0;
    Vec2 first_i = Vec2::Zero();
    for (const PairIntegrals& pr : ps.per_cell[i]) {
      m_i += pr.m;
      first_i += pr.first_p;
      H += pr.m_hat;
      ev.weighted_mass_s[pr.j] += pr.m_hat;
      first_s_hat[pr.j] += pr.first_s_hat;
      PairQuantities q;
      q.i = i;
      q.j = pr.j;
      q.m = pr.m;
      q.m_hat = pr.m_hat;
      q.c_hat =
          pr.m_hat > 0.0 ? Vec2(state.s[pr.j] + pr.first_s_hat / pr.m_hat) : Vec2(state.s[pr.j]);
      ev.pairs.push_back(q);
    }
    if (!ps.importance.empty()) {
      // phibar = sum_j phi_j + iota: the importance adds to the cell's mass,
      // first moment and share of H (not to the adversaries' sums).
      const internal::ImportanceCellIntegrals& imp = ps.importance[i];
      m_i += imp.m;
      first_i += imp.first_p;
      H += imp.m_hat;
    }
    ev.mass_p[i] = m_i;
    Vec2 offset = Vec2::Zero();
    if (m_i > 0.0) {
      offset = first_i / m_i;
    } else {
      ++ev.underflow_cells;
    }
    ev.centroid_p[i] = state.p[i] + offset;
    ev.velocity_p[i] = SaturateVelocity(params.AgentGain(i) * offset, params.agent_max_speed);
    ev.grad_H_p[i] = -2.0 * m_i * offset;
    const double weight = params.agent_gain_weight.empty() ? 1.0 : params.agent_gain_weight[i];
    agents_sum += weight * m_i * offset.squaredNorm();
    dHdt_agents += ev.grad_H_p[i].dot(ev.velocity_p[i]);
  }
  double adversaries_sum = 0.0;  // sum_j w^s_j Mhat_j |c^s_j - s_j|^2_{Sigma_j^{-1}}
  for (int j = 0; j < N; ++j) {
    const double w = ev.weighted_mass_s[j];
    const Vec2 offset = w > 0.0 ? Vec2(first_s_hat[j] / w) : Vec2::Zero();
    ev.centroid_s[j] = state.s[j] + offset;
    ev.velocity_s[j] =
        SaturateVelocity(params.AdversaryGain(j) * offset, params.adversary_max_speed);
    const double weight =
        params.adversary_gain_weight.empty() ? 1.0 : params.adversary_gain_weight[j];
    if (ps.covariances.empty()) {
      const double inv_var = 1.0 / (params.sigma[j] * params.sigma[j]);
      ev.grad_H_s[j] = w * inv_var * offset;
      adversaries_sum += weight * w * inv_var * offset.squaredNorm();
    } else {
      const Vec2 scaled = ps.covariances[j].precision * offset;  // Sigma_j^{-1} (c^s_j - s_j)
      ev.grad_H_s[j] = w * scaled;
      adversaries_sum += weight * w * offset.dot(scaled);
    }
    dHdt_adversaries += ev.grad_H_s[j].dot(ev.velocity_s[j]);
  }
  ev.H = H;
  if (params.HasSpeedLimit()) {
    ev.dHdt_agents = dHdt_agents;
    ev.dHdt_adversaries = dHdt_adversaries;
  } else {  // the closed forms, exact without a limit
    ev.dHdt_agents = -2.0 * params.k_p * agents_sum;
    ev.dHdt_adversaries = params.k_s * adversaries_sum;
  }
  if (agents_sum > 0.0) {
    ev.lyapunov_ratio = adversaries_sum / (2.0 * agents_sum);
  } else {
    ev.lyapunov_ratio = adversaries_sum > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
  }
}

}  // namespace

Vec2 SaturateVelocity(const Vec2& u, double max_speed) {
  const double speed = u.norm();
  if (!(speed > max_speed)) return u;
  return (max_speed / speed) * u;
}

Eigen::VectorXd GameState::Flatten() const {
  Eigen::VectorXd x(2 * (p.size() + s.size()));
  int k = 0;
  for (const Vec2& v : p) {
    x[k++] = v.x();
    x[k++] = v.y();
  }
  for (const Vec2& v : s) {
    x[k++] = v.x();
    x[k++] = v.y();
  }
  return x;
}

GameState GameState::Unflatten(const Eigen::VectorXd& x, int M, int N) {
  if (x.size() != 2 * (M + N)) {
    throw std::invalid_argument("state vector has the wrong size");
  }
  GameState state;
  state.p.resize(M);
  state.s.resize(N);
  for (int i = 0; i < M; ++i) state.p[i] = Vec2(x[2 * i], x[2 * i + 1]);
  for (int j = 0; j < N; ++j) state.s[j] = Vec2(x[2 * (M + j)], x[2 * (M + j) + 1]);
  return state;
}

struct GameEvaluator::Workspace {
  PassBuffers buffers;
};

GameEvaluator::GameEvaluator() : workspace_(std::make_unique<Workspace>()) {}
GameEvaluator::~GameEvaluator() = default;
GameEvaluator::GameEvaluator(GameEvaluator&&) noexcept = default;
GameEvaluator& GameEvaluator::operator=(GameEvaluator&&) noexcept = default;

void GameEvaluator::Evaluate(const GameParameters& params,
                             const GameState& state,
                             GameEvaluation& ev) {
  CheckSizes(params, state);
  PassBuffers& buffers = workspace_->buffers;
  internal::ComputeClippedVoronoi(
      params.domain, state.p, internal::VoronoiOptions{}, buffers.voronoi, ev.cells);
  Passes ps(params, state, ev.cells, buffers);
  IntegrateFirstPairs(ps);
  const double sigma_max = *std::max_element(ps.tail_sigma.begin(), ps.tail_sigma.end());
  ps.per_cell.resize(ps.M);  // each list overwritten by ListCellPairs
  const PassShape shape = ShapeOf(ps.M, ps.M);
  const bool one_chunk = shape.chunk >= ps.M;  // on this thread only (RunPass)
  RunPass(ps.M, shape, [&](int begin, int end) {
    if (one_chunk) {
      for (int i = begin; i < end; ++i) {
        ListCellPairs(ps, sigma_max, i, ps.per_cell[i], ps.matches, ps.candidates);
      }
      return;
    }
    std::vector<std::pair<std::uint32_t, double>> matches;
    std::vector<int> candidates;
    for (int i = begin; i < end; ++i) {
      ListCellPairs(ps, sigma_max, i, ps.per_cell[i], matches, candidates);
    }
  });
  if (!params.importance.empty()) {
    ps.importance.resize(ps.M);
    RunPass(ps.M, shape, [&](int begin, int end) {
      for (int i = begin; i < end; ++i) {
        ps.importance[i] =
            internal::ImportanceOverCell(params.importance, ev.cells[i].vertices, state.p[i]);
      }
    });
  } else {
    ps.importance.clear();  // Reduce adds the importance only when present
  }
  IntegrateListedPairs(ps);
  Reduce(ps, ev);
}

GameEvaluation GameEvaluator::Evaluate(const GameParameters& params, const GameState& state) {
  GameEvaluation ev;
  Evaluate(params, state, ev);
  return ev;
}

namespace {

// The evaluator of the calling thread, and a GameEvaluation to evaluate
// into, for EvaluateGame and GameField. A call made while the thread's
// evaluator is in use (a nested evaluation) gets a fresh one.
struct ThreadEvaluator {
  GameEvaluator evaluator;
  GameEvaluation scratch;
  bool busy = false;
};

ThreadEvaluator& ThisThreadEvaluator() {
  thread_local ThreadEvaluator mine;
  return mine;
}

template <class F>
auto WithThreadEvaluator(const F& f) {
  ThreadEvaluator& mine = ThisThreadEvaluator();
  if (mine.busy) {
    ThreadEvaluator fresh;
    return f(fresh);
  }
  struct Busy {
    explicit Busy(bool& flag) : flag_(flag) { flag_ = true; }
    ~Busy() { flag_ = false; }
    Busy(const Busy&) = delete;
    Busy& operator=(const Busy&) = delete;
    bool& flag_;
  } busy(mine.busy);
  return f(mine);
}

}  // namespace

GameEvaluation EvaluateGame(const GameParameters& params, const GameState& state) {
  return WithThreadEvaluator([&](ThreadEvaluator& thread) {
    GameEvaluation ev;
    thread.evaluator.Evaluate(params, state, ev);
    return ev;
  });
}

Eigen::VectorXd GameField(const GameParameters& params, const GameState& state) {
  return WithThreadEvaluator([&](ThreadEvaluator& thread) {
    GameEvaluation& ev = thread.scratch;
    thread.evaluator.Evaluate(params, state, ev);
    const int M = state.M();
    const int N = state.N();
    Eigen::VectorXd f(2 * (M + N));
    for (int i = 0; i < M; ++i) f.segment<2>(2 * i) = ev.velocity_p[i];
    for (int j = 0; j < N; ++j) f.segment<2>(2 * (M + j)) = ev.velocity_s[j];
    return f;
  });
}

}  // namespace covgame
