// The paper's example scenarios as test fixtures, shared by the test files
// that need them.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "covgame/analysis/equilibrium.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/io/scenario.h"

namespace covgame::testing {

// The examples directory of the source tree.
inline const std::string kExamplesDir = std::string(COVGAME_SOURCE_DIR) + "/examples";

// examples/NAME, loaded as the CLI loads it.
inline Scenario PaperScenario(const char* name) { return LoadScenario(kExamplesDir + "/" + name); }

// Equilibrium reached by simulating to ||f|| < 1e-3 and polishing with Newton.
inline NewtonResult PaperEquilibrium(const Scenario& scenario) {
  SimulationOptions options = scenario.simulation;
  options.convergence_tol = 1e-3;
  const SimulationResult run = Simulate(scenario.params, scenario.initial, options);
  EXPECT_EQ(run.status, SimulationStatus::kConverged) << run.reason;
  return SolveEquilibrium(scenario.params, run.final_state);
}

// A small sweep of the paper's 3v3 case: 3 gains x 2 sigmas x 2 agent counts;
// t_end = 2 keeps a run at ~0.1 s. Parse it with directory kExamplesDir.
inline const char* const kSmallSweepText = R"(
base = "paper_3v3_gamma3.toml"
seed = 11
[set]
simulation.t_end = 2.0
[grid]
agents.gain = [1.0, 2.0, 3.0]
adversaries.sigma = { from = 20.0, to = 30.0, count = 2 }
agents.count = [2, 3]
)";

}  // namespace covgame::testing
