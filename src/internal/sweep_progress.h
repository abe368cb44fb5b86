// The progress line of a sweep (experiments/sweep.cc, sweep_mpi.cc).
#pragma once

#include <string>

namespace covgame::internal {

// The text after the bar of internal::ProgressLine:
// "42/100 runs  3.10 runs/s  ETA 0:00:18" for `done` of `total` runs
// finished, `done_now` of them by this invocation in `elapsed_seconds`.
std::string SweepProgressText(int done, int total, int done_now, double elapsed_seconds);

}  // namespace covgame::internal
