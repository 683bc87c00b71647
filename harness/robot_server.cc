// The robot server (robot_server.h). One file because the session, the watchdog and the message handlers
// share the simulated robot's state under one lock; the protocol's messages and framing are
// backends/remote/robot_protocol.h.
#include "robot_server.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <mutex>
#include <thread>

#include "camera.h"
#include "episode.h"
#include "equivbench/random.h"
#include "exit_status.h"
#include "plugin_loader.h"
#include "robot_protocol.h"

namespace equivbench {
namespace {

namespace pb = robot::pb;
using robot::monotonic_s;

using robot::is_loopback;

class SimulatedRobot {
 public:
  SimulatedRobot(const RobotServerOptions& o, const PluginRegistry& registry) : o_(o), registry_(registry) {
    const LoadedPlugin* b = registry.find(PluginKind::backend, o.backend);
    if (!b) throw std::runtime_error("robot-server: no backend plugin '" + o.backend + "'");
    if (has_capability(*b->descriptor, capability::hardware))
      throw std::runtime_error("robot-server: '" + o.backend +
                               "' is not a simulator; the reference robot wraps a physics backend");
    backend_ = b->descriptor->create_backend(o.backend_params);
  }

  // One request in, one reply out. Never throws for a peer's mistake: a refusal is a reply.
  void handle(const zmq::message_t& frame, pb::Reply* rep) {
    std::lock_guard lock(mutex_);
    pb::Request req;
    if (!robot::parse_frame(frame, &req)) {
      refuse(rep, "not a robot protocol message (" + std::to_string(frame.size()) + " bytes)");
    } else if (req.protocol() != robot::kProtocolVersion) {
      refuse(rep, "protocol version " + std::to_string(req.protocol()) +
                      " is not served here; this robot speaks version " + std::to_string(robot::kProtocolVersion));
    } else {
      dispatch(req, rep);
    }
    rep->set_lifecycle(lifecycle_);
    rep->set_estopped(estopped_);
    rep->set_server_time_s(monotonic_s());
    if (!rep->ok()) {
      ++refused_;
      std::cerr << "robot-server: refused: " << rep->error() << std::endl;
    }
  }

  // Real time: the world moves on the wall clock with the held command, stopped by the watchdog.
  void physics_loop(const std::atomic<bool>& stop) {
    const double tick_s = 0.01;
    auto next = std::chrono::steady_clock::now();
    while (!stop) {
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(tick_s));
      std::this_thread::sleep_until(next);
      std::lock_guard lock(mutex_);
      if (lifecycle_ != pb::ACTIVE || estopped_ || failed_) continue;
      const double now = monotonic_s();
      if (moving_ && now >= stop_at_) {
        std::fill(velocity_.begin(), velocity_.end(), std::array<double, 3>{0, 0, 0});
        moving_ = false;
        ++watchdog_trips_;
        last_stop_delay_s_ = now - last_command_s_;
      }
      const int steps = std::max(1, static_cast<int>(std::lround(tick_s / episode_.scene.dt)));
      step(steps);
    }
  }

 private:
  void refuse(pb::Reply* rep, const std::string& why) {
    rep->Clear();
    rep->set_ok(false);
    rep->set_error(why);
  }

  void dispatch(const pb::Request& req, pb::Reply* rep) {
    rep->set_ok(true);
    switch (req.body_case()) {
      case pb::Request::kHello:
        return hello(req.hello(), rep);
      case pb::Request::kStartEpisode:
        return start(req.start_episode(), rep);
      case pb::Request::kObserve:
        return observe(rep);
      case pb::Request::kCommand:
        return command(req.command(), rep);
      case pb::Request::kStopEpisode:
        return stop_episode(req.stop_episode(), rep);
      case pb::Request::kEmergencyStop:
        estopped_ = true;
        halt();
        if (lifecycle_ == pb::ACTIVE) lifecycle_ = pb::INACTIVE;
        std::cerr << "robot-server: EMERGENCY STOP (" << req.emergency_stop().reason() << "); latched until reset"
                  << std::endl;
        return;
      case pb::Request::kResetEmergencyStop:
        estopped_ = false;
        std::cerr << "robot-server: emergency stop reset" << std::endl;
        return;
      case pb::Request::kHeartbeat:
        return heartbeat(rep);
      case pb::Request::kTeleop:
        return teleop(rep);
      case pb::Request::BODY_NOT_SET:
        return refuse(rep, "the request has no body");
    }
  }

