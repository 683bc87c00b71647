// Host side of the plugin ABI: finds, loads and checks plugins (see plugin.h).
#pragma once

#include <string>
#include <vector>

#include "equivbench/plugin.h"

namespace equivbench {

struct LoadedPlugin {
  std::string path;
  const PluginDescriptor* descriptor = nullptr;
};

struct RefusedPlugin {
  std::string path;
  std::string reason;
};

const char* kind_name(PluginKind kind);
bool parse_kind(const std::string& text, PluginKind* kind);

// The plugin path: EQUIVBENCH_PLUGIN_PATH (':'-separated) first, then the build tree or install
// prefix the running executable belongs to (<exe>/../lib/equivbench/plugins), then the configured
// install prefix.
std::vector<std::string> plugin_search_path();

// Loads one file: dlopen(RTLD_NOW | RTLD_LOCAL), looks up the entry point, checks the ABI header.
// Never unloads. On refusal returns false and fills `why` with a message naming the file.
bool load_plugin_file(const std::string& path, LoadedPlugin* out, std::string* why);

// All plugins on a path. The first plugin of a (kind, name) wins; later duplicates are refused.
class PluginRegistry {
 public:
  PluginRegistry() = default;
  PluginRegistry(const PluginRegistry&) = delete;
  PluginRegistry& operator=(const PluginRegistry&) = delete;

  // Scans every `*.so` in `dirs` (missing directories are skipped).
  void scan(const std::vector<std::string>& dirs);
  void scan_default() { scan(plugin_search_path()); }

  const LoadedPlugin* find(PluginKind kind, const std::string& name) const;
  std::vector<std::string> names(PluginKind kind) const;
  const std::vector<LoadedPlugin>& plugins() const { return plugins_; }
  const std::vector<RefusedPlugin>& refused() const { return refused_; }
  const std::vector<std::string>& searched() const { return searched_; }

 private:
  std::vector<LoadedPlugin> plugins_;
  std::vector<RefusedPlugin> refused_;
  std::vector<std::string> searched_;
};

}  // namespace equivbench
