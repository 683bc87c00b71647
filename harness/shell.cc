#include "shell.h"

#include <array>
#include <cstdio>

namespace equivbench {

std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string run_captured(const std::string& command, int* exit_status) {
  std::string out;
  int status = -1;
  if (FILE* p = popen(command.c_str(), "r")) {
    std::array<char, 256> buf;
    while (fgets(buf.data(), buf.size(), p)) out += buf.data();
    status = pclose(p);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  if (exit_status) *exit_status = status;
  return out;
}

}  // namespace equivbench
