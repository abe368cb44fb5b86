// The one thread pool of covgame. Every parallel pass (the Voronoi cells,
// the (cell, adversary) pairs, animation frames, sweep runs) goes through
// ParallelFor, and one setting, covgame::SetThreadCount
// (covgame/common/threads.h), decides how many threads take part.
//
// Determinism. ParallelFor hands out contiguous chunks of [0, n) and the
// body writes its results by index, so a result never depends on the
// thread count or the schedule. Exceptions: the chunks are claimed in
// increasing order and claiming stops after the first failure, so every
// chunk below a failing one runs to its end; the exception rethrown is the
// one of the lowest-numbered failing item, as in a serial loop.
//
// The workers are started on first use and live until the process exits;
// a pass costs a wake-up, not a thread creation. A ParallelFor called from
// inside a ParallelFor body (a sweep run evaluating a large game) runs
// serially on the calling worker.
#pragma once

#include <functional>

namespace covgame::internal {

// Runs body(begin, end) over disjoint chunks [begin, end) covering [0, n),
// each at most `chunk` items (>= 1), on at most
// min(covgame::ThreadCount(), ceil(n / min_items_per_thread)) threads (the
// calling thread among them). Below two threads the loop runs on the
// calling thread in one call body(0, n) when chunk >= n.
// Throws what the body threw (see above).
void ParallelFor(int n,
                 int chunk,
                 int min_items_per_thread,
                 const std::function<void(int begin, int end)>& body);

// The threads ParallelFor may use: the SetThreadCount value, else
// COVGAME_THREADS (read once), else std::thread::hardware_concurrency().
int ConfiguredThreads();

// Sets the value ConfiguredThreads returns; 0 restores the default.
// (covgame::SetThreadCount is the public door.)
void SetConfiguredThreads(int threads);

}  // namespace covgame::internal
