// Fuzzes the analysis-directory reader behind plot and view
// (LoadAnalysisDir) and the --from-state reader (LoadStartState) on the same
// analysis.json.
//
// Input: analysis.json, a line "%%", loci.csv (an empty part is a missing
// file). Each reader either throws RunDirError (the documented error) or
// returns data that satisfies its contract (analysis_directory.h): loci in
// increasing gamma, each point with the same eigenvalue count; a start state
// with finite coordinates.
#include <cmath>
#include <cstdint>
#include <string>

#include "covgame/io/analysis_directory.h"
#include "fuzz_support.h"

namespace covgame {
namespace {

void CheckAnalysis(const AnalysisData& analysis) {
  const auto& loci = analysis.loci;
  for (std::size_t k = 1; k < loci.size(); ++k) {
    FUZZ_CHECK(loci[k].gamma > loci[k - 1].gamma, "loci not in increasing gamma");
    FUZZ_CHECK(loci[k].eigenvalues.size() == loci[0].eigenvalues.size(),
               "eigenvalue count varies along the loci");
  }
}

}  // namespace
}  // namespace covgame

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace covgame;
  const std::vector<std::string> parts =
      fuzz::SplitParts(std::string_view(reinterpret_cast<const char*>(data), size), 2);
  const fuzz::ScratchDir& dir = fuzz::Scratch();
  dir.Write(kAnalysisFileName, parts[0], false);
  dir.Write(kLociFileName, parts[1], false);
  try {
    CheckAnalysis(LoadAnalysisDir(dir.path()));
  } catch (const RunDirError&) {
  }
  try {
    const GameState state = LoadStartState((dir.path() / kAnalysisFileName).string());
    for (const Points* team : {&state.p, &state.s}) {
      for (const Vec2& q : *team) FUZZ_CHECK(q.allFinite(), "start position not finite");
    }
  } catch (const RunDirError&) {
  }
  return 0;
}
