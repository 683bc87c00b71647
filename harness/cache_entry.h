// What a finished cell's folder promises: done.json lists every output file with its size and its
// XXH3-128 digest (xxHash: it reads faster than the disk, and it is there to catch damage, not an
// attacker). Whoever imports an entry or hands it to another cell as an input verifies it first; a
// damaged entry is moved aside and its cell is computed again (docs/results.md, "Guarantees").
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace equivbench {

// {"relative/path": {"size": bytes, "xxh3_128": "32 hex digits"}} of every regular file under `dir`,
// done.json and cell.json (the spec the runner wrote) excepted. Throws naming a file it cannot read.
nlohmann::json file_manifest(const std::filesystem::path& dir);

// "" when every file done.json lists is there with its size and digest (or done.json predates
// manifests: nothing to check); otherwise what is wrong, naming the file.
std::string verify_cell_files(const std::filesystem::path& dir);

// Moves a damaged entry to <dir>.damaged-<unix time> (kept for inspection) and returns where.
std::filesystem::path quarantine_cell(const std::filesystem::path& dir);

}  // namespace equivbench
