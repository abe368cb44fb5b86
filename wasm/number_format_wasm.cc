// internal/number_format.h for the WebAssembly build. emscripten's libc++
// (3.1.6) has no floating-point std::to_chars, which the native
// src/internal/number_format.cc uses; here the shortest round-trip form is
// the first printf "%.Ng" (N = 1..17) that strtod reads back to the same
// double. Its digits are those of std::to_chars; only the choice between
// fixed and exponent notation can differ (printf's %g rule), and the
// library writes these strings into messages only.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "internal/number_format.h"

namespace covgame::internal {
namespace {

const char* NonFinite(double value) {
  if (std::isnan(value)) return "nan";
  return value > 0 ? "inf" : "-inf";
}

}  // namespace

std::string FormatShortest(double value) {
  if (!std::isfinite(value)) return NonFinite(value);
  char buffer[40];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buffer, sizeof(buffer), "%.*g", digits, value);
    if (std::strtod(buffer, nullptr) == value) break;
  }
  return buffer;
}

std::string FormatSignificant(double value, int digits) {
  if (digits < 1 || digits > 17)
    throw std::invalid_argument("FormatSignificant: digits must be in 1..17");
  if (!std::isfinite(value)) return NonFinite(value);
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%.*g", digits, value);
  return buffer;
}

std::string FormatGnuplot(double value) {
  return std::isnan(value) ? "NaN" : FormatShortest(value);
}

}  // namespace covgame::internal
