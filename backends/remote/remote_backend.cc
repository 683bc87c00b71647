// The `remote` backend: a robot (real, or the reference server's simulated one) behind the robot
// protocol (docs/hardware.md). The robot delivers its own clouds ("observation") and closes its own
// grippers ("grips"); this side paces the control loop and keeps the robot's watchdog fed.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "equivbench/params.h"
#include "equivbench/plugin.h"
#include "robot_protocol.h"

namespace equivbench {
namespace {

namespace pb = robot::pb;

std::vector<ParamSpec> remote_specs() {
  return {
      {"endpoint", ParamType::text, "tcp://127.0.0.1:5555", "the robot server's ZeroMQ address"},
      {"timeout_ms", ParamType::integer, "5000",
       "longest wait for one reply; then the robot counts as lost and the cell fails, ms"},
      {"control_rate_hz", ParamType::number, "0",
       "real-time robots: control steps per second (0 = the task's 1/control_dt)"},
      {"keepalive_ms", ParamType::integer, "50",
       "real-time robots: resend the held command this often within a step, ms"},
      {"serve", ParamType::text, "",
       "start a reference robot server over this physics backend for the run (ignores endpoint)"},
      {"operator", ParamType::text, "",
       "who sets up and scores episodes on a robot that cannot reset or score (\"\" = nobody)"},
      {"server_key", ParamType::text, "",
       "the robot's CURVE public key file (ROBOT.key); needed for a non-loopback endpoint"},
      {"client_key", ParamType::text, "",
       "this harness's CURVE key pair (NAME.key_secret), whose NAME.key the robot authorizes"},
      {"operator_console", ParamType::text, "/dev/tty",
       "where the operator reads instructions and answers (a file of answers for scripted runs)"},
  };
}

// The operator of a robot that cannot reset: reads the set-up instructions and answers on a console
// (the terminal; a file of prepared answers in scripted runs). One line per answer.
class Operator {
 public:
  Operator(std::string name, const std::string& console)
      : name_(std::move(name)), in_(console), out_(console == "/dev/tty" ? console : "/dev/stderr", std::ios::app) {
    if (!in_) throw std::runtime_error("remote: operator '" + name_ + "' has no console: cannot open " + console);
  }
  const std::string& name() const { return name_; }
  void say(const std::string& text) { out_ << text << std::flush; }
  // next answer, or "" at the end of the console's input
  bool answer(std::string* line) { return static_cast<bool>(std::getline(in_, *line)); }

 private:
  std::string name_;
  std::ifstream in_;
  std::ofstream out_;
};

// One episode at a time on a robot: cells running in parallel take turns (an advisory lock per
// endpoint, held from begin_episode to end_episode).
class RobotTurn {
 public:
  explicit RobotTurn(const std::string& endpoint) {
    const std::string path = "/tmp/equivbench-robot-" + std::to_string(std::hash<std::string>{}(endpoint)) + ".lock";
    fd_ = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0600);
    if (fd_ >= 0) ::flock(fd_, LOCK_EX);
  }
  ~RobotTurn() {
    if (fd_ >= 0) ::close(fd_);  // releases the lock
  }

