// The robot commands: robot-server (a simulated robot behind the robot protocol) and robot-keys
// (CURVE key pairs), docs/hardware.md. Built with the remote backend.
#include <fmt/format.h>

#include <iostream>

#include "cli.h"
#include "robot_protocol.h"
#include "robot_server.h"

namespace equivbench {

void add_robot_commands(CLI::App& app, CommandRun* chosen) {
  struct Options {
    RobotServerOptions rs;
    std::vector<std::string> rs_backend_params;
    std::string keys_dir = ".", keys_name;
  };
  auto o = std::make_shared<Options>();  // owned by the callbacks, so it lives as long as `app`
  RobotServerOptions& rs = o->rs;
  std::vector<std::string>& rs_backend_params = o->rs_backend_params;
  std::string &keys_dir = o->keys_dir, &keys_name = o->keys_name;
  auto* robot_server =
      app.add_subcommand("robot-server", "serve a simulated robot over the robot protocol (docs/hardware.md)");
  robot_server->add_option("--endpoint", rs.endpoint, "ZeroMQ address to bind (default tcp://127.0.0.1:5555)");
  robot_server->add_option("--backend", rs.backend,
                           "physics backend plugin that simulates the robot's world (default bullet)");
  robot_server->add_option("--backend-param", rs_backend_params, "backend parameter key=value (repeatable)");
  robot_server->add_option("--name", rs.robot, "robot name reported to clients");
  robot_server->add_flag("--realtime", rs.realtime,
                         "move on the wall clock, as hardware does (default: lock-step, deterministic)");
  robot_server->add_option("--watchdog-ms", rs.watchdog_ms,
                           "stop every end effector this long after the last valid command (default 200)");
  robot_server->add_option("--max-speed", rs.max_speed,
                           "refuse commands faster than this, m/s per component (default 1)");
  robot_server->add_flag("--score", rs.score, "score episodes on the robot side with the task's reward");
  robot_server
      ->add_option(
          "--teleop", rs.teleop,
          "who drives teleoperated episodes (`equivbench record`): expert (the task's scripted expert) or none")
      ->check(CLI::IsMember({"expert", "none"}));
  robot_server->add_flag("--like-hardware", rs.like_hardware,
                         "cannot reset (an operator sets up) and reports no world state");
  robot_server->add_option("--curve-secret", rs.curve_secret,
                           "the robot's CURVE key pair (NAME.key_secret from robot-keys); needed off loopback");
  robot_server->add_option("--authorized-keys", rs.authorized_keys,
                           "directory of the clients' public keys (*.key) the robot admits");
  robot_server->add_option("--point-noise", rs.point_noise_std, "Gaussian noise per point coordinate, m (default 0)");
  robot_server->add_option("--drop-points", rs.drop_fraction, "fraction of cloud points dropped (default 0)");
  robot_server->add_option("--capture-latency-ms", rs.capture_latency_ms, "delay before each capture (default 0)");
  robot_server->add_option("--command-latency-ms", rs.command_latency_ms,
                           "delay before each command is executed (default 0)");
  auto* robot_keys = app.add_subcommand(
      "robot-keys", "write a CURVE key pair for a robot or a client (NAME.key public, NAME.key_secret private)");
  robot_keys->add_option("--name", keys_name, "file name stem, e.g. robot or harness")->required();
  robot_keys->add_option("--dir", keys_dir, "directory to write to (default .)");

  robot_keys->callback([o, chosen] {
    *chosen = [o] {
      robot::CurveKeys keys;
      if (Status s = robot::write_key_pair(o->keys_dir, o->keys_name, &keys); !s) throw std::runtime_error(s.message);
      std::cout << fmt::format(
          "{0}/{1}.key: public key {2} (give it to the other end)\n{0}/{1}.key_secret: keep it here, mode 0600\n",
          o->keys_dir, o->keys_name, keys.public_key);
      return 0;
    };
  });
  robot_server->callback([o, chosen] {
    *chosen = [o] {
      PluginRegistry reg;
      reg.scan_default();
      const PluginDescriptor& b = find_plugin(reg, PluginKind::backend, o->rs.backend);
      o->rs.backend_params = parse_params(o->rs_backend_params, b.params, "backend " + o->rs.backend);
      return serve_robot_until_signalled(o->rs, reg);
    };
  });
}

}  // namespace equivbench
