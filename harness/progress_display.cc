#include "progress_display.h"

#include <fmt/format.h>

#include <iostream>

namespace equivbench {

std::string format_duration(double s) {
  if (s < 0) return "?";
  int total = static_cast<int>(s + 0.5);
  if (total >= 3600) return fmt::format("{}h{:02d}m", total / 3600, (total % 3600) / 60);
  if (total >= 60) return fmt::format("{}m{:02d}s", total / 60, total % 60);
  return fmt::format("{}s", total);
}

void ProgressDisplay::erase_block() {
  if (tty_ && drawn_lines_ > 0) std::cout << "\x1b[" << drawn_lines_ << "F\x1b[J";  // up N lines, clear below
  drawn_lines_ = 0;
}

void ProgressDisplay::line(int settled, int total, const std::string& text) {
  erase_block();
  std::cout << fmt::format("[{:>4}/{}] ", settled, total) << text << std::endl;
}

void ProgressDisplay::update(const std::string& stage, int settled, int total, int failed, const std::string& eta,
                             const std::vector<Running>& running) {
  const auto now = Clock::now();
  auto loss_text = [](double loss) { return loss >= 0 ? fmt::format(" loss {:.4g}", loss) : std::string(); };
  if (tty_) {
    erase_block();
    std::cout << fmt::format("stage {:<8} cells {}/{}  failed {}  elapsed {}  ETA {}\n", stage, settled, total, failed,
                             format_duration(std::chrono::duration<double>(now - start_).count()), eta);
    drawn_lines_ = 1;
    for (const auto& r : running) {
      std::cout << fmt::format("  {:<48} {:5.1f}%{} {}\n", r.label, 100 * r.fraction, loss_text(r.loss), r.message);
      ++drawn_lines_;
    }
    std::cout << std::flush;
    return;
  }
  for (const auto& r : running) {
    auto& last = last_plain_[r.cell];
    if (now - last <= std::chrono::seconds(30)) continue;
    last = now;
    line(settled, total,
         fmt::format("       {} {:.0f}%{} {} (ETA {})", r.label, 100 * r.fraction, loss_text(r.loss), r.message, eta));
  }
}

void ProgressDisplay::finish() {
  if (tty_) std::cout << std::endl;
}

}  // namespace equivbench
