#include "cache_entry.h"

#include <xxhash.h>

#include <fmt/format.h>

#include <chrono>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace fs = std::filesystem;
using nlohmann::json;

namespace equivbench {

namespace {

std::string digest_of(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot read");
  XXH3_state_t* state = XXH3_createState();
  XXH3_128bits_reset(state);
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    if (in.gcount() > 0) XXH3_128bits_update(state, buf.data(), static_cast<size_t>(in.gcount()));
  }
  const XXH128_hash_t h = XXH3_128bits_digest(state);
  XXH3_freeState(state);
  return fmt::format("{:016x}{:016x}", h.high64, h.low64);
}

}  // namespace

json file_manifest(const fs::path& dir) {
  json files = json::object();
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), dir).generic_string();
    if (rel == "done.json" || rel == "cell.json") continue;
    files[rel] = {{"size", static_cast<uint64_t>(e.file_size())}, {"xxh3_128", digest_of(e.path())}};
  }
  return files;
}

std::string verify_cell_files(const fs::path& dir) {
  std::ifstream in(dir / "done.json");
  const json done = json::parse(in, nullptr, false);
  if (!done.is_object()) return (dir / "done.json").string() + ": unreadable";
  if (!done.contains("files")) return "";  // written before the harness kept manifests
  for (const auto& [rel, want] : done["files"].items()) {
    const fs::path file = dir / rel;
    std::error_code ec;
    const auto size = fs::file_size(file, ec);
    if (ec) return file.string() + ": missing";
    if (size != want.value("size", uint64_t{0}))
      return fmt::format("{}: {} bytes, done.json says {}", file.string(), size, want.value("size", uint64_t{0}));
    try {
      if (digest_of(file) != want.value("xxh3_128", ""))
        return file.string() + ": content differs from done.json's digest";
    } catch (const std::exception& e) {
      return e.what();
    }
  }
  return "";
}

fs::path quarantine_cell(const fs::path& dir) {
  const auto now =
      std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  fs::path to = dir.string() + ".damaged-" + std::to_string(now);
  for (int k = 1; fs::exists(to); ++k) to = dir.string() + ".damaged-" + std::to_string(now) + "-" + std::to_string(k);
  fs::rename(dir, to);
  return to;
}

}  // namespace equivbench
