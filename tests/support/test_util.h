// Shared test helpers: matrix comparison with named tolerances (the
// finite-difference checker is covgame/analysis/finite_difference.h).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "covgame/game/game.h"

namespace covgame::testing {

// The paper's 3-vs-3 initial state (Section 5.1).
inline GameState PaperState() {
  GameState st;
  st.p = {Vec2(33, 17), Vec2(45, 35), Vec2(54, 10)};
  st.s = {Vec2(100, 32), Vec2(45, 33), Vec2(69, 89)};
  return st;
}

// M agents and N adversaries uniform in [0.02, 0.98] side squared.
inline GameState RandomState(int M, int N, double side, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.02 * side, 0.98 * side);
  GameState st;
  for (int i = 0; i < M; ++i) st.p.emplace_back(u(rng), u(rng));
  for (int j = 0; j < N; ++j) st.s.emplace_back(u(rng), u(rng));
  return st;
}

// Tolerances used across the suite, each with its reason.
// kExact: closed-form results against an independent reference computed in
//   extended precision; a few hundred ulps of double covers the rounding of
//   the closed forms and their cancellation in well-conditioned cases.
inline constexpr double kExact = 1e-12;
// kFiniteDifference: central differences with step h ~ eps^(1/3) x scale have
//   truncation + rounding error ~ eps^(2/3) ~ 4e-11 relative, amplified by
//   curvature; 1e-6 leaves margin while still catching any wrong term.
inline constexpr double kFiniteDifference = 1e-6;

enum class Mode { kRelative, kAbsolute };

// |a - b| <= tol * (mode == kRelative ? max(1, max|b|) ... ) element-wise.
// Relative mode scales by the largest magnitude of the expected matrix (so
// components that vanish by symmetry are compared at the tensor's scale).
inline ::testing::AssertionResult CompareMatrices(const Eigen::MatrixXd& actual,
                                                  const Eigen::MatrixXd& expected,
                                                  double tol,
                                                  Mode mode = Mode::kRelative,
                                                  double floor = 0.0) {
  if (actual.rows() != expected.rows() || actual.cols() != expected.cols()) {
    return ::testing::AssertionFailure()
           << "size mismatch " << actual.rows() << "x" << actual.cols() << " vs " << expected.rows()
           << "x" << expected.cols();
  }
  const double scale = mode == Mode::kRelative ? expected.cwiseAbs().maxCoeff() : 1.0;
  for (int r = 0; r < actual.rows(); ++r) {
    for (int c = 0; c < actual.cols(); ++c) {
      const double a = actual(r, c), e = expected(r, c);
      if (std::isnan(a) != std::isnan(e)) {
        return ::testing::AssertionFailure() << "NaN mismatch at (" << r << "," << c << ")";
      }
      if (std::isnan(a)) continue;
      const double err = std::abs(a - e);
      if (err > tol * scale && err > floor) {
        std::ostringstream os;
        os.precision(17);
        os << "entry (" << r << "," << c << "): actual " << a << " expected " << e << " error "
           << err << " > " << tol << " x scale " << scale << "\nactual:\n"
           << actual << "\nexpected:\n"
           << expected;
        return ::testing::AssertionFailure() << os.str();
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// Compares two square (2M+2N) matrices of the game block by block (pp, ps,
// sp, ss), each block relative to its own largest entry, with an absolute
// floor of floor_fraction times the whole matrix's largest entry.
inline ::testing::AssertionResult CompareGameBlocks(const Eigen::MatrixXd& actual,
                                                    const Eigen::MatrixXd& expected,
                                                    int M,
                                                    int N,
                                                    double tol,
                                                    double floor_fraction) {
  const double floor = floor_fraction * expected.cwiseAbs().maxCoeff();
  const int offsets[2] = {0, 2 * M};
  const int sizes[2] = {2 * M, 2 * N};
  const char* names[2] = {"p", "s"};
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) {
      auto result = CompareMatrices(actual.block(offsets[r], offsets[c], sizes[r], sizes[c]),
                                    expected.block(offsets[r], offsets[c], sizes[r], sizes[c]),
                                    tol,
                                    Mode::kRelative,
                                    floor);
      if (!result) {
        return ::testing::AssertionFailure()
               << "block " << names[r] << names[c] << ": " << result.message();
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// dH/dx = [dH/dp_1; ...; dH/ds_N] from EvaluateGame, in the flat layout.
inline Eigen::VectorXd GameGradient(const GameParameters& params, const GameState& state) {
  const GameEvaluation ev = EvaluateGame(params, state);
  Eigen::VectorXd g(2 * (state.M() + state.N()));
  for (int i = 0; i < state.M(); ++i) g.segment<2>(2 * i) = ev.grad_H_p[i];
  for (int j = 0; j < state.N(); ++j) g.segment<2>(2 * (state.M() + j)) = ev.grad_H_s[j];
  return g;
}

}  // namespace covgame::testing
