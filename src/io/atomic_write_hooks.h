// Fault injection for the atomic writer (atomic_write.cc), for its tests
// only: the rename(2) that moves each new file into place can be replaced,
// e.g. by one that fails with EIO or ends the process on the k-th call.
#pragma once

#include <functional>

namespace covgame::internal {

// Returns 0 or -1 with errno set, like rename(2).
using RenameFunction = std::function<int(const char* from, const char* to)>;

// Replaces the rename of step 4 (atomic_write.cc); an empty function restores
// rename(2).
void SetRenameFunctionForTesting(RenameFunction rename);

}  // namespace covgame::internal
