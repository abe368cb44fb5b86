// Fuzzes the sweep-file reader (ParseSweep) over a fuzzed base scenario.
//
// Input: the base scenario's TOML text, a line "%%", the sweep file's TOML
// text; the base is written as base.toml next to the sweep file. The reader
// either throws ScenarioError (the documented error) or returns a spec whose
// every run has one value per swept key and builds: BuildRunScenario (or
// BuildReducedRun for task = "reduced") succeeds for every index, with
// positive finite gains and spreads, one spread per adversary, and (reduced)
// a proper interval with both players inside it.
#include <toml++/toml.h>

#include <cmath>
#include <cstdint>
#include <string>

#include "covgame/io/sweep_file.h"
#include "fuzz_support.h"
#include "skipped_inputs.h"

namespace covgame {
namespace {

// The base must be the fuzzed base.toml: any other path reads a file of the
// machine (a device such as /dev/zero is read without a size limit, and a
// FIFO blocks).
bool NamesOtherBase(const std::string& sweep_text) {
  try {
    const toml::table root = toml::parse(sweep_text);
    const toml::node* base = root.get("base");
    return base != nullptr && base->value<std::string>() != std::optional<std::string>("base.toml");
  } catch (const toml::parse_error&) {
    return false;
  }
}

void CheckSpec(const SweepSpec& spec) {
  FUZZ_CHECK(spec.size() >= 1, "no runs");
  for (int i = 0; i < spec.size(); ++i) {
    FUZZ_CHECK(spec.values[i].size() == spec.keys.size(), "run without one value per key");
    if (spec.task == SweepTask::kReduced) {
      const ReducedRun run = BuildReducedRun(spec, i);
      const ReducedGameParameters& p = run.params;
      FUZZ_CHECK(std::isfinite(p.a) && std::isfinite(p.b) && p.a < p.b, "interval");
      FUZZ_CHECK(std::isfinite(p.sigma) && p.sigma > 0.0, "sigma");
      FUZZ_CHECK(std::isfinite(p.k_p) && p.k_p > 0.0 && std::isfinite(p.k_s) && p.k_s > 0.0,
                 "gains");
      FUZZ_CHECK(run.p0 >= p.a && run.p0 <= p.b && run.s0 >= p.a && run.s0 <= p.b,
                 "player outside the interval");
      continue;
    }
    const Scenario scenario = BuildRunScenario(spec, i);
    const GameParameters& params = scenario.params;
    FUZZ_CHECK(static_cast<int>(params.sigma.size()) == scenario.initial.N(), "one sigma each");
    for (double sigma : params.sigma) FUZZ_CHECK(std::isfinite(sigma) && sigma > 0.0, "sigma");
    FUZZ_CHECK(std::isfinite(params.k_p) && params.k_p > 0.0 && std::isfinite(params.k_s) &&
                   params.k_s > 0.0,
               "gains");
    FUZZ_CHECK(scenario.initial.M() >= 1 && scenario.initial.N() >= 1, "empty team");
  }
}

}  // namespace
}  // namespace covgame

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace covgame;
  const std::vector<std::string> parts =
      fuzz::SplitParts(std::string_view(reinterpret_cast<const char*>(data), size), 2);
  const std::string& base = parts[0];
  const std::string& sweep = parts[1];
  if (fuzz::IsLargeSweep(sweep) || NamesOtherBase(sweep)) return 0;
  const fuzz::ScratchDir& dir = fuzz::Scratch();
  dir.Write("base.toml", base);
  SweepSpec spec;
  try {
    spec = ParseSweep(sweep, "fuzz-sweep.toml", dir.path().string());
  } catch (const ScenarioError&) {
    return 0;
  }
  CheckSpec(spec);
  return 0;
}