 private:
  int fd_ = -1;
};

// A reference robot server started for this backend's lifetime (`serve: bullet`): a child process
// `equivbench robot-server` on a private ipc:// endpoint, so parallel cells never share a robot.
class ServedRobot {
 public:
  ServedRobot(const std::string& physics, std::string* endpoint) {
    static std::atomic<int> counter{0};
    *endpoint = "ipc:///tmp/equivbench-robot-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
    const std::string exe = executable();
    const std::string name = "reference-" + physics;  // no allocation after fork: other threads may hold malloc's lock
    const pid_t parent = ::getpid();
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("remote: cannot start the robot server (fork failed)");
    if (pid_ == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // never outlive the cell that started it
      if (::getppid() != parent) ::_exit(1);
      ::execl(exe.c_str(), exe.c_str(), "robot-server", "--backend", physics.c_str(), "--endpoint", endpoint->c_str(),
              "--name", name.c_str(), "--teleop", "expert", static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  ~ServedRobot() {
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
  // true while the child runs; else the reason it ended
  bool alive(std::string* why) {
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == 0) return true;
    *why = WIFEXITED(status) ? "exited with status " + std::to_string(WEXITSTATUS(status)) : "was killed by a signal";
    pid_ = -1;
    return false;
  }

 private:
  // the equivbench executable: this process when it is one, else $EQUIVBENCH_EXE (tests)
  static std::string executable() {
    if (const char* e = std::getenv("EQUIVBENCH_EXE")) return e;
    std::error_code ec;
    const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec && self.filename() == "equivbench") return self.string();
    throw std::runtime_error("remote: `serve` needs the equivbench executable; set EQUIVBENCH_EXE");
  }
  pid_t pid_ = -1;
};

class RemoteBackend final : public Backend {
 public:
  explicit RemoteBackend(const ParamMap& values) {
    Params p(values, remote_specs());
    endpoint_ = p.text("endpoint");
    timeout_ms_ = static_cast<int>(p.integer("timeout_ms"));
    control_rate_hz_ = p.number("control_rate_hz");
    keepalive_ms_ = static_cast<int>(p.integer("keepalive_ms"));
    if (timeout_ms_ <= 0 || keepalive_ms_ <= 0 || control_rate_hz_ < 0)
      throw BadParam("remote: timeout_ms and keepalive_ms must be > 0 and control_rate_hz >= 0");
    serve_ = p.text("serve");
    operator_name_ = p.text("operator");
    operator_console_ = p.text("operator_console");
    server_key_ = p.text("server_key");
    client_key_ = p.text("client_key");
  }

  Status build(const SceneDesc&) override {
    return Status::error("the remote backend starts episodes with begin_episode (it needs the camera and the task)");
  }

  Status begin_episode(const EpisodeScene& episode, const EpisodeStart& start) override {
    if (Status s = connect(static_cast<uint32_t>(episode.scene.grippers.size())); !s) return s;
    if (!hello_.can_reset() && operator_name_.empty())
      return Status::error(
          std::string(kBackendUnavailable) + "robot '" + hello_.robot() +
          "' cannot reset to a sampled scene: name the person who sets it up (backend parameter operator)");
    if (start.teleop && !hello_.can_teleop())
      return Status::error(std::string(kBackendUnavailable) + "robot '" + hello_.robot() +
                           "' has no teleoperation device (its Hello reply says can_teleop false)");
    // our turn on the robot until end_episode; a refused start gives it back at once (a second lock of
    // the same file by this process would wait for itself)
    turn_.reset();
    turn_ = std::make_unique<RobotTurn>(endpoint_);
    pb::Request req;
    robot::encode_start(episode, start, req.mutable_start_episode());
    Status started = Status::success();
    if (!hello_.can_reset()) {
      const std::string text = instructions(episode, start);
      req.mutable_start_episode()->set_instructions(text);
      started = ask_to_set_up(text);
    }
    pb::Reply rep;
    if (started) started = link_->call(req, &rep);
    if (!started) {
      turn_.reset();
      return started;
    }
    effectors_ = static_cast<uint32_t>(episode.scene.grippers.size());
    control_dt_ = control_rate_hz_ > 0 ? 1.0 / control_rate_hz_ : episode.control_dt;
    physics_dt_ = episode.scene.dt;
    closed_.assign(effectors_, false);
    state_ = WorldState();
    for (const GripperBody& g : episode.scene.grippers)
      state_.gripper_positions.insert(state_.gripper_positions.end(), g.position.begin(), g.position.end());
    state_.held_node.assign(effectors_, -1);
    active_ = true;
    return Status::success();
  }

  Status observe(Observation* obs) override {
    pb::Request req;
    req.mutable_observe();
    pb::Reply rep;
    if (Status s = link_->call(req, &rep); !s) return s;
    const pb::Observation& o = rep.observation();
    if (o.points_size() % 3 != 0 || static_cast<uint32_t>(o.ee_pos_size()) != 3 * effectors_)
      return Status::error("robot observation: " + std::to_string(o.points_size()) + " point values, " +
                           std::to_string(o.ee_pos_size()) + " end-effector values for " + std::to_string(effectors_) +
                           " effectors");
    // points without depth (NaN) are passed on: the episode loop drops them and counts them
    obs->points.assign(o.points().begin(), o.points().end());
    obs->ee_pos.assign(o.ee_pos().begin(), o.ee_pos().end());
    return take_state(o.has_state() ? &o.state() : nullptr, o.ee_pos());
  }

  Status teleop(Action* command, bool* done) override {
    if (!active_) return Status::error("no episode is running on the robot");
    pb::Request req;
    req.mutable_teleop();
    pb::Reply rep;
    if (Status s = link_->call(req, &rep); !s) return s;
    const pb::TeleopReply& t = rep.teleop();
    if (static_cast<uint32_t>(t.velocity_size()) != 3 * effectors_ ||
        static_cast<uint32_t>(t.closed_size()) != effectors_)
      return Status::error("robot teleop: " + std::to_string(t.velocity_size()) + " velocity values and " +
                           std::to_string(t.closed_size()) + " gripper states for " + std::to_string(effectors_) +
                           " effectors");
    command->values.assign(4 * effectors_, 0.f);
    for (uint32_t e = 0; e < effectors_; ++e) {
      for (int d = 0; d < 3; ++d) command->values[4 * e + d] = static_cast<float>(t.velocity(3 * e + d));
      command->values[4 * e + 3] = t.closed(e) ? 1.f : 0.f;
    }
    *done = t.done();
    return Status::success();
  }

  Status grip(const std::vector<bool>& closed) override {
    if (closed.size() != effectors_)
      return Status::error("grip: " + std::to_string(closed.size()) + " states for " + std::to_string(effectors_) +
                           " effectors");
    closed_ = closed;
    return Status::success();
  }

  Status advance(const std::vector<std::array<double, 3>>& velocity, int substeps) override {
    if (!active_) return Status::error("no episode is running on the robot");
    pb::Request req;
    pb::Command* cmd = req.mutable_command();
    // within the robot's advertised limit (0: none advertised), so that the robot never refuses a policy's command
    const double limit = hello_.limits().max_speed() > 0 ? hello_.limits().max_speed() : 1e9;
    for (const auto& v : velocity)
      for (double c : v) cmd->add_velocity(std::clamp(c, -limit, limit));
    for (bool c : closed_) cmd->add_closed(c);
    const double duration = hello_.realtime() ? control_dt_ : substeps * physics_dt_;
    cmd->set_duration_s(duration);
    const auto start = std::chrono::steady_clock::now();
    const auto until = start + std::chrono::duration<double>(duration);
    pb::Reply rep;
    for (;;) {
      cmd->set_seq(++seq_);
      if (Status s = link_->call(req, &rep); !s) return s;
      if (!hello_.realtime()) break;
      // a real-time robot moves while we wait: keep its watchdog fed until the step is over
      const auto next = std::chrono::steady_clock::now() + std::chrono::milliseconds(keepalive_ms_);
      if (next >= until) {
        std::this_thread::sleep_until(until);
        break;
      }
      std::this_thread::sleep_until(next);
    }
    if (rep.command().has_state())
      if (Status s = take_state(&rep.command().state(), {}); !s) return s;
    if (state_.failed) return Status::error(state_.failure);
    return Status::success();
  }

  Status end_episode(EpisodeEnd* end) override {
    if (!active_) return Status::success();
    active_ = false;
    pb::Request req;
    req.mutable_stop_episode();
    pb::Reply rep;
    Status s = link_->call(req, &rep);
    if (s && rep.stop().scored()) {
      end->scored = true;
      end->score = rep.stop().score();
      end->scored_by = rep.stop().scored_by().empty() ? "robot" : rep.stop().scored_by();
    } else if (s && !hello_.privileged_state() && operator_) {
      s = ask_for_score(end);
    }
    turn_.reset();
    return s;
  }

  Status attach(int, int, int) override { return Status::error("the remote robot closes its own grippers (grip)"); }
  Status release(int) override { return Status::error("the remote robot opens its own grippers (grip)"); }
  void read_state(WorldState* state) const override { *state = state_; }
  Status set_joint_angles(const std::vector<double>&) override {
    return Status::error("a robot cannot set joint angles kinematically (pre-training snapshots need a simulator)");
  }
  void triangles(TriangleSoup* soup) const override { soup->clear(); }

  ~RemoteBackend() override {
    if (active_ && link_) {  // an episode cut short (an exception in the harness): stop the robot, ask nobody
      pb::Request req;
      req.mutable_stop_episode()->set_aborted(true);
      req.mutable_stop_episode()->set_reason("the harness ended the episode early");
      pb::Reply rep;
      (void)link_->call(req, &rep);
    }
  }

 private:
  // The robot's key and ours, for a CURVE robot; a network endpoint without them is refused here, so
  // that nothing unencrypted leaves this machine.
  Status security(robot::ClientSecurity* out) const {
    if (server_key_.empty() && client_key_.empty()) {
      if (!serve_.empty() || robot::is_loopback(endpoint_)) return Status::success();
      return Status::error(
          std::string(kBackendUnavailable) + endpoint_ +
          " is not a loopback address: set the backend parameters server_key (the robot's ROBOT.key) and client_key "
          "(this harness's NAME.key_secret) so the link is authenticated and encrypted (docs/hardware.md section 2)");
    }
    if (server_key_.empty() || client_key_.empty())
      return Status::error(std::string(kBackendUnavailable) + "remote: CURVE needs both server_key and client_key");
    robot::CurveKeys robot_keys;
    for (const Status& s :
         {robot::read_key_file(server_key_, false, &robot_keys), robot::read_key_file(client_key_, true, &out->client)})
      if (!s) return Status::error(std::string(kBackendUnavailable) + s.message);
    out->server_public_key = robot_keys.public_key;
    return Status::success();
  }

  Status connect(uint32_t effectors) {
    if (link_) return Status::success();
    robot::ClientSecurity keys;
    if (Status s = security(&keys); !s) return s;
    if (!serve_.empty() && !served_) {
      try {
        served_ = std::make_unique<ServedRobot>(serve_, &endpoint_);
      } catch (const std::exception& e) {
        return Status::error(e.what());
      }
    }
    pb::Request req;
    req.mutable_hello()->set_client("equivbench remote backend");
    req.mutable_hello()->set_effectors(effectors);
    pb::Reply rep;
    // a server just started needs a moment to load its plugins: retry Hello briefly
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(served_ ? 30 : 0);
    for (;;) {
      link_ = std::make_unique<robot::RobotLink>(endpoint_, served_ ? 500 : timeout_ms_, keys);
      Status s = link_->call(req, &rep);
      if (s) break;
      std::string why;
      if (!served_ || std::chrono::steady_clock::now() > give_up || !served_->alive(&why)) {
        link_.reset();
        return served_ && !why.empty() ? Status::error(std::string(kBackendUnavailable) +
                                                       "the reference robot server (" + serve_ + ") " + why)
                                       : s;
      }
    }
    // the start-up probe's short timeout is over
    if (served_) link_ = std::make_unique<robot::RobotLink>(endpoint_, timeout_ms_, keys);
    hello_ = rep.hello();
    if (hello_.effectors() != effectors) {
      link_.reset();
      return Status::error("robot '" + hello_.robot() + "' has " + std::to_string(hello_.effectors()) +
                           " end effectors; the task needs " + std::to_string(effectors));
    }
    return Status::success();
  }

  // What the operator sets up: the task, the episode, and the sampled offsets and scales (scene.info).
  static std::string instructions(const EpisodeScene& episode, const EpisodeStart& start) {
    std::string text = "task " + start.task + ", setup " + start.setup + ", " + start.kind + " episode " +
                       std::to_string(start.index) + ":\n";
    for (const auto& [k, v] : episode.info)
      if (k != "kind") text += "  " + k + " = " + v + "\n";
    text +=
        "  (dx, dy: metres from the demonstration pose; psi: radians about the vertical; scale_*: sizes relative to "
        "it)\n";
    if (!start.instructions.empty()) text += start.instructions + "\n";
    return text;
  }

  Status ask_to_set_up(const std::string& text) {
    try {
      if (!operator_) operator_ = std::make_unique<Operator>(operator_name_, operator_console_);
    } catch (const std::exception& e) {
      return Status::error(std::string(kBackendUnavailable) + e.what());
    }
    operator_->say("\n" + operator_->name() + ", set the scene up:\n" + text +
                   "press Enter when it is ready (or type abort): ");
    std::string line;
    if (!operator_->answer(&line) || line == "abort")
      return Status::error(std::string(kBackendUnavailable) + "operator " + operator_->name() +
                           " aborted the episode before it started");
    return Status::success();
  }

  Status ask_for_score(EpisodeEnd* end) {
    for (int tries = 0; tries < 3; ++tries) {
      operator_->say("score of this episode, 0 to 1 (or abort): ");
      std::string line;
      if (!operator_->answer(&line) || line == "abort") break;
      char* stop = nullptr;
      const double v = std::strtod(line.c_str(), &stop);
      if (!line.empty() && *stop == '\0' && v >= 0 && v <= 1) {
        end->scored = true;
        end->score = v;
        end->scored_by = "operator:" + operator_->name();
        return Status::success();
      }
      operator_->say("'" + line + "' is not a number in [0, 1]\n");
    }
    return Status::error(std::string(kBackendUnavailable) + "operator " + operator_->name() + " gave no score");
  }

  // The state after an observation or command: the robot's full state when it has one, else what a
  // real robot knows (its gripper positions).
  Status take_state(const pb::State* full, const google::protobuf::RepeatedField<float>& ee_pos) {
    if (full) {
      if (Status s = robot::decode_state(*full, &state_); !s) return Status::error("robot " + s.message);
      return Status::success();
    }
    if (!ee_pos.empty()) state_.gripper_positions.assign(ee_pos.begin(), ee_pos.end());
    state_.held_node.assign(effectors_, -1);
    return Status::success();
  }

  std::string endpoint_;
  int timeout_ms_ = 5000;
  double control_rate_hz_ = 0;
  int keepalive_ms_ = 50;
  std::string serve_;
  std::string operator_name_, operator_console_;
  std::string server_key_, client_key_;
  std::unique_ptr<Operator> operator_;
  std::unique_ptr<RobotTurn> turn_;
  std::unique_ptr<ServedRobot> served_;  // declared before link_: the link closes before the server stops
  std::unique_ptr<robot::RobotLink> link_;
  pb::HelloReply hello_;
  uint32_t effectors_ = 0;
  double control_dt_ = 0.2, physics_dt_ = 1.0 / 240;
  std::vector<bool> closed_;
  uint64_t seq_ = 0;
  bool active_ = false;
  WorldState state_;
};

PluginDescriptor describe() {
  PluginDescriptor d;
  d.kind = PluginKind::backend;
  d.name = "remote";
  d.version = "0.1.0";
  d.doc =
      "a robot behind the EquivBench robot protocol (ZeroMQ + protobuf); `equivbench robot-server` is a simulated one";
  // what the robot's world holds is the robot side's business: the task's needs are not checked here
  d.capabilities = {std::string(capability::rigid),       std::string(capability::articulated),
                    std::string(capability::cloth),       std::string(capability::hardware),
                    std::string(capability::observation), std::string(capability::grips),
                    std::string(capability::teleop)};
  d.params = remote_specs();
  d.libraries = {"libzmq " + std::to_string(ZMQ_VERSION_MAJOR) + "." + std::to_string(ZMQ_VERSION_MINOR) + "." +
                     std::to_string(ZMQ_VERSION_PATCH),
                 "protobuf " + std::to_string(GOOGLE_PROTOBUF_VERSION / 1000000) + "." +
                     std::to_string(GOOGLE_PROTOBUF_VERSION / 1000 % 1000) + "." +
                     std::to_string(GOOGLE_PROTOBUF_VERSION % 1000)};
  d.create_backend = [](const ParamMap& p) { return std::make_unique<RemoteBackend>(p); };
  return d;
}

}  // namespace
}  // namespace equivbench

EQUIVBENCH_PLUGIN(equivbench::describe())
