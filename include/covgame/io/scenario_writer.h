// Scenario files written back: a game state and its parameters as the TOML
// text that LoadScenario / ParseScenario (scenario.h) read.
#pragma once

#include <string>

#include "covgame/dynamics/simulation.h"
#include "covgame/game/game.h"
#include "covgame/io/scenario.h"

namespace covgame {

// The scenario file for `params`, the initial state `state` and the
// simulation options (t_end, output_dt, rtol, atol, converge_tol and the
// delays tau_p, tau_s; the other SimulationOptions fields have no scenario
// key and are not written). Per-member gains are written as lists of the
// gains k w_i, speed limits, delays and the importance table only when set.
//
// Every number is written with the fewest significant digits (at most 17)
// that read back to the same double, so ParseScenario(ScenarioToToml(...))
// gives bit-identical parameters and state. sigma is one number when every
// adversary has the same, else one per adversary. `comment`, if not empty,
// becomes the leading comment lines ('#' is prepended to each line).
//
// Throws std::invalid_argument when the input is not a valid scenario: M = 0
// or N = 0, sigma.size() != N, a non-finite number, or a domain with fewer
// than 3 vertices (the reader would reject the text).
std::string ScenarioToToml(const GameParameters& params,
                           const GameState& state,
                           const SimulationOptions& simulation,
                           const std::string& comment = "");

// Same, for a loaded scenario (its initial state).
std::string ScenarioToToml(const Scenario& scenario, const std::string& comment = "");

}  // namespace covgame
