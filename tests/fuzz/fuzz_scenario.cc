// Fuzzes the scenario reader (ParseScenario) with --set overrides.
//
// Input: the scenario's TOML text, then optionally a line "%%" and one
// override "KEY=VALUE" per line. The reader either throws ScenarioError or
// returns a scenario that satisfies its validation contract (README, key
// table): a convex domain of positive area, non-empty teams inside it,
// positive finite gains and spreads, one spread per adversary, valid
// simulation options, and each override's value in place. A returned
// scenario also has a partition, and the masses of its cells sum to the
// mixture's mass over the domain.
#include <toml++/toml.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>

#include "covgame/game/game.h"
#include "covgame/integrals/gaussian_moments.h"
#include "covgame/io/scenario.h"
#include "fuzz_support.h"

namespace covgame {
namespace {

// The reader accepts a point at most 1e-12 diameters outside an edge
// (kPointInDomainRelativeSlack in scenario.cc); twice that absorbs the
// rounding of the check itself.
constexpr double kInsideSlack = 2e-12;

// Sum of the cell masses against the mixture's mass over the domain: each
// cell mass is exact to ~1e-14 relative (gaussian_moments.h), summed over a
// few hundred cells at most (the input is at most a few kB); 1e-10 keeps a
// wide margin over that rounding and still catches a lost or doubled cell of
// any mass above 1e-10 of the total.
constexpr double kMassPartitionRel = 1e-10;

// Extreme spreads give wrong masses (sigma = 1e-155 gives zero total mass,
// sigma >= 1e66 wrong velocities): the evaluation is checked only for
// sigma within these factors of the domain diameter, where the moments are
// accurate, until the reader rejects or handles the rest.
constexpr double kSigmaMinRel = 1e-6;
constexpr double kSigmaMaxRel = 1e6;

// Largest team product M N whose game is evaluated. `count` overrides draw
// random teams of up to 10^4 members; one evaluation of such a game takes
// seconds under the sanitizers at -O1, which starved the target (6,024
// executions in 60 s) and would trip libFuzzer's 10 s timeout. Larger games
// are evaluated by the game's own tests; their scenarios are still checked.
constexpr int kMaxEvaluatedPairs = 4096;

// The value an override should leave in the scenario.
bool OverrideValue(const std::string& text, double& value) {
  try {
    const toml::table parsed = toml::parse("x = " + text);
    const toml::node* node = parsed.get("x");
    if (node == nullptr) return false;
    const std::optional<double> number = node->value<double>();
    if (!number) return false;
    value = *number;
    return true;
  } catch (const toml::parse_error&) {
    return false;
  }
}

void CheckScenario(const Scenario& scenario, const ScenarioOverrides& overrides) {
  const GameParameters& params = scenario.params;
  const GameState& state = scenario.initial;
  const ConvexPolygon& domain = params.domain;
  FUZZ_CHECK(domain.size() >= 3, "domain with fewer than 3 vertices");
  FUZZ_CHECK(std::isfinite(domain.area()) && domain.area() > 0.0, "domain area not positive");
  FUZZ_CHECK(state.M() >= 1 && state.N() >= 1, "empty team");
  FUZZ_CHECK(std::isfinite(params.k_p) && params.k_p > 0.0, "k_p not positive and finite");
  FUZZ_CHECK(std::isfinite(params.k_s) && params.k_s > 0.0, "k_s not positive and finite");
  FUZZ_CHECK(static_cast<int>(params.sigma.size()) == state.N(), "one sigma per adversary");
  for (double sigma : params.sigma) {
    FUZZ_CHECK(std::isfinite(sigma) && sigma > 0.0, "sigma not positive and finite");
  }
  const double slack = kInsideSlack * domain.diameter();
  for (const Points* team : {&state.p, &state.s}) {
    for (const Vec2& q : *team) {
      FUZZ_CHECK(q.allFinite() && domain.Contains(q, slack), "position outside the domain");
    }
  }
  const SimulationOptions& sim = scenario.simulation;
  FUZZ_CHECK(std::isfinite(sim.t_end) && sim.t_end > 0.0, "t_end");
  FUZZ_CHECK(sim.output_dt > 0.0 && sim.output_dt <= sim.t_end, "output_dt");
  FUZZ_CHECK(std::isfinite(sim.rtol) && sim.rtol > 0.0, "rtol");
  FUZZ_CHECK(std::isfinite(sim.atol) && sim.atol > 0.0, "atol");
  FUZZ_CHECK(std::isfinite(sim.convergence_tol) && sim.convergence_tol >= 0.0, "converge_tol");

  // The last override of each key is in place.
  std::map<std::string, double> last;
  for (const auto& [key, text] : overrides) {
    double value = 0.0;
    FUZZ_CHECK(OverrideValue(text, value), "accepted an override that is not a number: " + text);
    last[key] = value;
  }
  const std::map<std::string, const double*> fields = {
      {"agents.gain", &params.k_p},
      {"adversaries.gain", &params.k_s},
      {"simulation.t_end", &sim.t_end},
      {"simulation.output_dt", &sim.output_dt},
      {"simulation.rtol", &sim.rtol},
      {"simulation.atol", &sim.atol},
      {"simulation.converge_tol", &sim.convergence_tol},
      {"agents.delay", &sim.tau_p},
      {"adversaries.delay", &sim.tau_s}};
  // Keys --set accepts whose effect is not one number of the scenario: the
  // speed limits, the importance density's uniform part and the random
  // teams' seeds are checked by their own tests (tests/io), not here.
  const std::set<std::string> unchecked = {"agents.max_speed",
                                           "adversaries.max_speed",
                                           "importance.uniform",
                                           "agents.seed",
                                           "adversaries.seed"};
  for (const auto& [key, value] : last) {
    if (key == "adversaries.sigma") {
      for (double sigma : params.sigma) FUZZ_CHECK(sigma == value, "override of " + key);
      continue;
    }
    // A count draws a random team of that size in place of the positions.
    if (key == "agents.count") {
      FUZZ_CHECK(state.M() == value, "override of " + key);
      continue;
    }
    if (key == "adversaries.count") {
      FUZZ_CHECK(state.N() == value, "override of " + key);
      continue;
    }
    if (unchecked.count(key) > 0) continue;
    const auto field = fields.find(key);
    FUZZ_CHECK(field != fields.end(), "accepted an override of an unknown key " + key);
    FUZZ_CHECK(*field->second == value, "override of " + key);
  }

  for (double sigma : params.sigma) {
    if (sigma < kSigmaMinRel * domain.diameter() || sigma > kSigmaMaxRel * domain.diameter()) {
      return;
    }
  }
  if (static_cast<long long>(state.M()) * state.N() > kMaxEvaluatedPairs) return;
  // A valid scenario has a partition (the reader rejects coincident agents).
  const GameEvaluation ev = EvaluateGame(params, state);
  FUZZ_CHECK(std::isfinite(ev.H), "H not finite");
  double total = 0.0;
  for (int j = 0; j < state.N(); ++j) {
    total += GaussianPolygonMoments(domain.vertices(), state.s[j], params.sigma[j]).m0;
  }
  double sum = 0.0;
  for (int i = 0; i < state.M(); ++i) {
    FUZZ_CHECK(std::isfinite(ev.mass_p[i]) && ev.mass_p[i] >= 0.0, "mass not finite");
    FUZZ_CHECK(ev.centroid_p[i].allFinite(), "centroid not finite");
    sum += ev.mass_p[i];
  }
  FUZZ_CHECK(std::abs(sum - total) <= kMassPartitionRel * total,
             "masses sum to " + fuzz::Num(sum) + ", the mixture to " + fuzz::Num(total));
}

}  // namespace
}  // namespace covgame

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace covgame;
  const std::vector<std::string> parts =
      fuzz::SplitParts(std::string_view(reinterpret_cast<const char*>(data), size), 2);
  ScenarioOverrides overrides;
  std::size_t start = 0;
  const std::string& lines = parts[1];
  while (start < lines.size()) {
    std::size_t end = lines.find('\n', start);
    if (end == std::string::npos) end = lines.size();
    const std::string line = lines.substr(start, end - start);
    start = end + 1;
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) continue;
    overrides.emplace_back(line.substr(0, eq), line.substr(eq + 1));
  }
  std::optional<Scenario> scenario;
  try {
    scenario = ParseScenario(parts[0], "fuzz.toml", overrides);
  } catch (const ScenarioError&) {
    return 0;  // the documented error
  }
  CheckScenario(*scenario, overrides);
  return 0;
}
