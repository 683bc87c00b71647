// Every output is written to a temporary name and renamed into place (docs/design/harness.md section 2).
#pragma once

#include <string>

namespace equivbench {

// Writes `content` to `path` atomically: path.tmp.<pid>, fsync, rename. Throws on failure.
void write_file_atomic(const std::string& path, const std::string& content);

// Whether the file system holding `path` (or its nearest existing parent) has no room for another
// write: under 256 KiB left to this user. Libraries that do not pass ENOSPC on (HDF5 says "cannot finish
// the file") are recognised by this.
bool file_system_full(const std::string& path);

// Whether a failure message or the file system under `path` says the disk is full.
bool out_of_space(const std::string& failure, const std::string& path);

}  // namespace equivbench
