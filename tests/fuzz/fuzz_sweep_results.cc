// Fuzzes the reader of a sweep's results.csv behind `covgame phase`
// (SweepResultsReader).
//
// Input: the results.csv text. The reader either throws SweepResultsError
// (the documented error) or yields a header that starts with "index" and
// rows with exactly as many fields as the header, at increasing line numbers.
#include <cstdint>
#include <string>

#include "covgame/io/sweep_results.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace covgame;
  const fuzz::ScratchDir& dir = fuzz::Scratch();
  dir.Write(kSweepResultsName, std::string(reinterpret_cast<const char*>(data), size));
  try {
    SweepResultsReader reader(dir.path());
    const std::vector<std::string>& header = reader.header();
    FUZZ_CHECK(!header.empty() && header[0] == "index", "header does not start with index");
    for (std::size_t c = 0; c < header.size(); ++c) {
      const std::optional<std::size_t> column = reader.Column(header[c]);
      FUZZ_CHECK(column && header[*column] == header[c], "Column() disagrees with the header");
    }
    std::vector<std::string> fields;
    int line = 1;
    while (reader.Next(fields)) {
      FUZZ_CHECK(fields.size() == header.size(), "row length differs from the header");
      FUZZ_CHECK(reader.line_number() > line, "line numbers do not increase");
      line = reader.line_number();
    }
  } catch (const SweepResultsError&) {
  }
  return 0;
}
