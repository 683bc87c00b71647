#include "cell_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "cell_exec.h"
#include "malloc_tunables.h"

namespace equivbench {
namespace {

std::string signal_text(int sig) {
  const char* name = sigabbrev_np(sig);
  return std::string("SIG") + (name ? name : std::to_string(sig).c_str());
}

// The last line of a log that says "error:", else its last line.
std::string log_tail(const std::string& path) {
  std::ifstream in(path);
  std::string line, last, last_error;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
    if (line.rfind("error: ", 0) == 0) last_error = line.substr(7);
  }
  return last_error.empty() ? last : last_error;
}

}  // namespace

CellProcess::CellProcess(const CellLaunch& launch) : launch_(launch) {
  int pipefd[2];
  if (pipe2(pipefd, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe failed: ") + std::strerror(errno));
  std::error_code ec;
  const std::string exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  const long long mem = static_cast<long long>(launch.memory_mb) * 1024 * 1024;
  const std::string threads = std::to_string(launch.threads);
  const std::string tunables = glibc_tunables_with_huge_pages();
  const pid_t pid = fork();
  if (pid == 0) {
    // child: own process group (Ctrl-C reaches only the parent), dies with the parent
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() == 1) _exit(kCellError);
    struct rlimit lim {
      static_cast<rlim_t>(mem), static_cast<rlim_t>(mem)
    };
    if (mem > 0) setrlimit(RLIMIT_AS, &lim);
    int logfd = ::open(launch.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (logfd >= 0) {
      dup2(logfd, STDOUT_FILENO);
      dup2(logfd, STDERR_FILENO);
    }
    dup2(pipefd[1], 3);
    setenv("EQUIVBENCH_PROGRESS_FD", "3", 1);
    setenv("OMP_NUM_THREADS", threads.c_str(), 1);
    setenv("OPENBLAS_NUM_THREADS", threads.c_str(), 1);
    setenv("MKL_NUM_THREADS", threads.c_str(), 1);
    setenv("GLIBC_TUNABLES", tunables.c_str(), 1);  // training's big tensors on huge pages
    // /proc/self/exe is this very binary even if a rebuild has replaced the file on disk since
    execl("/proc/self/exe", exe.c_str(), "exec-cell", launch.spec_path.c_str(), static_cast<char*>(nullptr));
    std::fprintf(stderr, "error: cannot execute %s: %s\n", exe.c_str(), std::strerror(errno));
    _exit(127);
  }
  ::close(pipefd[1]);
  if (pid < 0) {
    ::close(pipefd[0]);
    throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  }
  pid_ = pid;
  progress_fd_ = pipefd[0];
  fcntl(progress_fd_, F_SETFL, O_NONBLOCK);
  started_ = Clock::now();
}

CellProcess::~CellProcess() {
  if (progress_fd_ >= 0) ::close(progress_fd_);
}

void CellProcess::read_progress() {
  char buf[4096];
  for (ssize_t n; (n = ::read(progress_fd_, buf, sizeof buf)) > 0;) buffer_.append(buf, static_cast<size_t>(n));
  for (size_t pos; (pos = buffer_.find('\n')) != std::string::npos;) {
    const std::string line = buffer_.substr(0, pos);
    buffer_.erase(0, pos + 1);
    double f = 0, l = -1;
    char msg[512] = {0};
    if (std::sscanf(line.c_str(), "progress %lf %lf %511[^\n]", &f, &l, msg) >= 2) {
      fraction = f;
      loss = l;
      message = msg;
    }
  }
}

bool CellProcess::poll() {
  if (exited_) return true;
  read_progress();
  if (!timed_out_ && elapsed_s() > launch_.limit_s) {
    timed_out_ = true;
    kill_sent_ = Clock::now();
    kill(-pid_, SIGTERM);
  } else if (timed_out_ && Clock::now() - kill_sent_ > std::chrono::seconds(5)) {
    kill(-pid_, SIGKILL);
  }
  if (waitpid(pid_, &status_, WNOHANG) != pid_) return false;
  read_progress();
  exited_ = true;
  return true;
}

std::string CellProcess::failure() const {
  const std::string& log = launch_.log;
  if (timed_out_) return fmt::format("time limit of {} s exceeded (log: {})", launch_.limit_s, log);
  if (WIFSIGNALED(status_)) {
    const std::string tail = log_tail(log);
    return fmt::format("crashed: killed by {}{} (log: {})", signal_text(WTERMSIG(status_)),
                       tail.empty() ? "" : "; last output: " + tail, log);
  }
  if (WEXITSTATUS(status_) == kCellOutOfMemory)
    return fmt::format("out of memory (limit {} MB; log: {})", launch_.memory_mb, log);
  if (WEXITSTATUS(status_) != 0) return fmt::format("{} (exit {}; log: {})", log_tail(log), WEXITSTATUS(status_), log);
  return "";
}

bool CellProcess::stopped_from_outside() const {
  if (!exited_ || timed_out_ || terminate_sent_ || !WIFSIGNALED(status_)) return false;
  const int sig = WTERMSIG(status_);
  return sig == SIGTERM || sig == SIGINT || sig == SIGHUP;
}

void CellProcess::terminate() {
  if (exited_) return;
  terminate_sent_ = true;
  kill(-pid_, SIGTERM);
}

void CellProcess::reap(Clock::time_point deadline) {
  while (!exited_ && waitpid(pid_, &status_, WNOHANG) == 0) {
    if (Clock::now() > deadline) {
      kill(-pid_, SIGKILL);
      waitpid(pid_, &status_, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  exited_ = true;
}

}  // namespace equivbench
