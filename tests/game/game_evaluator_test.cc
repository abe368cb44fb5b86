// GameEvaluator: repeated evaluation through kept buffers gives, to the bit,
// what a fresh evaluation gives, whatever the evaluator evaluated before
// (other sizes, densities, importance, speed limits, thread counts), and a
// repeated evaluation of a small game allocates nothing. This file's binary
// replaces the global operator new to count allocations.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "covgame/common/threads.h"
#include "covgame/game/game.h"
#include "support/test_util.h"

namespace {

// Calls of the replaceable allocation functions since the program started.
std::atomic<long> allocations{0};

void* Allocate(std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}

void* AllocateAligned(std::size_t size, std::align_val_t alignment) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t a = static_cast<std::size_t>(alignment);
  // aligned_alloc needs a non-zero multiple of the alignment.
  const std::size_t rounded = size == 0 ? a : (size + a - 1) / a * a;
  if (void* p = std::aligned_alloc(a, rounded)) return p;
  throw std::bad_alloc();
}

}  // namespace

void* operator new(std::size_t size) { return Allocate(size); }
void* operator new[](std::size_t size) { return Allocate(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return Allocate(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return Allocate(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t size, std::align_val_t alignment) {
  return AllocateAligned(size, alignment);
}
void* operator new[](std::size_t size, std::align_val_t alignment) {
  return AllocateAligned(size, alignment);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace covgame {
namespace {

using testing::PaperState;
using testing::RandomState;

GameParameters Square(double side, std::vector<double> sigma) {
  return GameParameters{ConvexPolygon({Vec2(0, 0), Vec2(side, 0), Vec2(side, side), Vec2(0, side)}),
                        3.0,
                        1.0,
                        std::move(sigma)};
}

// Every field of two evaluations is equal (==, so to the bit but for the
// sign of zero; no field here is NaN).
void ExpectIdentical(const GameEvaluation& a, const GameEvaluation& b) {
  ASSERT_EQ(a.cells.size(), b.cells.size());
  for (std::size_t i = 0; i < a.cells.size(); ++i) {
    EXPECT_EQ(a.cells[i].vertices, b.cells[i].vertices) << "cell " << i;
    EXPECT_EQ(a.cells[i].edge_neighbor, b.cells[i].edge_neighbor) << "cell " << i;
    EXPECT_EQ(a.cells[i].edge_domain_side, b.cells[i].edge_domain_side) << "cell " << i;
  }
  EXPECT_EQ(a.H, b.H);
  EXPECT_EQ(a.mass_p, b.mass_p);
  EXPECT_EQ(a.centroid_p, b.centroid_p);
  ASSERT_EQ(a.pairs.size(), b.pairs.size());
  for (std::size_t k = 0; k < a.pairs.size(); ++k) {
    EXPECT_EQ(a.pairs[k].i, b.pairs[k].i) << "pair " << k;
    EXPECT_EQ(a.pairs[k].j, b.pairs[k].j) << "pair " << k;
    EXPECT_EQ(a.pairs[k].m, b.pairs[k].m) << "pair " << k;
    EXPECT_EQ(a.pairs[k].m_hat, b.pairs[k].m_hat) << "pair " << k;
    EXPECT_EQ(a.pairs[k].c_hat, b.pairs[k].c_hat) << "pair " << k;
  }
  EXPECT_EQ(a.weighted_mass_s, b.weighted_mass_s);
  EXPECT_EQ(a.centroid_s, b.centroid_s);
  EXPECT_EQ(a.velocity_p, b.velocity_p);
  EXPECT_EQ(a.velocity_s, b.velocity_s);
  EXPECT_EQ(a.grad_H_p, b.grad_H_p);
  EXPECT_EQ(a.grad_H_s, b.grad_H_s);
  EXPECT_EQ(a.dHdt_agents, b.dHdt_agents);
  EXPECT_EQ(a.dHdt_adversaries, b.dHdt_adversaries);
  EXPECT_EQ(a.lyapunov_ratio, b.lyapunov_ratio);
  EXPECT_EQ(a.underflow_cells, b.underflow_cells);
}

struct Case {
  std::string name;
  GameParameters params;
  GameState state;
};

// Games that exercise every pass and every buffer: the small path (no
// k-d trees) and the tree path, up to 600 cells (parallel passes with two
// or more threads), covariances, an importance density, gain weights and
// speed limits, and cells whose mass underflows. Sizes grow and shrink, and
// each game follows one with different buffer contents.
std::vector<Case> Cases() {
  std::mt19937 rng(11);
  std::vector<Case> cases;
  cases.push_back({"paper 3v3", Square(150.0, {20.0, 20.0, 20.0}), PaperState()});
  cases.push_back(
      {"60x12", Square(150.0, std::vector<double>(12, 8.0)), RandomState(60, 12, 150.0, rng)});
  {
    Case c{"3v3 anisotropic", Square(150.0, {20.0, 20.0, 20.0}), PaperState()};
    Eigen::Matrix2d a;
    a << 900.0, 300.0, 300.0, 250.0;
    c.params.covariance = {
        a, Eigen::Matrix2d(a.transpose() * 0.5), Eigen::Matrix2d::Identity() * 400.0};
    cases.push_back(c);
  }
  cases.push_back(
      {"9v10", Square(150.0, std::vector<double>(10, 12.0)), RandomState(9, 10, 150.0, rng)});
  {
    Case c{"5v2 importance, weights, limits",
           Square(150.0, {15.0, 25.0}),
           RandomState(5, 2, 150.0, rng)};
    c.params.importance.uniform = 1e-5;
    c.params.importance.centers = {Vec2(40, 90)};
    c.params.importance.weights = {0.3};
    c.params.importance.sigma = {18.0};
    c.params.agent_gain_weight = {1.0, 2.0, 0.5, 1.5, 1.0};
    c.params.adversary_gain_weight = {0.7, 1.3};
    c.params.agent_max_speed = 5.0;
    c.params.adversary_max_speed = 2.0;
    cases.push_back(c);
  }
  {
    // Every adversary about 100 sigma from the far cells: their mass
    // underflows to 0 (GameEvaluation::underflow_cells).
    Case c{"4v1 underflow", Square(150.0, {1.0}), GameState{}};
    c.state.p = {Vec2(5, 5), Vec2(140, 140), Vec2(145, 10), Vec2(10, 145)};
    c.state.s = {Vec2(4, 6)};
    cases.push_back(c);
  }
  cases.push_back(
      {"600x20", Square(150.0, std::vector<double>(20, 6.0)), RandomState(600, 20, 150.0, rng)});
  cases.push_back({"3v3 again", Square(150.0, {20.0, 20.0, 20.0}), PaperState()});
  return cases;
}

// One evaluator and one output, reused over every case twice and over
// thread counts 1 and 3, give exactly what a fresh evaluator gives.
TEST(GameEvaluator, ReusedBuffersGiveTheFreshResultBitwise) {
  const std::vector<Case> cases = Cases();
  GameEvaluator reused;
  GameEvaluation out;
  for (const int threads : {1, 3}) {
    SetThreadCount(threads);
    for (int round = 0; round < 2; ++round) {
      for (const Case& c : cases) {
        SCOPED_TRACE(c.name + ", " + std::to_string(threads) + " threads, round " +
                     std::to_string(round));
        const GameEvaluation fresh = GameEvaluator().Evaluate(c.params, c.state);
        reused.Evaluate(c.params, c.state, out);
        ExpectIdentical(fresh, out);
        ExpectIdentical(fresh, EvaluateGame(c.params, c.state));
        const Eigen::VectorXd field = GameField(c.params, c.state);
        for (int i = 0; i < c.state.M(); ++i) {
          EXPECT_EQ(Vec2(field.segment<2>(2 * i)), fresh.velocity_p[i]);
        }
        for (int j = 0; j < c.state.N(); ++j) {
          EXPECT_EQ(Vec2(field.segment<2>(2 * (c.state.M() + j))), fresh.velocity_s[j]);
        }
      }
    }
  }
  SetThreadCount(0);
  // The underflow case does underflow, so its count is tested above.
  EXPECT_GT(GameEvaluator().Evaluate(cases[5].params, cases[5].state).underflow_cells, 0);
}

// An error leaves the evaluator usable: the next evaluation is exact.
TEST(GameEvaluator, UsableAfterAnError) {
  const std::vector<Case> cases = Cases();
  GameEvaluator evaluator;
  GameEvaluation out;
  evaluator.Evaluate(cases[1].params, cases[1].state, out);
  GameState outside = cases[0].state;
  outside.p[1] = Vec2(-50.0, 20.0);
  EXPECT_THROW(evaluator.Evaluate(cases[0].params, outside, out), std::invalid_argument);
  evaluator.Evaluate(cases[0].params, cases[0].state, out);
  ExpectIdentical(GameEvaluator().Evaluate(cases[0].params, cases[0].state), out);
}

// After a first evaluation has sized the buffers, evaluating the same
// small game again, or another state of the same sizes, allocates nothing:
// no k-d tree, no std::function, no per-cell list, no edge cache. The
// states keep every pair on the central-moment route (adversaries within a
// few sigma of every cell), since the route of moments about the site
// builds a scratch polygon (moments_about_point.h); the field evaluation
// allocates only its returned vector, which Eigen takes from malloc, not
// from operator new.
TEST(GameEvaluator, RepeatedSmallEvaluationDoesNotAllocate) {
  SetThreadCount(1);
  const GameParameters params = Square(150.0, {60.0, 60.0, 60.0});
  GameState a = PaperState();
  GameState b = a;
  b.p[0] += Vec2(1.5, -0.5);
  b.s[2] += Vec2(-3.0, 2.0);
  GameEvaluator evaluator;
  GameEvaluation out;
  evaluator.Evaluate(params, a, out);
  evaluator.Evaluate(params, b, out);
  (void)GameField(params, a);
  const long before = allocations.load();
  for (int k = 0; k < 3; ++k) {
    evaluator.Evaluate(params, k % 2 == 0 ? a : b, out);
    (void)GameField(params, k % 2 == 0 ? b : a);
  }
  EXPECT_EQ(allocations.load() - before, 0);
  // The counter counts: one more output allocates its vectors.
  const long counted = allocations.load();
  const GameEvaluation copy = evaluator.Evaluate(params, a);
  EXPECT_GT(allocations.load() - counted, 0);
  ExpectIdentical(copy, out);  // the loop's last evaluation was of `a`
  SetThreadCount(0);
}

}  // namespace
}  // namespace covgame
