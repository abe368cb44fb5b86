// The one progress indicator of covgame's long runs (simulations, sweeps,
// animations, continuations): a single self-overwriting line on stderr,
//   "[=============>                ] 42%  t = 126.0 / 300",
// a bar for the fraction done and a caller's text after it. It draws only
// when enabled and stderr is a terminal (so files, pipes and tests see
// nothing), not before the run has lasted kShowAfter (short runs stay
// silent), and at most every kMinRedrawInterval. Thread-safe: workers of a
// pool may update it.
#pragma once

#include <chrono>
#include <mutex>
#include <string>

namespace covgame::internal {

class ProgressLine {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr auto kShowAfter = std::chrono::milliseconds(500);
  static constexpr auto kMinRedrawInterval = std::chrono::milliseconds(100);
  static constexpr int kBarWidth = 30;

  explicit ProgressLine(bool enabled);
  ~ProgressLine();  // erases the line
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  // Redraws with `fraction` (clamped to [0, 1]) and `text`, subject to the
  // rate limit.
  void Update(double fraction, const std::string& text);
  // Erases the line (it comes back at the next Update).
  void Clear();
  // Seconds since construction.
  double ElapsedSeconds() const;
  // "h:mm:ss" for an estimated remaining time, "--:--" when unknown.
  static std::string FormatEta(double seconds);

 private:
  void ClearLocked();

  const bool enabled_;
  const Clock::time_point started_;
  std::mutex mutex_;
  Clock::time_point last_redraw_{};
  bool shown_ = false;
  int width_ = 0;
};

}  // namespace covgame::internal
