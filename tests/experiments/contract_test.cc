// The library's contract on degenerate input, entry point by entry point:
// every public call either returns (and then a success status carries only
// finite numbers) or throws the exception its header documents. Never a
// crash, never a NaN reported as success. The states: coincident agents,
// agents and adversaries outside the domain, N = 0, M = 1, NaN coordinates,
// sigma at the limits of the accepted range and beyond, mismatched sizes.
// This is the contract the language bindings expose.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "covgame/analysis/continuation.h"
#include "covgame/analysis/equilibrium.h"
#include "covgame/analysis/periodic_orbit.h"
#include "covgame/analysis/pipeline.h"
#include "covgame/dynamics/autonomous_system.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/experiments/sweep.h"
#include "covgame/game/derivatives.h"
#include "covgame/game/game.h"
#include "covgame/io/scenario.h"
#include "covgame/io/sweep_file.h"
#include "support/paper_cases.h"

namespace covgame {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

ConvexPolygon Square() { return ConvexPolygon({{0, 0}, {150, 0}, {150, 150}, {0, 150}}); }

GameParameters Params(std::vector<double> sigma) {
  return GameParameters{Square(), 3.0, 1.0, std::move(sigma)};
}

// One degenerate case: parameters and a state.
struct Case {
  std::string name;
  GameParameters params;
  GameState state;
};

std::vector<Case> DegenerateCases() {
  const Points agents = {{33, 17}, {45, 35}, {54, 10}};
  const Points adversaries = {{100, 32}, {45, 33}};
  std::vector<Case> cases;
  cases.push_back({"coincident agents", Params({20, 20}), {{{33, 17}, {33, 17}}, adversaries}});
  cases.push_back({"agent outside", Params({20, 20}), {{{33, 17}, {-5, 40}}, adversaries}});
  cases.push_back({"adversary outside", Params({20, 20}), {agents, {{100, 32}, {400, 400}}}});
  cases.push_back({"no adversaries (N = 0)", Params({}), {agents, {}}});
  cases.push_back({"no agents (M = 0)", Params({20, 20}), {{}, adversaries}});
  cases.push_back({"one agent (M = 1)", Params({20, 20}), {{{75, 75}}, adversaries}});
  cases.push_back({"NaN agent", Params({20, 20}), {{{33, 17}, {kNaN, 40}}, adversaries}});
  cases.push_back({"NaN adversary", Params({20, 20}), {agents, {{kNaN, 32}, {45, 33}}}});
  cases.push_back({"sigma size mismatch", Params({20}), {agents, adversaries}});
  cases.push_back({"sigma 0", Params({0, 20}), {agents, adversaries}});
  cases.push_back({"sigma NaN", Params({kNaN, 20}), {agents, adversaries}});
  cases.push_back({"sigma 1e-310", Params({1e-310, 20}), {agents, adversaries}});
  cases.push_back({"sigma 1e-155", Params({1e-155, 20}), {agents, adversaries}});
  const double diameter = Square().diameter();
  cases.push_back({"sigma at the lower limit",
                   Params({kMinSigmaToDiameter * diameter, 20}),
                   {agents, adversaries}});
  cases.push_back({"sigma at the upper limit",
                   Params({kMaxSigmaToDiameter * diameter, 20}),
                   {agents, adversaries}});
  cases.push_back({"sigma just below the range",
                   Params({0.99 * kMinSigmaToDiameter * diameter, 20}),
                   {agents, adversaries}});
  cases.push_back({"sigma 1e130", Params({1e130, 20}), {agents, adversaries}});
  cases.push_back({"sigma inf", Params({INFINITY, 20}), {agents, adversaries}});
  GameParameters huge_gain = Params({20, 20});
  huge_gain.k_s = 1e308;
  cases.push_back({"gain 1e308", huge_gain, {agents, adversaries}});
  GameParameters top_gain = Params({20, 20});
  top_gain.k_p = kMaxGain;
  cases.push_back({"gain at the upper limit", top_gain, {agents, adversaries}});
  GameParameters nan_gain = Params({20, 20});
  nan_gain.k_p = kNaN;
  cases.push_back({"gain NaN", nan_gain, {agents, adversaries}});
  return cases;
}

bool AllFinite(const Eigen::MatrixXd& m) { return m.allFinite(); }
bool AllFinite(const Points& points) {
  for (const Vec2& q : points) {
    if (!q.allFinite()) return false;
  }
  return true;
}
bool AllFinite(const GameEvaluation& e) {
  bool ok = std::isfinite(e.H) && std::isfinite(e.dHdt_agents) &&
            std::isfinite(e.dHdt_adversaries) && !std::isnan(e.lyapunov_ratio) &&
            AllFinite(e.centroid_p) && AllFinite(e.centroid_s) && AllFinite(e.velocity_p) &&
            AllFinite(e.velocity_s);
  for (double m : e.mass_p) ok = ok && std::isfinite(m);
  return ok;
}

// Runs `call`; success when it returns true (its result honours the
// contract) or throws one of the documented exception types.
::testing::AssertionResult HonoursContract(const std::function<bool()>& call) {
  try {
    if (call()) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "returned a success carrying non-finite numbers";
  } catch (const std::invalid_argument&) {
    return ::testing::AssertionSuccess();
  } catch (const std::domain_error&) {
    return ::testing::AssertionSuccess();
  } catch (const std::exception& error) {
    return ::testing::AssertionFailure()
           << "threw an undocumented " << typeid(error).name() << ": " << error.what();
  }
}

SimulationOptions ShortRun() {
  SimulationOptions options;
  options.t_end = 2.0;
  options.output_dt = 0.5;
  return options;
}

TEST(LibraryContractTest, GameEvaluationAndDerivatives) {
  for (const Case& c : DegenerateCases()) {
    SCOPED_TRACE(c.name);
    EXPECT_TRUE(HonoursContract([&] { return AllFinite(EvaluateGame(c.params, c.state)); }));
    EXPECT_TRUE(HonoursContract([&] { return AllFinite(GameField(c.params, c.state)); }));
    EXPECT_TRUE(HonoursContract([&] { return AllFinite(FieldJacobian(c.params, c.state)); }));
    EXPECT_TRUE(HonoursContract([&] { return AllFinite(HessianH(c.params, c.state)); }));
  }
}

TEST(LibraryContractTest, Simulate) {
  for (const Case& c : DegenerateCases()) {
    SCOPED_TRACE(c.name);
    EXPECT_TRUE(HonoursContract([&] {
      const SimulationResult run = Simulate(c.params, c.state, ShortRun());
      if (run.status == SimulationStatus::kFailed) return !run.reason.empty();
      bool ok = run.x_final.allFinite() && !run.samples.empty();
      for (const TrajectorySample& sample : run.samples) {
        ok = ok && sample.x.allFinite() && std::isfinite(sample.H) &&
             !std::isnan(sample.lyapunov_ratio);
      }
      return ok;
    }));
  }
}

TEST(LibraryContractTest, AnalyzeGameAndNewton) {
  for (const Case& c : DegenerateCases()) {
    SCOPED_TRACE(c.name);
    AnalysisOptions options;
    options.gamma_points = 8;
    auto analysis_ok = [](const AnalysisResult& result) {
      if (result.newton.status != NewtonStatus::kConverged) return !result.evaluation.has_value();
      return result.evaluation && AllFinite(*result.evaluation) && result.eigenvalues.allFinite();
    };
    EXPECT_TRUE(HonoursContract([&] {
      return analysis_ok(AnalyzeGame(c.params, c.state, ShortRun(), std::nullopt, options));
    }));
    EXPECT_TRUE(HonoursContract(
        [&] { return analysis_ok(AnalyzeGame(c.params, c.state, ShortRun(), c.state, options)); }));
    EXPECT_TRUE(HonoursContract([&] {
      const NewtonResult newton = SolveEquilibrium(c.params, c.state);
      return newton.status != NewtonStatus::kConverged ||
             (AllFinite(newton.state.p) && AllFinite(newton.state.s));
    }));
    EXPECT_TRUE(HonoursContract([&] {
      ClassifyNash(c.params, c.state);
      return true;
    }));
  }
}

TEST(LibraryContractTest, PeriodicOrbitsAndContinuation) {
  for (const Case& c : DegenerateCases()) {
    SCOPED_TRACE(c.name);
    const Eigen::VectorXd x = c.state.Flatten();
    // Cheap settings: the contract is about the outcome's kind, not accuracy.
    FlowOptions flow;
    flow.rtol = flow.atol = 1e-6;
    flow.max_steps = 2000;
    ShootingOptions shooting;
    shooting.flow = flow;
    shooting.max_iterations = 2;
    shooting.orbit_samples = 8;
    EXPECT_TRUE(HonoursContract([&] {
      const AutonomousSystem system = MakeGameSystem(c.params, c.state.M(), c.state.N());
      const PeriodicOrbitSolution orbit = SolvePeriodicOrbit(system, x, 1.0, shooting);
      return orbit.status != ShootingStatus::kConverged ||
             (orbit.x0.allFinite() && std::isfinite(orbit.period));
    }));
    OrbitContinuationOptions continuation;
    continuation.max_points = 2;
    continuation.flow = flow;
    continuation.max_corrector_iterations = 2;
    EXPECT_TRUE(HonoursContract([&] {
      const SystemFamily family = GameGammaFamily(c.params, c.state.M(), c.state.N());
      Eigen::VectorXd direction = Eigen::VectorXd::Zero(x.size() + 2);
      direction[x.size() + 1] = 1.0;
      const OrbitBranch branch =
          ContinuePeriodicOrbits(family, x, 1.0, 3.0, direction, continuation);
      for (const ContinuationPoint& point : branch.points) {
        if (!point.orbit.x0.allFinite() || !std::isfinite(point.gamma)) return false;
      }
      return true;
    }));
  }
}

TEST(LibraryContractTest, LoadScenarioAndSweepThrowScenarioErrorOnly) {
  const std::vector<std::string> bad = {
      "",
      "[domain]\nvertices = [[0,0],[1,0],[1,1],[0,1]]\n[agents]\npositions = [[0.5,0.5],[0.5,0.5]]"
      "\ngain = 1\n[adversaries]\npositions = [[0.5,0.5]]\ngain = 1\nsigma = 1\n",
      "[domain]\nvertices = [[0,0],[1,0],[1,1],[0,1]]\n[agents]\npositions = [[nan,0.5]]"
      "\ngain = 1\n[adversaries]\npositions = [[0.5,0.5]]\ngain = 1\nsigma = 1e-310\n",
      "[domain]\nvertices = [[0,0],[1,0],[1,1],[0,1]]\n[agents]\npositions = [[0.5,0.5]]"
      "\ngain = 1\n[adversaries]\npositions = []\ngain = 1\nsigma = 1\n",
  };
  for (const std::string& text : bad) {
    EXPECT_THROW(ParseScenario(text, "contract.toml"), ScenarioError) << text;
  }
  EXPECT_THROW(LoadScenario("/nonexistent/contract.toml"), ScenarioError);
  EXPECT_THROW(ParseSweep("base = 3\n", "sweep.toml", testing::kExamplesDir), ScenarioError);
  // A run of a sweep never throws: invalid values give status "invalid".
  const SweepSpec spec = ParseSweep(
      "base = \"paper_3v3_gamma3.toml\"\n[set]\nsimulation.t_end = 1\n[grid]\nagents.gain = [1]\n",
      "sweep.toml",
      testing::kExamplesDir);
  const std::optional<SweepRunResult> run = RunSweepRun(spec, 0);
  ASSERT_TRUE(run.has_value());
}

}  // namespace
}  // namespace covgame
