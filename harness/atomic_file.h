// Every output is written to a temporary name and renamed into place (docs/design/harness.md section 2).
#pragma once

#include <string>

namespace equivbench {

// Writes `content` to `path` atomically: path.tmp.<pid>, fsync, rename. Throws on failure.
void write_file_atomic(const std::string& path, const std::string& content);

}  // namespace equivbench
