// `equivbench fit`: how well a trained policy reproduces its demonstrations, frame by frame, with
// the demonstrated observation as input (open loop). A diagnostic that needs no simulation: it splits
// the velocity error by the phase of each demonstration, so a policy that confuses two phases of a
// task (the same observation, opposite velocities) shows where.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "equivbench/interfaces.h"

namespace equivbench {

struct FitOptions {
  std::string checkpoint, demos, plugin = "equivact";  // plugin: the name main() looks up
  ParamMap params;                                     // policy parameters, already checked against the plugin's
  int phases = 10;                                     // bins of normalised demonstration time t / T
  bool by_demo = false;                                // the table also gets one row per demonstration
  uint64_t seed = 0;
};

// The per-phase and overall numbers, as JSON (also what --json prints).
nlohmann::json fit_report(const PluginDescriptor& plugin, const FitOptions& options);

// Prints the report as a table, or as JSON.
int cmd_fit(const PluginDescriptor& plugin, const FitOptions& options, bool json);

}  // namespace equivbench
