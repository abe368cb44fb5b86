// Atomic multi-file writes (covgame/io/atomic_write.h).
#include "covgame/io/atomic_write.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace covgame {
namespace {

namespace fs = std::filesystem;

// Writes `contents` to `path`; returns false and sets `reason` on failure.
bool WriteWholeFile(const fs::path& path, const std::string& contents, std::string& reason) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) {
    reason = std::strerror(errno);
    return false;
  }
  const bool wrote = std::fwrite(contents.data(), 1, contents.size(), file) == contents.size();
  const int write_errno = errno;
  const bool flushed = std::fflush(file) == 0;
  const int flush_errno = errno;
  const bool closed = std::fclose(file) == 0;
  if (!wrote || !flushed || !closed) {
    reason = std::strerror(!wrote ? write_errno : !flushed ? flush_errno : errno);
    return false;
  }
  return true;
}

}  // namespace

void WriteFilesAtomically(const std::string& directory,
                          const std::vector<std::pair<std::string, std::string>>& files) {
  const fs::path dir(directory.empty() ? "." : directory);
  for (const auto& [name, contents] : files) {
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..") {
      throw std::invalid_argument("WriteFilesAtomically: '" + name + "' is not a plain file name");
    }
  }

  // Create the directory, remembering the first ancestor we created so a
  // failure can remove what this call made.
  std::error_code error;
  fs::path first_created;
  {
    fs::path missing = fs::absolute(dir, error);
    if (error) throw OutputError(directory + ": cannot resolve path: " + error.message());
    while (!missing.empty() && !fs::exists(missing, error)) {
      first_created = missing;
      missing = missing.parent_path();
    }
  }
  fs::create_directories(dir, error);
  if (error) {
    throw OutputError(directory + ": cannot create directory: " + error.message());
  }
  if (!fs::is_directory(dir, error)) {
    throw OutputError(directory + ": is not a directory");
  }

  std::vector<fs::path> temporaries;
  std::vector<fs::path> renamed;
  auto fail = [&](const std::string& message) {
    std::error_code ignored;
    for (const fs::path& path : temporaries) fs::remove(path, ignored);
    for (const fs::path& path : renamed) fs::remove(path, ignored);
    if (!first_created.empty()) {
      // Removes only empty directories, innermost first.
      for (fs::path path = fs::absolute(dir, ignored); !path.empty(); path = path.parent_path()) {
        if (!fs::remove(path, ignored)) break;  // not empty, or error: stop
        if (path == first_created) break;
      }
    }
    throw OutputError(message);
  };

  for (const auto& [name, contents] : files) {
    const fs::path temporary = dir / ("." + name + ".tmp");
    temporaries.push_back(temporary);
    std::string reason;
    if (!WriteWholeFile(temporary, contents, reason)) {
      fail((dir / name).string() + ": cannot write: " + reason);
    }
  }
  for (std::size_t k = 0; k < files.size(); ++k) {
    const fs::path target = dir / files[k].first;
    fs::rename(temporaries[k], target, error);
    if (error) fail(target.string() + ": cannot write: " + error.message());
    renamed.push_back(target);
  }
}

}  // namespace covgame
