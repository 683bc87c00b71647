// The checkpoint readers on arbitrary bytes: every policy plugin of the build (LibTorch archives of
// equivact, pointnet_bc and pointcontrast_bc, the example's knn_bc format) loads the input through the
// loader, as `act --checkpoint` and evaluation cells do. A load is a Status, never a crash; a checkpoint
// that loads must then act on a small cloud without crashing (its action may be refused, not executed).
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "equivbench/interfaces.h"
#include "fuzz_input.h"
#include "plugin_loader.h"

namespace {

// The policy plugins of this build tree (EQUIVBENCH_FUZZ_PLUGIN_DIR, set by CMake), loaded once; a fresh
// policy per input, so that no input depends on what an earlier one left behind.
const std::vector<const equivbench::PluginDescriptor*>& policy_plugins() {
  static const std::vector<const equivbench::PluginDescriptor*> plugins = [] {
    static equivbench::PluginRegistry registry;  // plugins are never unloaded
    registry.scan({EQUIVBENCH_FUZZ_PLUGIN_DIR});
    std::vector<const equivbench::PluginDescriptor*> found;
    for (const std::string& name : registry.names(equivbench::PluginKind::policy))
      found.push_back(registry.find(equivbench::PluginKind::policy, name)->descriptor);
    if (found.empty()) {
      std::fprintf(stderr, "fuzz_checkpoint: no policy plugin in %s\n", EQUIVBENCH_FUZZ_PLUGIN_DIR);
      std::abort();
    }
    return found;
  }();
  return plugins;
}

equivbench::Observation small_observation() {
  equivbench::Observation obs;
  for (int i = 0; i < 64; ++i) {
    const float u = static_cast<float>(i % 8) / 8.f, v = static_cast<float>(i / 8) / 8.f;
    obs.points.insert(obs.points.end(), {u - 0.5f, v - 0.5f, 0.02f * u * v});
  }
  obs.ee_pos = {-0.4f, -0.4f, 0.05f, 0.4f, -0.4f, 0.05f};
  obs.gripper = {0.f, 0.f};
  return obs;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = equivbench::fuzz::input_file(data, size, ".ckpt");
  static const equivbench::Observation obs = small_observation();
  for (const auto* plugin : policy_plugins()) {
    const auto policy = plugin->create_policy();
    if (!policy->load(path, {}, 1).ok) continue;
    policy->reset(1);
    equivbench::Action action;
    (void)policy->act(obs, &action);
  }
  return 0;
}
