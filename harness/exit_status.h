// The exit statuses of `equivbench`, in one place: scripts and Slurm jobs branch on them.
#pragma once

namespace equivbench {

enum ExitStatus : int {
  kExitOk = 0,             // everything asked for is done
  kExitError = 1,          // a command failed (bad file, missing plugin, ...): the message says why
  kExitCellsFailed = 2,    // the run finished, some cells failed; each is recorded with its reason
  kExitCellsWaiting = 3,   // some cells wait on inputs of another stage or shard: run those first
  kExitInvalidStudy = 4,   // the study or methods file is invalid; nothing was run
  kExitInterrupted = 130,  // Ctrl-C or SIGTERM; nothing finished was lost, the same command resumes
};

// `equivbench compare` follows diff(1) instead, so that a CI gate can tell a change from a broken input.
enum CompareStatus : int {
  kCompareSame = 0,     // no shared cell differs beyond noise
  kCompareDiffers = 1,  // some do (listed, marked *)
  kCompareTrouble = 2,  // a store is missing or unreadable, or the two share no cell
};

// One line per status, for --help and the README.
inline const char* exit_status_help() {
  return "Exit status: 0 done; 1 error (the message says why); 2 the run finished and some cells failed (recorded);\n"
         "3 some cells wait on another stage or shard; 4 invalid study or methods file (nothing was run);\n"
         "130 interrupted (the same command resumes). Command-line usage errors exit with CLI11's codes (>= 100).";
}

}  // namespace equivbench