  void hello(const pb::Hello& h, pb::Reply* rep) {
    if (lifecycle_ == pb::ACTIVE)
      std::cerr << "robot-server: a new client (" << h.client() << ") ends the running episode" << std::endl;
    halt();
    lifecycle_ = pb::INACTIVE;
    pb::HelloReply* m = rep->mutable_hello();
    m->set_robot(o_.robot);
    m->set_effectors(o_.effectors);
    pb::Limits* l = m->mutable_limits();
    l->set_max_speed(o_.max_speed);
    for (double x : o_.workspace_min) l->add_workspace_min(x);
    for (double x : o_.workspace_max) l->add_workspace_max(x);
    l->set_watchdog_ms(o_.watchdog_ms);
    m->set_can_reset(!o_.like_hardware);
    m->set_can_score(o_.score);
    m->set_privileged_state(!o_.like_hardware);
    m->set_realtime(o_.realtime);
    m->set_can_teleop(o_.teleop != "none");
  }

  void start(const pb::StartEpisode& msg, pb::Reply* rep) {
    if (estopped_) return refuse(rep, "the emergency stop is latched; reset it first");
    if (lifecycle_ != pb::INACTIVE)
      return refuse(rep, lifecycle_ == pb::ACTIVE ? "an episode is running; stop it first" : "say Hello first");
    EpisodeScene episode;
    EpisodeStart start;
    if (Status s = robot::decode_start(msg, &episode, &start); !s) return refuse(rep, "start_episode: " + s.message);
    if (episode.scene.grippers.size() != o_.effectors)
      return refuse(rep, "the scene has " + std::to_string(episode.scene.grippers.size()) +
                             " grippers; this robot has " + std::to_string(o_.effectors));
    task_.reset();
    teleoperator_.reset();
    if (start.teleop && o_.teleop == "none")
      return refuse(rep, "this robot has no teleoperator (robot-server --teleop)");
    if (o_.score || start.teleop) {
      const LoadedPlugin* t = registry_.find(PluginKind::task, start.task);
      if (!t) return refuse(rep, "no task plugin '" + start.task + "' on the robot side to score or teleoperate it");
      task_ = t->descriptor->create_task();
      // the scripted teleoperator: the task's expert, on the scene as the robot received it
      if (start.teleop) teleoperator_ = task_->make_expert(episode);
    }
    if (Status s = backend_->build(episode.scene); !s)
      return refuse(rep, "cannot reset to the sampled scene: " + s.message);
    episode_ = std::move(episode);
    start_ = start;
    points_rng_ = Rng(start.seed, "points");
    noise_rng_ = Rng(start.seed, "robot_camera");
    velocity_.assign(o_.effectors, {0, 0, 0});
    closed_.assign(o_.effectors, false);
    moving_ = false;
    failed_ = false;
    last_seq_ = 0;
    last_command_s_ = monotonic_s();
    lifecycle_ = pb::ACTIVE;
  }

  void observe(pb::Reply* rep) {
    if (lifecycle_ != pb::ACTIVE) return refuse(rep, "observe: no episode is running");
    if (o_.capture_latency_ms > 0) sleep_unlocked(o_.capture_latency_ms);
    const double captured = monotonic_s();
    Observation obs;
    if (Status s = camera_.observe(*backend_, episode_, points_rng_, &obs); !s)
      return refuse(rep, "camera: " + s.message);
    pb::Observation* m = rep->mutable_observation();
    const int n = obs.num_points();
    for (int i = 0; i < n; ++i) {
      if (o_.drop_fraction > 0 && noise_rng_.uniform() < o_.drop_fraction) continue;
      for (int d = 0; d < 3; ++d)
        m->add_points(obs.points[3 * i + d] +
                      (o_.point_noise_std > 0 ? static_cast<float>(noise_rng_.normal(0, o_.point_noise_std)) : 0.f));
    }
    WorldState st;
    backend_->read_state(&st);
    for (double x : st.gripper_positions) m->add_ee_pos(static_cast<float>(x));
    for (bool c : closed_) m->add_gripper(c ? 1.f : 0.f);
    m->set_capture_time_s(captured);
    m->set_capture_latency_s(monotonic_s() - captured);
    if (!o_.like_hardware) robot::encode_state(st, m->mutable_state());
  }

