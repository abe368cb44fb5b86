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
