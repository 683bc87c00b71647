// Link stretch of the ground-truth cloth meshes of a pre-training dataset: every triangle edge's length in
// each frame against its length in the member's first frame (the cloth laid flat before it is moved).
// It is how the cloth solver's iteration count was chosen (docs/performance.md), and it reads any
// dataset whose task stores its triangles (`equivbench stretch`).
#pragma once

#include <string>

#include "equivbench/plugin.h"

namespace equivbench {

struct LinkStretch {
  int members = 0, frames = 0, links = 0;
  double mean = 0;           // over frames, the mean relative elongation l / l0 - 1 over links
  double p95_frame_max = 0;  // the 95th percentile (nearest rank) over frames of a frame's largest elongation
  double max = 0;            // the largest elongation of any link in any frame
};

// Refuses, naming the file, a dataset without pre-training members or triangles, a triangle that indexes
// past the mesh, and a link of zero length in a first frame.
Status measure_link_stretch(const std::string& dataset_path, LinkStretch* out);

}  // namespace equivbench
