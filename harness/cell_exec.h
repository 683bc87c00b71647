// The child side of a cell: `equivbench exec-cell SPEC.json` runs one cell of a plan and writes its
// outputs into a fresh directory that the parent renames into place.
#pragma once

#include <string>

namespace equivbench {

// Exit codes of exec-cell, read by the runner.
enum CellExit : int { kCellOk = 0, kCellError = 1, kCellOutOfMemory = 3 };

// Runs the cell described by spec_path; outputs go to the spec's "work_dir", then done.json.
int exec_cell(const std::string& spec_path);

}  // namespace equivbench
