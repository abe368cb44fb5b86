// A delay history read from a run's output (`covgame simulate --history`):
// the past of an earlier run, delayed or not, as the initial history of a
// run that continues it (SampledDelayHistory, dynamics/sampled_history.h).
#pragma once

#include <filesystem>
#include <optional>

#include "covgame/dynamics/dde_integrator.h"
#include "covgame/game/game.h"

namespace covgame {

struct HistoryFile {
  std::filesystem::path file;  // the CSV read (a run directory resolved to one of its files)
  double t0 = 0.0;             // the file's time that is the new run's t = 0
  GameState start;             // the history's value at t0: the new run's start
  DelayHistory history;        // x(t) = the interpolant at t0 + t, t <= 0
};

// Reads `path`, a trajectory.csv, a path.csv, or a `covgame simulate --out`
// directory, and builds the history of a run that starts at the file's
// time `at` (default: its last row) with delays up to `reach` (>= 0).
// A directory gives its path.csv when that has at least two rows, else its
// trajectory.csv: the path's points lie on the solution (as the samples
// do) and are placed by the solution's bending, within the run's
// path_tolerance by straight chords already, while the samples are
// output_dt apart whatever the curvature (docs/derivations.md, "A sampled
// initial history"). Throws RunDirError with a one-line message naming the
// file for a malformed file, times that do not increase strictly, a
// non-finite value, or samples that do not cover [at - reach, at].
HistoryFile LoadHistoryFile(const std::filesystem::path& path,
                            std::optional<double> at,
                            double reach);

}  // namespace covgame
