// Pieces the behaviour-cloning baselines share on top of train.h: proprioception, batch sampling,
// and counting the pre-training data.
#pragma once

#include <string>
#include <vector>

#include "train.h"

namespace equivbench::nn {

// End-effector world positions of frames [B, E, 3] -> proprioception [B, 3E].
inline torch::Tensor proprio(const torch::Tensor& ee) { return ee.reshape({ee.size(0), -1}); }

// Number of pre-training point clouds (frames over all members) in some datasets.
Status count_pretrain_clouds(const std::vector<std::string>& paths, int64_t* count);

// Observation tensors for act(): the cloud sampled to n points [1, n, 3] and ee [1, E, 3].
void observation_tensors(const Observation& obs, int64_t n, Rng& rng, torch::Tensor* cloud, torch::Tensor* ee);

// Predictions [1, E, 4] (velocity / v_ref, gripper) -> an Action in world units.
void write_bc_action(const torch::Tensor& prediction, double v_ref, Action* action);

}  // namespace equivbench::nn