  void command(const pb::Command& cmd, pb::Reply* rep) {
    if (estopped_) return refuse(rep, "command refused: the emergency stop is latched");
    if (lifecycle_ != pb::ACTIVE)
      return refuse(rep, "command refused: no episode is running (motion only when active)");
    if (failed_) return refuse(rep, "command refused: the simulated world has failed");
    if (Status s = robot::check_command(cmd, o_.effectors, o_.max_speed); !s) return refuse(rep, s.message);
    if (cmd.seq() <= last_seq_)
      return refuse(rep, "command seq " + std::to_string(cmd.seq()) + " is not after " + std::to_string(last_seq_) +
                             "; stale or replayed");
    if (o_.command_latency_ms > 0) sleep_unlocked(o_.command_latency_ms);
    last_seq_ = cmd.seq();
    last_command_s_ = monotonic_s();
    WorldState st;
    backend_->read_state(&st);
    bool clamped = false;
    for (uint32_t e = 0; e < o_.effectors; ++e)
      for (int d = 0; d < 3; ++d) {
        double v = cmd.velocity(3 * e + d);
        const double x = st.gripper_positions[3 * e + d];
        // the workspace clamp: no motion further out of the box
        if ((x <= o_.workspace_min[d] && v < 0) || (x >= o_.workspace_max[d] && v > 0)) {
          v = 0;
          clamped = true;
        }
        velocity_[e][d] = v;
      }
    std::vector<bool> closed(cmd.closed().begin(), cmd.closed().end());
    if (Status s = apply_grasp(*backend_, st, closed); !s) {
      failed_ = true;
      return refuse(rep, "grasp: " + s.message);
    }
    closed_ = closed;
    rep->mutable_command()->set_seq(cmd.seq());
    rep->mutable_command()->set_clamped(clamped);
    if (o_.realtime) {
      moving_ = true;
      stop_at_ = last_command_s_ + std::min(cmd.duration_s(), o_.watchdog_ms / 1000.0);
      return;
    }
    const int steps = std::max(1, static_cast<int>(std::lround(cmd.duration_s() / episode_.scene.dt)));
    step(steps);
    backend_->read_state(&st);
    if (!o_.like_hardware) robot::encode_state(st, rep->mutable_command()->mutable_state());
  }

  void stop_episode(const pb::StopEpisode& msg, pb::Reply* rep) {
    if (lifecycle_ != pb::ACTIVE) return refuse(rep, "stop_episode: no episode is running");
    halt();
    lifecycle_ = pb::INACTIVE;
    if (task_ && o_.score && !msg.aborted()) {
      WorldState st;
      backend_->read_state(&st);
      rep->mutable_stop()->set_scored(true);
      rep->mutable_stop()->set_score(st.failed ? 0.0 : task_->reward(episode_, st));
      rep->mutable_stop()->set_scored_by("robot:" + o_.robot);
    }
  }

  // The operator's command for the next control step: here the task's expert, acting on what the robot
  // measures (its gripper positions and states), as a person at a teleoperation device would.
  void teleop(pb::Reply* rep) {
    if (lifecycle_ != pb::ACTIVE) return refuse(rep, "teleop: no episode is running");
    if (!teleoperator_) return refuse(rep, "teleop: this episode was not started as a teleoperated demonstration");
    WorldState st;
    backend_->read_state(&st);
    Observation ob;
    ob.ee_pos.assign(st.gripper_positions.begin(), st.gripper_positions.end());
    for (bool c : closed_) ob.gripper.push_back(c ? 1.f : 0.f);
    const Action a = teleoperator_->act(ob);
    pb::TeleopReply* m = rep->mutable_teleop();
    for (uint32_t e = 0; e < o_.effectors; ++e) {
      for (int d = 0; d < 3; ++d) m->add_velocity(std::clamp<double>(a.values[4 * e + d], -o_.max_speed, o_.max_speed));
      m->add_closed(a.values[4 * e + 3] >= 0.5f);
    }
    m->set_done(teleoperator_->finished());
    m->set_operator_name(o_.teleop + ":" + start_.task);
  }

  void heartbeat(pb::Reply* rep) {
    pb::HeartbeatReply* m = rep->mutable_heartbeat();
    m->set_robot(o_.robot);
    m->set_watchdog_trips(watchdog_trips_);
    m->set_last_stop_delay_s(last_stop_delay_s_);
    m->set_last_command_age_s(last_seq_ > 0 ? monotonic_s() - last_command_s_ : -1.0);
    WorldState st;
    if (lifecycle_ != pb::UNCONFIGURED) backend_->read_state(&st);
    for (double x : st.gripper_positions) m->add_gripper_positions(x);
    m->set_refused(refused_);
  }

  void step(int steps) {
    if (Status s = backend_->advance(velocity_, steps); !s) {
      failed_ = true;
      std::cerr << "robot-server: the simulated world failed: " << s.message << std::endl;
    }
  }

  void halt() {
    std::fill(velocity_.begin(), velocity_.end(), std::array<double, 3>{0, 0, 0});
    moving_ = false;
  }

