// The progress of `equivbench run` on the terminal: on a TTY a block of live lines (stage, counts,
// elapsed time, ETA, one line per running cell) redrawn in place under the lines that stay; otherwise
// plain lines only, a running cell's progress at most every 30 s (for logs and Slurm output files).
#pragma once

#include <chrono>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace equivbench {

// "1h02m", "3m05s", "12s"; "?" for a negative (unknown) duration.
std::string format_duration(double seconds);

class ProgressDisplay {
 public:
  using Clock = std::chrono::steady_clock;

  explicit ProgressDisplay(bool tty) : tty_(tty), start_(Clock::now()) {}
  bool tty() const { return tty_; }

  // A line that stays (a cell started, finished, failed), prefixed with the settled count.
  void line(int settled, int total, const std::string& text);

  // One running cell as the live block shows it.
  struct Running {
    size_t cell;  // index in the plan: the plain output's 30-second clock is per cell
    std::string label, message;
    double fraction = 0, loss = -1;
  };
  void started(size_t cell) { last_plain_[cell] = Clock::now(); }
  void update(const std::string& stage, int settled, int total, int failed, const std::string& eta,
              const std::vector<Running>& running);
  // After the last update: leaves the block on screen.
  void finish();

 private:
  void erase_block();
  bool tty_;
  Clock::time_point start_;
  int drawn_lines_ = 0;
  std::map<size_t, Clock::time_point> last_plain_;
};

}  // namespace equivbench
