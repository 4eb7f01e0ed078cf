// The git commit the running binary was built from ("<short hash>", "+" appended when the
// work tree had uncommitted changes, "unknown" outside a git checkout). Recorded in every output.
#pragma once

namespace granval {
const char* git_commit();
}  // namespace granval