  // latency is simulated with the lock held: a real robot's driver is busy during it too
  static void sleep_unlocked(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

  const RobotServerOptions& o_;
  const PluginRegistry& registry_;
  std::mutex mutex_;
  std::unique_ptr<Backend> backend_;
  std::unique_ptr<Task> task_;
  std::unique_ptr<Expert> teleoperator_;
  CameraPipeline camera_;
  EpisodeScene episode_;
  EpisodeStart start_;
  Rng points_rng_{0}, noise_rng_{0};
  pb::Lifecycle lifecycle_ = pb::UNCONFIGURED;
  bool estopped_ = false, failed_ = false, moving_ = false;
  std::vector<std::array<double, 3>> velocity_;
  std::vector<bool> closed_;
  uint64_t last_seq_ = 0, watchdog_trips_ = 0, refused_ = 0;
  double last_command_s_ = 0, stop_at_ = 0, last_stop_delay_s_ = 0;
};

}  // namespace

int run_robot_server(const RobotServerOptions& o, const PluginRegistry& registry, const std::atomic<bool>& stop) {
  const bool curve = !o.curve_secret.empty() || !o.authorized_keys.empty();
  if (!is_loopback(o.endpoint) && !curve) {
    std::cerr << "robot-server: " << o.endpoint
              << " is not a loopback address; anyone on that network could drive the robot. Bind tcp://127.0.0.1:PORT, "
                 "or give "
                 "the robot CURVE keys: --curve-secret ROBOT.key_secret --authorized-keys DIR (equivbench robot-keys; "
                 "docs/hardware.md)"
              << std::endl;
    return kExitError;
  }
  try {
    robot::CurveKeys keys;
    std::vector<std::string> authorized;
    if (curve) {
      if (o.curve_secret.empty() || o.authorized_keys.empty())
        throw std::runtime_error("robot-server: CURVE needs both --curve-secret and --authorized-keys");
      if (!zmq_has("curve")) throw std::runtime_error("robot-server: this libzmq is built without CURVE");
      for (const Status& s : {robot::read_key_file(o.curve_secret, true, &keys),
                              robot::read_authorized_keys(o.authorized_keys, &authorized)})
        if (!s) throw std::runtime_error("robot-server: " + s.message);
    }
    SimulatedRobot robot(o, registry);
    zmq::context_t context(1);
    std::unique_ptr<robot::CurveGate> gate;
    if (curve) gate = std::make_unique<robot::CurveGate>(context, authorized);
    zmq::socket_t socket(context, zmq::socket_type::rep);
    socket.set(zmq::sockopt::linger, 0);
    if (curve) {
      socket.set(zmq::sockopt::curve_server, true);
      socket.set(zmq::sockopt::curve_secretkey, keys.secret_key);
    }
    socket.bind(o.endpoint);
    // the bound address, with the port the system chose for tcp://127.0.0.1:* (tests read it from here)
    std::cerr << "robot-server: " << o.robot << " (" << o.backend << ", " << (o.realtime ? "real time" : "lock-step")
              << ", watchdog " << o.watchdog_ms << " ms"
              << (curve ? ", CURVE: " + std::to_string(authorized.size()) + " authorized keys" : "")
              << ") serving protocol " << robot::kProtocolVersion << " on " << socket.get(zmq::sockopt::last_endpoint)
              << std::endl;
    std::thread physics;
    if (o.realtime) physics = std::thread([&] { robot.physics_loop(stop); });
    zmq::pollitem_t items[] = {{socket.handle(), 0, ZMQ_POLLIN, 0},
                               {gate ? gate->socket().handle() : nullptr, 0, ZMQ_POLLIN, 0}};
    while (!stop) {
      try {
        zmq::poll(items, gate ? 2 : 1, std::chrono::milliseconds(50));
      } catch (const zmq::error_t& e) {
        if (e.num() == EINTR) continue;  // the stop signal
        throw;
      }
      if (gate && (items[1].revents & ZMQ_POLLIN)) gate->handle();
      if (!(items[0].revents & ZMQ_POLLIN)) continue;
      zmq::message_t frame;
      if (!socket.recv(frame, zmq::recv_flags::dontwait)) continue;
      pb::Reply rep;
      robot.handle(frame, &rep);
      socket.send(robot::to_frame(rep), zmq::send_flags::none);
    }
    if (physics.joinable()) physics.join();
    socket.close();
    if (o.endpoint.rfind("ipc://", 0) == 0) ::unlink(o.endpoint.substr(6).c_str());
    std::cerr << "robot-server: stopped" << std::endl;
    return kExitOk;
  } catch (const zmq::error_t& e) {
    std::cerr << "robot-server: " << o.endpoint << ": " << e.what() << std::endl;
    return kExitError;
  } catch (const std::exception& e) {
    std::cerr << e.what() << std::endl;
    return kExitError;
  }
}

namespace {
std::atomic<bool> g_server_stop{false};
void on_server_signal(int) { g_server_stop = true; }
}  // namespace

int serve_robot_until_signalled(const RobotServerOptions& options, const PluginRegistry& registry) {
  struct sigaction sa {};
  sa.sa_handler = on_server_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return run_robot_server(options, registry, g_server_stop);
}

}  // namespace equivbench
