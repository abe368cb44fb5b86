// The progress line (internal/progress_line.h).
#include "internal/progress_line.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace covgame::internal {

ProgressLine::ProgressLine(bool enabled)
    : enabled_(enabled && isatty(STDERR_FILENO) == 1), started_(Clock::now()) {}

ProgressLine::~ProgressLine() { Clear(); }

double ProgressLine::ElapsedSeconds() const {
  return std::chrono::duration<double>(Clock::now() - started_).count();
}

std::string ProgressLine::FormatEta(double seconds) {
  if (!(seconds >= 0.0) || !std::isfinite(seconds)) return "--:--";
  const long s = std::lround(seconds);
  char text[32];
  std::snprintf(text, sizeof(text), "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  return text;
}

void ProgressLine::Update(double fraction, const std::string& text) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  const Clock::time_point now = Clock::now();
  if (now - started_ < kShowAfter) return;
  if (shown_ && now - last_redraw_ < kMinRedrawInterval) return;
  last_redraw_ = now;
  fraction = std::clamp(std::isfinite(fraction) ? fraction : 0.0, 0.0, 1.0);
  const int filled = static_cast<int>(fraction * kBarWidth);
  std::string line = "\r[";
  line.append(static_cast<std::size_t>(filled), '=');
  if (filled < kBarWidth) {
    line += '>';
    line.append(static_cast<std::size_t>(kBarWidth - filled - 1), ' ');
  }
  line += "] " + std::to_string(static_cast<int>(fraction * 100.0)) + "%  " + text;
  const int width = static_cast<int>(line.size()) - 1;  // without the '\r'
  if (width < width_) line.append(static_cast<std::size_t>(width_ - width), ' ');
  std::fputs(line.c_str(), stderr);
  std::fflush(stderr);
  shown_ = true;
  width_ = std::max(width_, width);
}

void ProgressLine::Clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  ClearLocked();
}

void ProgressLine::ClearLocked() {
  if (!shown_) return;
  std::fprintf(stderr, "\r%*s\r", width_, "");
  std::fflush(stderr);
  shown_ = false;
}

}  // namespace covgame::internal
