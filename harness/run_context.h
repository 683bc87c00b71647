// What a run records about itself (the store's runs table, docs/results.md): git revision, harness and
// ABI versions, host, cores, date, command line, study, library versions and every loaded plugin.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "study.h"

namespace equivbench {

class PluginRegistry;

nlohmann::json run_context(const Study& study, const PluginRegistry& registry, const std::string& command_line);

}  // namespace equivbench
