#include "interrupt.h"

#include <csignal>

namespace covgame::cli {
namespace {

volatile std::sig_atomic_t interrupt_requested = 0;

extern "C" void OnInterrupt(int /*signal*/) {
  interrupt_requested = 1;
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C terminates immediately
}

}  // namespace

InterruptGuard::InterruptGuard() {
  interrupt_requested = 0;
  previous_ = std::signal(SIGINT, OnInterrupt);
}

InterruptGuard::~InterruptGuard() {
  std::signal(SIGINT, previous_ == SIG_ERR ? SIG_DFL : previous_);
}

bool InterruptRequested() { return interrupt_requested != 0; }

}  // namespace covgame::cli
