// Input classes the fuzz targets skip: valid inputs that are only slow, which
// libFuzzer would report as timeouts. Inputs that covgame once got wrong are
// not skipped: the targets cover the fixes (bad_inputs and the io tests hold
// the reproducers).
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
// which would only make libFuzzer report a timeout.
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

}  // namespace covgame::fuzz
