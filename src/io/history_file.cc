#include "covgame/io/history_file.h"

#include <Eigen/Core>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "covgame/dynamics/sampled_history.h"
#include "covgame/io/run_directory.h"

namespace covgame {
namespace {

namespace fs = std::filesystem;

// The file of `path` to read: itself, or a run directory's path.csv when it
// has two rows or more (a run without a drawn path writes only its header),
// else its trajectory.csv. A malformed path.csv is reported, not skipped.
fs::path HistoryCsv(const fs::path& path) {
  std::error_code error;
  if (!fs::is_directory(path, error)) return path;
  const fs::path drawn = path / "path.csv";
  std::ifstream in(drawn);
  int lines = 0;
  for (std::string line; lines < 3 && std::getline(in, line);) {
    if (!line.empty() && line != "\r") ++lines;
  }
  return lines >= 3 ? drawn : path / "trajectory.csv";
}

}  // namespace

HistoryFile LoadHistoryFile(const fs::path& path, std::optional<double> at, double reach) {
  HistoryFile result;
  result.file = HistoryCsv(path);
  const TrajectoryRows rows = LoadTrajectoryRows(result.file);
  const int M = rows.states.front().M();
  const int N = rows.states.front().N();
  std::vector<Eigen::VectorXd> x;
  x.reserve(rows.states.size());
  for (const GameState& state : rows.states) x.push_back(state.Flatten());
  result.t0 = at.value_or(rows.t.back());
  try {
    result.history = SampledDelayHistory(rows.t, x, result.t0, reach);
  } catch (const std::invalid_argument& error) {
    throw RunDirError(result.file.string() + ": " + error.what());
  }
  OdeVector start;
  result.history.value(0.0, start);
  result.start = GameState::Unflatten(
      Eigen::Map<const Eigen::VectorXd>(start.data(), static_cast<Eigen::Index>(start.size())),
      M,
      N);
  return result;
}

}  // namespace covgame
