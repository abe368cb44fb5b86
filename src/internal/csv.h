// The one CSV dialect of covgame's files (trajectory.csv, loci.csv,
// results.csv and the other tables): RFC 4180 records, one per line, fields
// separated by ',' with no padding, a field quoted with '"' when it holds a
// comma, a quote, or a line break, and a quote inside a quoted field
// doubled. Line breaks inside quoted fields are not produced: CsvField
// replaces them by spaces, so a record is always one line and files can be
// read and resumed line by line.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace covgame::internal {

// `text` as one CSV field: unchanged when it needs no quotes, otherwise
// quoted with inner quotes doubled; '\n' and '\r' become ' '.
std::string CsvField(std::string_view text);

// The fields joined with ',' (each through CsvField), without a line break.
std::string CsvRecord(const std::vector<std::string>& fields);

// Splits one record (a line without its '\n'; a trailing '\r' is dropped)
// into `fields`. Returns false, leaving `fields` unspecified, for a malformed
// record: an unterminated quote, or characters between a closing quote and
// the next separator.
bool ParseCsvRecord(std::string_view line, std::vector<std::string>& fields);

}  // namespace covgame::internal
