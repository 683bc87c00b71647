#include "cli.h"

#include <algorithm>
#include <stdexcept>

#include "equivbench/params.h"

namespace equivbench {

std::string joined(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) out += (i ? sep : "") + v[i];
  return out;
}

void check_setup(const PluginDescriptor& task, const std::string& setup) {
  const auto& setups = task.task.setups;
  if (std::find(setups.begin(), setups.end(), setup) == setups.end())
    throw std::runtime_error("task '" + task.name + "' has no evaluation setup '" + setup +
                             "' (it has: " + joined(setups) + ")");
}

const PluginDescriptor& find_plugin(const PluginRegistry& reg, PluginKind kind, const std::string& name) {
  const LoadedPlugin* p = reg.find(kind, name);
  if (!p)
    throw std::runtime_error(std::string("no ") + kind_name(kind) + " plugin '" + name +
                             "' (available: " + joined(reg.names(kind)) + ")");
  return *p->descriptor;
}

TaskAndBackend find_task_backend(const PluginRegistry& reg, const std::string& task, const std::string& backend) {
  TaskAndBackend out;
  out.task = &find_plugin(reg, PluginKind::task, task);
  out.backend = &find_plugin(reg, PluginKind::backend, backend);
  for (const auto& cap : out.task->capabilities)
    if (!has_capability(*out.backend, cap))
      throw std::runtime_error("backend '" + backend + "' cannot run task '" + task + "': it lacks the '" + cap +
                               "' capability");
  return out;
}

// key=value pairs, checked against the declared parameters.
ParamMap parse_params(const std::vector<std::string>& items, const std::vector<ParamSpec>& specs,
                      const std::string& owner) {
  ParamMap out;
  for (const auto& item : items) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw std::runtime_error("'" + item + "': expected key=value");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    auto it = std::find_if(specs.begin(), specs.end(), [&](const ParamSpec& s) { return s.key == key; });
    if (it == specs.end()) throw std::runtime_error("'" + key + "': not a parameter of " + owner);
    std::string why;
    if (!param_text_valid(it->type, value, &why)) throw std::runtime_error("'" + key + "': " + why);
    out[key] = value;
  }
  return out;
}

}  // namespace equivbench
