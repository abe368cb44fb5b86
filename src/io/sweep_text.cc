// Reading the text files of a sweep (sweep_text.h).
#include "sweep_text.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "covgame/io/scenario.h"

namespace covgame::internal {

std::string ReadSweepText(const std::string& path, const std::string& what) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw ScenarioError(path + ": cannot read " + what + ": not a file; check the path");
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw ScenarioError(path + ": cannot read " + what + "; check the file");
  return text.str();
}

}  // namespace covgame::internal
