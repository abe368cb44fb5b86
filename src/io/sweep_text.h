// Reading the text files of a sweep (the sweep file, its base scenario, a
// results.csv being resumed); private to the io group.
#pragma once

#include <string>

namespace covgame::internal {

// The contents of the regular file `path`. Throws ScenarioError naming the
// path and `what` it is ("sweep file", "base scenario", "results") when it is
// not a regular file or cannot be read.
std::string ReadSweepText(const std::string& path, const std::string& what);

}  // namespace covgame::internal
