// Number formatting (internal/number_format.h).
#include "internal/number_format.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <system_error>

namespace covgame::internal {
namespace {

// Non-finite spellings shared by both formats.
const char* NonFinite(double value) {
  if (std::isnan(value)) return "nan";
  return value > 0 ? "inf" : "-inf";
}

}  // namespace

std::string FormatShortest(double value) {
  if (!std::isfinite(value)) return NonFinite(value);
  // 32 characters hold the longest shortest form ("-2.2250738585072014e-308").
  char buffer[32];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  if (error != std::errc()) throw std::logic_error("FormatShortest: buffer too small");
  return std::string(buffer, end);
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
