// The in-tree plugins (tasks, backends, policies) as the test binaries see them: scanned once per
// binary, shared by every test file that needs them.
#pragma once

#include "plugin_loader.h"

namespace equivbench::testing {

inline const PluginRegistry& main_registry() {
  static PluginRegistry* reg = [] {
    auto* r = new PluginRegistry();
    r->scan({MAIN_PLUGIN_DIR});
    return r;
  }();
  return *reg;
}

}  // namespace equivbench::testing
