// Scenario files (TOML): domain, teams, gains, sigma, simulation options.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "covgame/dynamics/simulation.h"
#include "covgame/game/game.h"

namespace covgame {

// A user-input error: the message is one line that names the file (or flag),
// the key and what to fix. The CLI prints it and exits with code 2.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// simulation.path_tolerance when the scenario does not give it, times the
// domain's diameter. A deviation bound alone leaves corners: a bend of
// radius R drawn within d has chords of length sqrt(8 R d), which turn by
// sqrt(8 d / R). At 1e-5 the paper's gamma = 3 run draws 118 path points
// (trajectory.csv has 7574 rows) whose segments longer than 1/300 of the
// domain turn by at most 1.7 degrees; at 1e-3 (25 points) by up to 111,
// and the curves looked polygonal.
inline constexpr double kDefaultPathToleranceRel = 1e-5;

struct Scenario {
  std::string source;  // file name as given by the user
  GameParameters params;
  GameState initial;
  SimulationOptions simulation;
};

// "KEY=VALUE" overrides of scalar keys, e.g. {"adversaries.sigma", "60"}.
using ScenarioOverrides = std::vector<std::pair<std::string, std::string>>;

// Parses and validates a scenario file; applies overrides before validation.
// Throws ScenarioError for every invalid input (see the key table in README).
Scenario LoadScenario(const std::string& path, const ScenarioOverrides& overrides = {});

// Same, from TOML text; `source` is used in messages.
Scenario ParseScenario(const std::string& toml_text,
                       const std::string& source,
                       const ScenarioOverrides& overrides = {});

}  // namespace covgame
