// Running a shell command and reading what it prints (git for the run context, sbatch for Slurm).
#pragma once

#include <string>

namespace equivbench {

// `text` in single quotes, safe to paste into a POSIX shell command line.
std::string shell_quote(const std::string& text);

// Runs `command` with /bin/sh and returns its standard output without trailing newlines and
// spaces; `exit_status` (optional) receives pclose's status (-1 when it could not start).
std::string run_captured(const std::string& command, int* exit_status = nullptr);

}  // namespace equivbench
