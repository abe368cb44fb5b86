// How many threads covgame's parallel passes use: the Voronoi partition and
// the (cell, adversary) pairs of a large game, the frames of an animation,
// the runs of a sweep. Results never depend on it: every pass writes its
// results by index, and tests compare them bitwise across thread counts.
#pragma once

namespace covgame {

// Threads used from now on, >= 1. The default (or SetThreadCount(0)) is the
// environment variable COVGAME_THREADS when it holds an integer in
// [1, 1024] (read once), else std::thread::hardware_concurrency().
// Passes that have too little work use fewer threads (a small game runs on
// the calling thread). Throws std::invalid_argument for a negative count or
// one above 1024.
void SetThreadCount(int threads);

// The current setting (>= 1).
int ThreadCount();

}  // namespace covgame
