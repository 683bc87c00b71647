// `equivbench robot-server`: the robot side of the robot protocol (docs/hardware.md) over a simulated
// robot: a physics backend plugin, the shared camera, and what a real robot enforces on its own side
// (velocity and workspace limits, a watchdog, a latching emergency stop, a lifecycle).
#pragma once

#include <array>
#include <atomic>
#include <string>

#include "equivbench/plugin.h"
#include "plugin_loader.h"

namespace equivbench {

struct RobotServerOptions {
  std::string endpoint = "tcp://127.0.0.1:5555";
  // CURVE (docs/hardware.md section 2): the robot's key pair (a NAME.key_secret file) and a directory
  // of the clients' public keys (*.key) it admits. Required for a non-loopback endpoint.
  std::string curve_secret, authorized_keys;
  std::string backend = "bullet";
  ParamMap backend_params;
  std::string robot = "simulated";
  uint32_t effectors = 2;
  // lock-step: the world moves only inside a command, for exactly its duration (deterministic, what the
  // loopback tests compare); real time: the world moves on the wall clock, as hardware does
  bool realtime = false;
  uint32_t watchdog_ms = 200;
  double max_speed = 1.0;  // m/s per component
  std::array<double, 3> workspace_min{-2, -2, 0}, workspace_max{2, 2, 2};
  bool score = false;  // score episodes on the robot side with the task plugin's reward
  // who answers Teleop in a teleoperated episode: "none", or "expert", the task's scripted expert (a
  // simulated operator, so that `equivbench record` runs end to end without a person)
  std::string teleop = "none";
  // behave like a real robot: cannot reset (an operator sets the scene up; here the simulation
  // still builds it) and reports no world state
  bool like_hardware = false;
  // camera and link imperfections
  double point_noise_std = 0.0;  // m, Gaussian per point coordinate
  double drop_fraction = 0.0;    // of the cloud's points
  int capture_latency_ms = 0;
  int command_latency_ms = 0;
};

// Serves until `stop` becomes true (the command sets it from SIGINT/SIGTERM). Returns an exit status.
// `registry` supplies the backend that simulates the world and, with `score`, the tasks.
int run_robot_server(const RobotServerOptions& options, const PluginRegistry& registry, const std::atomic<bool>& stop);
// The command: serves until SIGINT or SIGTERM.
int serve_robot_until_signalled(const RobotServerOptions& options, const PluginRegistry& registry);

}  // namespace equivbench
