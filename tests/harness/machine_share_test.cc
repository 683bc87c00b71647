// Runs that share a machine see each other's thread budgets; a run that is gone, however it ended, no
// longer counts.
#include "machine_share.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace equivbench;

namespace {

fs::path fresh_registry(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("eb_runs_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

}  // namespace

TEST(MachineShare, AnotherProcessesRunIsSeenWhileItLivesAndForgottenWhenItIsKilled) {
  const fs::path dir = fresh_registry("killed");
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    RunRegistration r(dir.string(), 2, "other-study");
    char c = 'r';
    if (::write(ready[1], &c, 1) != 1) ::_exit(1);
    ::pause();  // killed by the parent
    ::_exit(0);
  }
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  {
    RunRegistration mine(dir.string(), 1, "this-study");
    ASSERT_EQ(mine.others().size(), 1u);
    EXPECT_EQ(mine.others()[0].pid, child);
    EXPECT_EQ(mine.others()[0].threads, 2);
    EXPECT_EQ(mine.others()[0].study, "other-study");
    EXPECT_TRUE(fs::exists(dir / (std::to_string(::getpid()) + ".run")));
  }
  EXPECT_FALSE(fs::exists(dir / (std::to_string(::getpid()) + ".run"))) << "a run that ends removes its entry";
  // SIGKILL: no destructor runs, the entry stays on disk, but its lock goes with the process
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  ASSERT_TRUE(fs::exists(dir / (std::to_string(child) + ".run")));
  EXPECT_TRUE(live_runs(dir.string()).empty());
  EXPECT_FALSE(fs::exists(dir / (std::to_string(child) + ".run"))) << "a dead run's entry is removed when seen";
  ::close(ready[0]);
  ::close(ready[1]);
  fs::remove_all(dir);
}

TEST(MachineShare, AnEntryNobodyHoldsIsARunThatIsGone) {
  const fs::path dir = fresh_registry("unheld");
  fs::create_directories(dir);
  const fs::path entry = dir / "999999.run";
  std::ofstream(entry) << R"({"pid": 999999, "threads": 2, "study": "old"})";
  const int fd = ::open(entry.c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);  // held, as by a live run
  EXPECT_EQ(live_runs(dir.string()).size(), 1u);
  ::close(fd);  // released, as when the run's process ends
  EXPECT_TRUE(live_runs(dir.string()).empty());
  EXPECT_FALSE(fs::exists(entry));
  fs::remove_all(dir);
}

TEST(MachineShare, WarnsOnlyWhenTheBudgetsTogetherExceedTheCores) {
  const std::vector<RegisteredRun> one{{1234, 2, "h58"}};
  EXPECT_FALSE(oversubscription_warning({}, 8, 2)) << "alone, a run's own budget is the user's choice";
  EXPECT_FALSE(oversubscription_warning({{1234, 1, "h58"}}, 1, 2));
  const auto w = oversubscription_warning(one, 2, 2);
  ASSERT_TRUE(w);
  EXPECT_NE(w->find("pid 1234 (h58, 2 threads)"), std::string::npos) << *w;
  EXPECT_NE(w->find("4 threads on 2 cores"), std::string::npos) << *w;
  EXPECT_NE(w->find("--threads 1"), std::string::npos) << *w;
}
