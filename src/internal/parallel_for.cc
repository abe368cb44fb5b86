// The thread pool behind ParallelFor (internal/parallel_for.h).
#include "internal/parallel_for.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdlib>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

namespace covgame::internal {
namespace {

// Set by SetThreadCount (covgame/common/threads.h); 0 = not set.
std::atomic<int> configured_threads{0};

// True on a pool worker, and on the calling thread while it runs a job:
// a nested ParallelFor then runs serially.
thread_local bool inside_job = false;

int DefaultThreads() {
  // Read once: hardware_concurrency() reads sysfs on every call (measured:
  // a third of a 3-vs-3 evaluation when it was queried per evaluation).
  static const int threads = [] {
    if (const char* env = std::getenv("COVGAME_THREADS")) {
      char* end = nullptr;
      const long value = std::strtol(env, &end, 10);
      if (end != env && *end == '\0' && value >= 1 && value <= 1024) return static_cast<int>(value);
    }
    return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  }();
  return threads;
}

// One job at a time; a ParallelFor that finds the pool busy (another
// application thread is running one) runs serially instead of waiting.
class Pool {
 public:
  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      shutdown_ = true;
    }
    wake_.notify_all();
    for (std::thread& worker : workers_) worker.join();
  }

  bool TryRun(int n, int chunk, int threads, const std::function<void(int, int)>& body) {
    std::unique_lock<std::mutex> busy(busy_, std::try_to_lock);
    if (!busy.owns_lock()) return false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      while (static_cast<int>(workers_.size()) < threads - 1) {
        const int id = static_cast<int>(workers_.size());
        workers_.emplace_back([this, id] { WorkerLoop(id); });
      }
      n_ = n;
      chunk_ = chunk;
      body_ = &body;
      next_ = 0;
      failed_ = false;
      error_ = nullptr;
      error_begin_ = std::numeric_limits<int>::max();
      helpers_ = threads - 1;
      running_ = threads - 1;
      ++generation_;
    }
    wake_.notify_all();
    inside_job = true;
    RunChunks();
    inside_job = false;
    std::unique_lock<std::mutex> lock(mutex_);
    finished_.wait(lock, [this] { return running_ == 0; });
    body_ = nullptr;
    if (error_) std::rethrow_exception(error_);
    return true;
  }

 private:
  void WorkerLoop(int id) {
    inside_job = true;
    unsigned long seen = 0;
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      wake_.wait(lock, [&] { return shutdown_ || (generation_ != seen && id < helpers_); });
      if (shutdown_) return;
      seen = generation_;
      lock.unlock();
      RunChunks();
      lock.lock();
      if (--running_ == 0) finished_.notify_all();
    }
  }

  void RunChunks() {
    while (!failed_.load(std::memory_order_relaxed)) {
      const int begin = next_.fetch_add(chunk_);
      if (begin >= n_) return;
      const int end = std::min(n_, begin + chunk_);
      try {
        (*body_)(begin, end);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (begin < error_begin_) {
          error_begin_ = begin;
          error_ = std::current_exception();
        }
        failed_ = true;
      }
    }
  }

  std::mutex busy_;  // held by the application thread running a job
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable finished_;
  std::vector<std::thread> workers_;
  bool shutdown_ = false;
  unsigned long generation_ = 0;
  int helpers_ = 0;  // workers 0 .. helpers_ - 1 take part in the job
  int running_ = 0;  // helpers still working on it
  int n_ = 0;
  int chunk_ = 1;
  const std::function<void(int, int)>* body_ = nullptr;
  std::atomic<int> next_{0};
  std::atomic<bool> failed_{false};
  std::exception_ptr error_;
  int error_begin_ = 0;
};

Pool& ThePool() {
  static Pool pool;
  return pool;
}

void RunSerially(int n, int chunk, const std::function<void(int, int)>& body) {
  for (int begin = 0; begin < n; begin += chunk) body(begin, std::min(n, begin + chunk));
}

}  // namespace

int ConfiguredThreads() {
  const int set = configured_threads.load();
  return set > 0 ? set : DefaultThreads();
}

void SetConfiguredThreads(int threads) { configured_threads = std::max(0, threads); }

void ParallelFor(int n,
                 int chunk,
                 int min_items_per_thread,
                 const std::function<void(int begin, int end)>& body) {
  if (n <= 0) return;
  chunk = std::max(1, chunk);
  const long by_work = (static_cast<long>(n) + std::max(1, min_items_per_thread) - 1) /
                       std::max(1, min_items_per_thread);
  const long chunks = (static_cast<long>(n) + chunk - 1) / chunk;
  const int threads =
      static_cast<int>(std::min({static_cast<long>(ConfiguredThreads()), by_work, chunks}));
  if (threads <= 1 || inside_job || !ThePool().TryRun(n, chunk, threads, body)) {
    RunSerially(n, chunk, body);
  }
}

}  // namespace covgame::internal
