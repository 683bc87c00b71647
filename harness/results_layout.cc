#include "results_layout.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace fs = std::filesystem;

namespace equivbench {

RunPaths run_paths(const Study& study, const std::string& results_root) {
  RunPaths p;
  p.root = fs::absolute(results_root).lexically_normal().string();
  p.cache = (fs::path(p.root) / "cache").string();
  p.run_dir = (fs::path(p.root) / study.name).string();
  p.store = (fs::path(p.run_dir) / "results.sqlite").string();
  p.logs = (fs::path(p.run_dir) / "logs").string();
  p.report = (fs::path(p.run_dir) / "report").string();
  return p;
}

Shard parse_shard(const std::string& text) {
  Shard s;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &s.index, &s.count, &tail) != 2 || s.count < 1 || s.index < 0 ||
      s.index >= s.count)
    throw std::invalid_argument("--shard '" + text + "': expected i/N with 0 <= i < N, for example 0/4");
  return s;
}

std::string shard_store_path(const RunPaths& paths, std::optional<Stage> stage, const Shard& shard) {
  return (fs::path(paths.run_dir) / "shards" /
          fmt::format("{}-{}-of-{}.sqlite", stage ? stage_name(*stage) : "all", shard.index, shard.count))
      .string();
}

fs::path cell_dir(const RunPaths& paths, const std::string& stage, const std::string& key) {
  return fs::path(paths.cache) / stage / key;
}
fs::path cell_dir(const RunPaths& paths, const Cell& c) {
  return cell_dir(paths, stage_name(c.spec.stage), c.spec.key);
}
fs::path cell_work_dir(const RunPaths& paths, const Cell& c) { return cell_dir(paths, c).string() + ".partial"; }

std::string cell_state(const Cell& cell, const ResultsStore& store, const RunPaths& paths) {
  auto row = store.cell(cell.spec.key);
  const bool outputs = fs::exists(cell_dir(paths, cell) / "done.json");
  if (row && row->status == "done" && (outputs || cell.spec.stage == Stage::eval)) return "done";
  if (row && row->status == "failed") return "failed";
  if (outputs) return "cached";
  return "pending";
}

CellLock::CellLock(const RunPaths& paths, const Cell& cell) {
  const fs::path path = cell_dir(paths, cell).string() + ".lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(path.string() + ": cannot open the cell's lock file: " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd);
    if (err != EWOULDBLOCK) throw std::runtime_error(path.string() + ": cannot lock the cell: " + std::strerror(err));
    return;  // another run holds it
  }
  fd_ = fd;
}

CellLock& CellLock::operator=(CellLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

CellLock::~CellLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the flock
}

}  // namespace equivbench
