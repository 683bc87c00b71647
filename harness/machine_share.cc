#include "machine_share.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace equivbench {

int machine_cores() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

std::string default_run_registry() {
  if (const char* dir = std::getenv("EQUIVBENCH_RUNS_DIR"); dir && *dir) return dir;
  return fmt::format("/tmp/equivbench-runs-{}", ::getuid());
}

std::vector<RegisteredRun> live_runs(const std::string& dir) {
  std::vector<RegisteredRun> runs;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.path().extension() != ".run") continue;
    const int fd = ::open(entry.path().c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) continue;  // removed while we listed
    if (::flock(fd, LOCK_SH | LOCK_NB) == 0) {
      // nobody holds it: its run is gone
      fs::remove(entry.path(), ec);
      ::close(fd);
      continue;
    }
    std::string text;  // read through the descriptor that found it held: the same file, not a successor
    char buffer[512];
    for (ssize_t got; (got = ::read(fd, buffer, sizeof buffer)) > 0;) text.append(buffer, static_cast<size_t>(got));
    ::close(fd);
    const auto j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (!j.is_object()) continue;  // an entry being written is renamed into place whole, so this is not one
    RegisteredRun r;
    r.pid = j.value("pid", 0L);
    r.threads = j.value("threads", 0);
    r.study = j.value("study", std::string{});
    if (r.pid != ::getpid()) runs.push_back(std::move(r));
  }
  return runs;
}

RunRegistration::RunRegistration(const std::string& dir, int threads, const std::string& study) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create the registry of runs on this machine: " + ec.message());
  // written under a temporary name and locked before it is renamed into place, so that no reader ever sees
  // an entry that is complete but not yet locked (and would take it for a run that is gone)
  path_ = (fs::path(dir) / fmt::format("{}.run", ::getpid())).string();
  const std::string partial = path_ + ".partial";
  const int fd = ::open(partial.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(partial + ": cannot register this run: " + std::strerror(errno));
  const std::string text =
      nlohmann::json{{"pid", static_cast<long>(::getpid())}, {"threads", threads}, {"study", study}}.dump();
  if (::flock(fd, LOCK_EX) != 0 || ::write(fd, text.data(), text.size()) != static_cast<ssize_t>(text.size()) ||
      std::rename(partial.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    ::close(fd);
    fs::remove(partial, ec);
    throw std::runtime_error(path_ + ": cannot register this run: " + std::strerror(err));
  }
  fd_ = fd;
  // read after this run's entry is in place: of two runs started at once, the later sees the earlier
  others_ = live_runs(dir);
}

RunRegistration::~RunRegistration() {
  if (fd_ < 0) return;
  std::error_code ec;
  fs::remove(path_, ec);
  ::close(fd_);
}

std::optional<std::string> oversubscription_warning(const std::vector<RegisteredRun>& others, int threads, int cores) {
  int total = threads;
  std::string list;
  for (const auto& r : others) {
    total += r.threads;
    list += fmt::format("{}pid {} ({}, {} thread{})", list.empty() ? "" : ", ", r.pid, r.study.empty() ? "?" : r.study,
                        r.threads, r.threads == 1 ? "" : "s");
  }
  if (others.empty() || total <= cores) return std::nullopt;
  return fmt::format(
      "warning: {} other equivbench run{} on this machine: {}; with this run's {} thread{} they ask for {} threads on "
      "{} cores. OpenMP threads that outnumber the cores spin against each other and can make cells ten times "
      "slower or more. Let one finish first, or share the cores between the runs (two runs on two cores: -j1 "
      "--threads 1 each).",
      others.size(), others.size() == 1 ? "" : "s", list, threads, threads == 1 ? "" : "s", total, cores);
}

}  // namespace equivbench
