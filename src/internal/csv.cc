// The CSV dialect (internal/csv.h).
#include "internal/csv.h"

namespace covgame::internal {

std::string CsvField(std::string_view text) {
  const bool needs_quotes = text.find_first_of(",\"\n\r") != std::string_view::npos;
  if (!needs_quotes) return std::string(text);
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') {
      out += "\"\"";
    } else if (c == '\n' || c == '\r') {
      out += ' ';
    } else {
      out += c;
    }
  }
  out += '"';
  return out;
}

std::string CsvRecord(const std::vector<std::string>& fields) {
  std::string out;
  for (std::size_t k = 0; k < fields.size(); ++k) {
    if (k > 0) out += ',';
    out += CsvField(fields[k]);
  }
  return out;
}

bool ParseCsvRecord(std::string_view line, std::vector<std::string>& fields) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  fields.assign(1, std::string());
  // States of the field being read: unquoted, inside quotes, or just after
  // the closing quote (only a separator may follow).
  enum class State { kPlain, kQuoted, kClosed } state = State::kPlain;
  for (std::size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    switch (state) {
      case State::kPlain:
        if (c == ',') {
          fields.emplace_back();
        } else if (c == '"' && fields.back().empty()) {
          state = State::kQuoted;
        } else if (c == '"') {
          return false;  // a quote inside an unquoted field
        } else {
          fields.back() += c;
        }
        break;
      case State::kQuoted:
        if (c != '"') {
          fields.back() += c;
        } else if (k + 1 < line.size() && line[k + 1] == '"') {
          fields.back() += '"';
          ++k;
        } else {
          state = State::kClosed;
        }
        break;
      case State::kClosed:
        if (c != ',') return false;
        fields.emplace_back();
        state = State::kPlain;
        break;
    }
  }
  return state != State::kQuoted;
}

}  // namespace covgame::internal
