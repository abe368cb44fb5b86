// Number formatting for everything covgame writes. One place decides how a
// double becomes text:
//   - files read back by programs (CSV, JSON, gnuplot data, TOML echoes) use
//     FormatShortest: the shortest decimal that parses back to the same
//     double (std::to_chars), so every written number round-trips exactly;
//   - text read by people (summaries on stdout, report tables, labels) uses
//     FormatSignificant with the digits the context needs.
#pragma once

#include <string>

namespace covgame::internal {

// Shortest round-trip decimal of `value` (std::to_chars without precision):
// 0.1 -> "0.1", 1e300 -> "1e+300", 3.0 -> "3". Non-finite values are written
// "nan", "inf" and "-inf", which strtod and gnuplot read back.
std::string FormatShortest(double value);

// `value` with `digits` significant digits, printf's %.{digits}g
// (1 <= digits <= 17). Non-finite as FormatShortest.
std::string FormatSignificant(double value, int digits);

// The spelling of a missing value in gnuplot data files (gnuplot's
// `set datafile missing "NaN"`, see render/gnuplot.h): NaN -> "NaN",
// otherwise FormatShortest.
std::string FormatGnuplot(double value);

}  // namespace covgame::internal
