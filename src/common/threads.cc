// The thread-count setting (covgame/common/threads.h).
#include "covgame/common/threads.h"

#include <stdexcept>
#include <string>

#include "internal/parallel_for.h"

namespace covgame {

// Upper bound on a thread count: far above any machine's cores, low enough
// that a typo (1e9) is an error instead of an attempt to start the threads.
constexpr int kMaxThreads = 1024;

void SetThreadCount(int threads) {
  if (threads < 0 || threads > kMaxThreads) {
    throw std::invalid_argument("thread count " + std::to_string(threads) +
                                " is out of range; give 0 (the default) to " +
                                std::to_string(kMaxThreads));
  }
  internal::SetConfiguredThreads(threads);
}

int ThreadCount() { return internal::ConfiguredThreads(); }

}  // namespace covgame
