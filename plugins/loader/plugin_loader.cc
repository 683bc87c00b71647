#include "plugin_loader.h"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#ifndef EQUIVBENCH_INSTALL_PLUGIN_DIR
#define EQUIVBENCH_INSTALL_PLUGIN_DIR ""
#endif

namespace fs = std::filesystem;

namespace equivbench {

const char* kind_name(PluginKind kind) {
  switch (kind) {
    case PluginKind::policy:
      return "policy";
    case PluginKind::backend:
      return "backend";
    case PluginKind::task:
      return "task";
  }
  return "unknown";
}

bool parse_kind(const std::string& text, PluginKind* kind) {
  if (text == "policy")
    *kind = PluginKind::policy;
  else if (text == "backend")
    *kind = PluginKind::backend;
  else if (text == "task")
    *kind = PluginKind::task;
  else
    return false;
  return true;
}

static std::string executable_dir() {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

std::vector<std::string> plugin_search_path() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("EQUIVBENCH_PLUGIN_PATH")) {
    std::stringstream ss(env);
    std::string item;
    while (std::getline(ss, item, ':'))
      if (!item.empty()) dirs.push_back(item);
  }
  std::string exe = executable_dir();
  if (!exe.empty())
    dirs.push_back((fs::path(exe) / ".." / "lib" / "equivbench" / "plugins").lexically_normal().string());
  std::string installed = EQUIVBENCH_INSTALL_PLUGIN_DIR;
  if (!installed.empty() && std::find(dirs.begin(), dirs.end(), installed) == dirs.end()) dirs.push_back(installed);
  return dirs;
}

bool load_plugin_file(const std::string& path, LoadedPlugin* out, std::string* why) {
  dlerror();
  // RTLD_LOCAL keeps each plugin's libraries (torch, bullet, ...) out of the others' symbol scope.
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* err = dlerror();
    *why = path + ": cannot load: " + (err ? err : "unknown dlopen error");
    return false;
  }
  void* sym = dlsym(handle, EQUIVBENCH_PLUGIN_ENTRY_SYMBOL);
  if (!sym) {
    *why = path + ": not an EquivBench plugin (no '" EQUIVBENCH_PLUGIN_ENTRY_SYMBOL "' entry point)";
    dlclose(handle);  // never ran any of its code beyond static initialisers; safe to drop
    return false;
  }
  auto entry = reinterpret_cast<PluginEntryFn>(sym);
  const void* raw = entry();
  if (!raw) {
    *why = path + ": the plugin's entry point returned no descriptor";
    return false;
  }
  // read only the C-layout header until the version is known to match
  const auto* header = static_cast<const PluginHeader*>(raw);
  if (header->abi_version != EQUIVBENCH_ABI_VERSION) {
    *why = path + ": built for plugin ABI version " + std::to_string(header->abi_version) +
           ", but this equivbench uses ABI version " + std::to_string(EQUIVBENCH_ABI_VERSION) +
           "; rebuild the plugin against EquivBench SDK " EQUIVBENCH_SDK_VERSION;
    return false;  // not unloaded: its code may still be referenced by static destructors
  }
  if (header->struct_size != sizeof(PluginDescriptor)) {
    *why = path + ": descriptor size " + std::to_string(header->struct_size) + " differs from the host's " +
           std::to_string(sizeof(PluginDescriptor)) + " although both say ABI version " +
           std::to_string(EQUIVBENCH_ABI_VERSION) + " (different standard library or compiler?)";
    return false;
  }
  const auto* desc = static_cast<const PluginDescriptor*>(raw);
  bool has_factory = (desc->kind == PluginKind::policy && desc->create_policy) ||
                     (desc->kind == PluginKind::backend && desc->create_backend) ||
                     (desc->kind == PluginKind::task && desc->create_task);
  if (desc->name.empty() || !has_factory) {
    *why = path + ": descriptor has " + (desc->name.empty() ? "no name" : "no factory for its kind");
    return false;
  }
  out->path = path;
  out->descriptor = desc;
  return true;
}

void PluginRegistry::scan(const std::vector<std::string>& dirs) {
  for (const auto& dir : dirs) {
    searched_.push_back(dir);
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<std::string> files;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const auto p = entry.path();
      if (entry.is_regular_file() && p.extension() == ".so") files.push_back(p.string());
    }
    std::sort(files.begin(), files.end());  // deterministic order
    for (const auto& file : files) {
      LoadedPlugin plugin;
      std::string why;
      if (!load_plugin_file(file, &plugin, &why)) {
        refused_.push_back({file, why});
        continue;
      }
      if (const LoadedPlugin* first = find(plugin.descriptor->kind, plugin.descriptor->name)) {
        refused_.push_back({file, file + ": " + kind_name(plugin.descriptor->kind) + " '" + plugin.descriptor->name +
                                      "' is already provided by " + first->path + " (earlier on the plugin path)"});
        continue;
      }
      plugins_.push_back(plugin);
    }
  }
}

const LoadedPlugin* PluginRegistry::find(PluginKind kind, const std::string& name) const {
  for (const auto& p : plugins_)
    if (p.descriptor->kind == kind && p.descriptor->name == name) return &p;
  return nullptr;
}

std::vector<std::string> PluginRegistry::names(PluginKind kind) const {
  std::vector<std::string> out;
  for (const auto& p : plugins_)
    if (p.descriptor->kind == kind) out.push_back(p.descriptor->name);
  return out;
}

}  // namespace equivbench
