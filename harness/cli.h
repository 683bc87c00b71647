// The subcommands of `equivbench` (README.md, section "The command"), in three groups, each registered
// with its options beside the code that runs it. main.cc parses and runs the chosen one.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

#include "equivbench/interfaces.h"
#include "plugin_loader.h"

namespace equivbench {

// What the parsed command line asked for; the chosen subcommand's callback sets it. Returns the exit
// status (exit_status.h).
using CommandRun = std::function<int()>;

// plugins, plan, run, report, merge, submit
void add_study_commands(CLI::App& app, CommandRun* chosen, const std::string& command_line);
// expert, data, record, act, fit, rollout: one task, one policy or one file at a time
void add_tool_commands(CLI::App& app, CommandRun* chosen);
// robot-server, robot-keys (built with the remote backend)
void add_robot_commands(CLI::App& app, CommandRun* chosen);

// --- shared by the groups

std::string joined(const std::vector<std::string>& v, const char* sep = ", ");

// The plugin of `kind` called `name`, or an error listing the ones of that kind that were loaded.
const PluginDescriptor& find_plugin(const PluginRegistry& reg, PluginKind kind, const std::string& name);

// Loads a task and a backend by name, or explains which is missing.
struct TaskAndBackend {
  const PluginDescriptor* task = nullptr;
  const PluginDescriptor* backend = nullptr;
};
TaskAndBackend find_task_backend(const PluginRegistry& reg, const std::string& task, const std::string& backend);

// Refuses a setup the task does not declare (as a study file would), listing the ones it has.
void check_setup(const PluginDescriptor& task, const std::string& setup);

// key=value pairs, checked against the declared parameters.
ParamMap parse_params(const std::vector<std::string>& items, const std::vector<ParamSpec>& specs,
                      const std::string& owner);

}  // namespace equivbench
