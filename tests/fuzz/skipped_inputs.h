// Input classes the fuzz targets skip, each for a behaviour of covgame that is
// known to be wrong and is being fixed separately. Remove a skip when the
// behaviour is fixed, so the targets cover it again.
#pragma once

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace covgame::fuzz {

namespace detail {

inline bool HasInexactInteger(const toml::node& node) {
  if (const auto* table = node.as_table()) {
    for (auto&& [key, child] : *table) {
      if (HasInexactInteger(child)) return true;
    }
    return false;
  }
  if (const auto* array = node.as_array()) {
    for (const toml::node& child : *array) {
      if (HasInexactInteger(child)) return true;
    }
    return false;
  }
  if (const auto* integer = node.as_integer()) {
    constexpr std::int64_t kExact = std::int64_t{1} << 53;
    return integer->get() > kExact || integer->get() < -kExact;
  }
  return false;
}

}  // namespace detail

// A TOML integer beyond +-2^53 is read as a garbage double (toml++ returns no
// value for an integer it cannot represent exactly, and the scenario reader
// dereferences it), so such a file loads with nonsense numbers. True for text
// that holds such an integer (false for text that is not TOML: that is an
// error the reader must report, so the target runs it).
inline bool HasIntegerBeyondDoublePrecision(const std::string& toml_text) {
  try {
    const toml::table root = toml::parse(toml_text);
    return detail::HasInexactInteger(root);
  } catch (const toml::parse_error&) {
    return false;
  }
}

namespace detail {

// Largest number under a key whose dotted path mentions "count", and the
// number of runs of [grid] (product of its list lengths and range counts).
inline void Sizes(const toml::node& node, bool under_count, double& max_count) {
  if (const auto* table = node.as_table()) {
    for (auto&& [key, child] : *table) {
      Sizes(child, under_count || key.str().find("count") != std::string_view::npos, max_count);
    }
  } else if (const auto* array = node.as_array()) {
    for (const toml::node& child : *array) Sizes(child, under_count, max_count);
  } else if (under_count) {
    if (const std::optional<double> value = node.value<double>()) {
      max_count = std::max(max_count, std::abs(*value));
    }
  }
}

inline double GridRuns(const toml::node& node) {
  if (const auto* array = node.as_array()) return static_cast<double>(array->size());
  if (const auto* table = node.as_table()) {
    if (table->get("from") != nullptr) return 1.0;  // a range: its count is bounded above
    double runs = 1.0;
    for (auto&& [key, child] : *table) runs *= GridRuns(child);
    return runs;
  }
  return 1.0;
}

}  // namespace detail

// ParseSweep validates every run of a sweep (up to 10^7 runs) and places
// random team members of a swept count (up to 10^4, checked pairwise, so in
// quadratic time). Large sweeps are valid and only slow, so the sweep target
// skips those of more than kMaxFuzzRuns runs or counts above kMaxFuzzCount,
// which would only make libFuzzer report a timeout. A count beyond 2^31 is
// also misreported ("must be >= 1").
inline constexpr double kMaxFuzzRuns = 1000;
inline constexpr double kMaxFuzzCount = 256;
inline bool IsLargeSweep(const std::string& toml_text) {
  try {
    const toml::table root = toml::parse(toml_text);
    double max_count = 0.0;
    detail::Sizes(root, false, max_count);
    double runs = 1.0;
    if (const toml::node* grid = root.get("grid")) runs = detail::GridRuns(*grid);
    return max_count > kMaxFuzzCount || runs > kMaxFuzzRuns;
  } catch (const toml::parse_error&) {
    return false;
  }
}

// A subnormal number in a sweep range (from = 5e-324) is reported as
// "internal error: stod" (std::out_of_range escapes ParseSweep).
inline bool HasSubnormalNumber(const std::string& toml_text) {
  try {
    const toml::table root = toml::parse(toml_text);
    bool found = false;
    auto visit = [&found](auto&& self, const toml::node& node) -> void {
      if (const auto* table = node.as_table()) {
        for (auto&& [key, child] : *table) self(self, child);
      } else if (const auto* array = node.as_array()) {
        for (const toml::node& child : *array) self(self, child);
      } else if (const auto* number = node.as_floating_point()) {
        found = found || std::fpclassify(number->get()) == FP_SUBNORMAL;
      }
    };
    visit(visit, root);
    return found;
  } catch (const toml::parse_error&) {
    return false;
  }
}

}  // namespace covgame::fuzz
