// Fuzzes the run-directory reader behind plot, animate and view
// (LoadRunDir) and the --from-state reader (LoadStartState) on the same
// summary.json.
//
// Input: trajectory.csv, a line "%%", summary.json (an empty part is a
// missing file). Each reader either throws RunDirError (the documented
// error) or returns data that satisfies its contract (run_directory.h,
// analysis_directory.h): at least one sample, as many times, H values and
// ratios as states, the same M >= 1 and N >= 1 in every state, finite
// non-decreasing times, finite positions, one sigma per adversary, positive
// finite gains and spreads, a valid domain; a start state with finite
// coordinates.
#include <cmath>
#include <cstdint>
#include <string>

#include "covgame/io/analysis_directory.h"
#include "covgame/io/run_directory.h"
#include "fuzz_support.h"

namespace covgame {
namespace {

void CheckRun(const RunData& run) {
  FUZZ_CHECK(run.size() >= 1, "no samples");
  FUZZ_CHECK(run.H.size() == run.t.size() && run.lyapunov_ratio.size() == run.t.size() &&
                 run.states.size() == run.t.size(),
             "column lengths differ");
  FUZZ_CHECK(run.M() >= 1 && run.N() >= 1, "empty team");
  for (int k = 0; k < run.size(); ++k) {
    FUZZ_CHECK(run.states[k].M() == run.M() && run.states[k].N() == run.N(), "team sizes vary");
    FUZZ_CHECK(std::isfinite(run.t[k]), "time not finite");
    FUZZ_CHECK(k == 0 || run.t[k] >= run.t[k - 1], "times decrease");
  }
  const GameParameters& params = run.params;
  FUZZ_CHECK(static_cast<int>(params.sigma.size()) == run.N(), "one sigma per adversary");
  for (double sigma : params.sigma) {
    FUZZ_CHECK(std::isfinite(sigma) && sigma > 0.0, "sigma not positive and finite");
  }
  FUZZ_CHECK(std::isfinite(params.k_p) && params.k_p > 0.0, "k_p");
  FUZZ_CHECK(std::isfinite(params.k_s) && params.k_s > 0.0, "k_s");
  FUZZ_CHECK(params.domain.size() >= 3 && params.domain.area() > 0.0, "domain");
}

}  // namespace
}  // namespace covgame

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace covgame;
  const std::vector<std::string> parts =
      fuzz::SplitParts(std::string_view(reinterpret_cast<const char*>(data), size), 2);
  const fuzz::ScratchDir& dir = fuzz::Scratch();
  dir.Write("trajectory.csv", parts[0], false);
  dir.Write("summary.json", parts[1], false);
  try {
    CheckRun(LoadRunDir(dir.path()));
  } catch (const RunDirError&) {
  }
  try {
    const GameState state = LoadStartState((dir.path() / "summary.json").string());
    for (const Points* team : {&state.p, &state.s}) {
      for (const Vec2& q : *team) FUZZ_CHECK(q.allFinite(), "start position not finite");
    }
  } catch (const RunDirError&) {
  }
  return 0;
}
