// The tools that run episodes of one task (expert, views, rollout): their arguments, for the option
// definitions in cli_tools.cc, and the commands (cli_episode_tools.cc).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace equivbench {

struct ExpertArgs {
  std::string task, setup = "original", backend = "bullet";
  int episodes = 5, first = 0;
  uint64_t seed = 0;
  bool json = false;
  std::vector<std::string> params, backend_params;
};

struct RolloutArgs {
  ExpertArgs episode;  // task, setup, backend, seed, params; `first` is the episode index
  std::string out, plugin, checkpoint, video;
  std::vector<std::string> policy_params;
  bool images = true;
};

int cmd_expert(const ExpertArgs& a);
int cmd_views(const ExpertArgs& a);
int cmd_rollout(const RolloutArgs& a);

}  // namespace equivbench
