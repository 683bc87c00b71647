// The data stage: scripted demonstrations and pre-training samples of a task, streamed to an HDF5
// dataset (docs/design/tasks.md sections 6-7, docs/datasets.md). Used by the `data` cells and `equivbench data`.
#pragma once

#include <atomic>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "episode.h"
#include "equivbench/interfaces.h"

namespace equivbench {

struct DataRequest {
  const PluginDescriptor* task = nullptr;
  const PluginDescriptor* backend = nullptr;
  std::string kind;  // "demos" or "pretrain"
  int count = 0;     // demonstrations kept, or pre-training episodes (samples) in groups
  // Demonstrations end with the expert's sketch, or (true) go on to the task's horizon T with what the
  // expert does past its sketch (zero velocity, the last gripper value), so that the states a policy
  // meets at the end of an evaluation episode are demonstrated too.
  bool demos_to_horizon = false;
  double demo_noise = kDemoExecutionNoise;  // m/s, scale of the execution noise (EpisodeOptions)
  // Cameras each demonstration is recorded by: 1, the scene's own; V > 1 adds V - 1 cameras turned
  // about the vertical through the camera's target by 360 j / V degrees, each view written as a
  // demonstration of its own (the same states and actions, another partial cloud): count V files' worth.
  int demo_views = 1;  // 1 to kMaxDemoViews
  // Demonstrations of the canonical scene ("original", what policies train on), or of the evaluation
  // scenes of another setup (attempt k = evaluation episode k of that setup): a diagnostic set on which
  // `fit` measures a policy open loop in the scenes it is evaluated in.
  std::string setup = "original";
  uint64_t study_seed = 0;
  ParamMap task_params, backend_params;
  std::string path;  // written under a temporary name, renamed when complete
};

// Demonstrations: attempts k = 0, 1, ... at the canonical scene with execution noise, kept when the
// final reward is >= kDemoMinReward with no failure or empty cloud; fails after max(200, 4 count) attempts.
// Pre-training: count / G groups of G members driven to the same state (or set kinematically).
// `summary` gets kept, attempts, discarded and the wall time.
Status generate_dataset(const DataRequest& request, const std::function<void(double, const std::string&)>& progress,
                        nlohmann::json* summary);

// Teleoperated demonstrations (`equivbench record`): episodes of the canonical scene driven by the
// operator of a backend with the "teleop" capability, written in the layout of generated demonstrations
// (docs/datasets.md) so that a study imports them with data.demos_files.
struct RecordRequest {
  const PluginDescriptor* task = nullptr;
  const PluginDescriptor* backend = nullptr;
  int episodes = 0;
  int64_t first = 0;  // index of the first episode (its scene and seed are those of demo attempt `first`)
  double min_reward = kDemoMinReward;  // an episode scoring less is not kept (as generated demonstrations)
  uint64_t study_seed = 0;
  ParamMap task_params, backend_params;
  std::string path;
  const std::atomic<bool>* interrupted = nullptr;  // set by Ctrl-C: the running episode is dropped, the rest kept
};

// Writes every kept episode to `path`, also when the robot is lost or the operator interrupts: then
// the file holds the episodes finished before, and the status says how many and why it stopped.
Status record_demonstrations(const RecordRequest& request, nlohmann::json* summary);

}  // namespace equivbench
