#include "atomic_file.h"

#include <fcntl.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <filesystem>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace equivbench {

void write_file_atomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(tmp + ": cannot create: " + std::strerror(errno));
  size_t done = 0;
  while (done < content.size()) {
    ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      std::string why = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      throw std::runtime_error(tmp + ": write failed: " + why);
    }
    done += static_cast<size_t>(n);
  }
  // a full disk may only show at fsync or close (delayed allocation, network file systems)
  const int synced = ::fsync(fd), sync_errno = errno;
  if (::close(fd) != 0 || synced != 0) {
    std::string why = std::strerror(synced != 0 ? sync_errno : errno);
    ::unlink(tmp.c_str());
    throw std::runtime_error(tmp + ": write failed: " + why);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw std::runtime_error(path + ": cannot rename into place: " + why);
  }
}

bool file_system_full(const std::string& path) {
  std::filesystem::path p = path;
  std::error_code ec;
  while (!p.empty() && !std::filesystem::exists(p, ec)) p = p.parent_path();
  struct statvfs st {};
  if (p.empty() || ::statvfs(p.c_str(), &st) != 0) return false;
  const unsigned long long blocks = ::geteuid() == 0 ? st.f_bfree : st.f_bavail;  // root may use the reserve
  return blocks * static_cast<unsigned long long>(st.f_frsize) < 256ull * 1024;
}

bool out_of_space(const std::string& failure, const std::string& path) {
  for (const char* words : {"No space left on device", "no space left on device", "disk is full"})
    if (failure.find(words) != std::string::npos) return true;
  return file_system_full(path);
}

}  // namespace equivbench
