// SIGINT for the long-running commands (simulate, sweep, analyze): the first
// Ctrl-C sets a flag that the library polls through its cancel hooks
// (Simulate's cancel, SweepOptions::cancel, AnalysisOptions::cancel), so the
// command stops at its next check and writes what it promises; a second
// Ctrl-C kills the process (the handler restores SIG_DFL).
#pragma once

namespace covgame::cli {

// Conventional exit status after an interrupt: 128 + SIGINT.
inline constexpr int kInterruptedExit = 130;

// Installs the handler for the lifetime of the object and clears the flag.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  void (*previous_)(int);
};

// True once SIGINT arrived under the current (or last) InterruptGuard.
bool InterruptRequested();

}  // namespace covgame::cli
