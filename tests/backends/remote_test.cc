// The robot path (docs/hardware.md): the remote backend against reference robot servers in child
// processes. Loopback episodes equal the wrapped engine's; every robot side passes one conformance
// suite (bad frames, bad commands, lifecycle, emergency stop); the watchdog stops a killed client.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "datagen.h"
#include "episode.h"
#include "exit_status.h"
#include "main_registry.h"
#include "robot_protocol.h"
#include "store.h"

namespace fs = std::filesystem;
using namespace equivbench;
namespace pb = equivbench::robot::pb;

namespace {

const PluginRegistry& registry() { return equivbench::testing::main_registry(); }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A robot side in a child process, bound to a port the system chose; the endpoint is read from the
// line every robot side prints when it is ready: "... serving protocol 1 on tcp://127.0.0.1:PORT".
class RobotProcess {
 public:
  explicit RobotProcess(std::vector<std::string> argv) {
    log_ = fs::temp_directory_path() /
           ("eb_robot_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++) + ".log");
    pid_ = ::fork();
    if (pid_ == 0) {
      FILE* f = std::freopen(log_.c_str(), "w", stderr);
      (void)f;
      std::vector<char*> args;
      for (auto& a : argv) args.push_back(a.data());
      args.push_back(nullptr);
      ::execvp(args[0], args.data());
      ::_exit(127);
    }
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    const std::string marker = "serving protocol " + std::to_string(robot::kProtocolVersion) + " on ";
    while (std::chrono::steady_clock::now() < give_up) {
      const std::string text = slurp(log_);
      if (auto at = text.find(marker); at != std::string::npos && text.find('\n', at) != std::string::npos) {
        endpoint_ = text.substr(at + marker.size(), text.find('\n', at) - at - marker.size());
        return;
      }
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ADD_FAILURE() << "the robot side did not come up: " << slurp(log_);
  }
  ~RobotProcess() {
    stop(SIGTERM);
    fs::remove(log_);
  }
  void stop(int sig) {
    if (pid_ <= 0) return;
    ::kill(pid_, sig);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  const std::string& endpoint() const { return endpoint_; }
  std::string log() const { return slurp(log_); }

 private:
  static inline int counter_ = 0;
  fs::path log_;
  pid_t pid_ = -1;
  std::string endpoint_;
};

std::vector<std::string> reference_server(std::vector<std::string> extra = {}) {
  std::vector<std::string> argv = {EQUIVBENCH_EXE, "robot-server", "--endpoint", "tcp://127.0.0.1:*"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return argv;
}

// One request, and the reply whether the robot accepted it or not.
pb::Reply call(robot::RobotLink& link, pb::Request req) {
  pb::Reply rep;
  Status s = link.call(req, &rep);
  if (!s && rep.error().empty()) ADD_FAILURE() << s.message;  // a link failure, not a refusal
  return rep;
}

pb::Request hello() {
  pb::Request r;
  r.mutable_hello()->set_client("remote_test");
  r.mutable_hello()->set_effectors(2);
  return r;
}

pb::Request start(const std::string& task = "object_cover") {
  const auto* t = registry().find(PluginKind::task, task);
  EpisodeScene scene;
  const EpisodeRequest req = EpisodeRequest::evaluation(0, task, "original", 0);
  EXPECT_TRUE(t->descriptor->create_task()->make_episode(req, &scene).ok);
  EpisodeStart st;
  st.task = task;
  st.seed = req.seed;
  pb::Request r;
  robot::encode_start(scene, st, r.mutable_start_episode());
  return r;
}

pb::Request command(uint64_t seq, std::array<double, 3> v0, double duration = 0.2) {
  pb::Request r;
  pb::Command* c = r.mutable_command();
  c->set_seq(seq);
  for (double x : v0) c->add_velocity(x);
  for (int d = 0; d < 3; ++d) c->add_velocity(0.0);
  c->add_closed(false);
  c->add_closed(false);
  c->set_duration_s(duration);
  return r;
}

pb::Request heartbeat() {
  pb::Request r;
  r.mutable_heartbeat();
  return r;
}

std::vector<double> gripper_positions(robot::RobotLink& link) {
  pb::Reply rep = call(link, heartbeat());
  return {rep.heartbeat().gripper_positions().begin(), rep.heartbeat().gripper_positions().end()};
}

// Sends raw bytes as one frame and parses the reply.
pb::Reply raw_call(const std::string& endpoint, const std::string& bytes) {
  zmq::context_t ctx(1);
  zmq::socket_t s(ctx, zmq::socket_type::req);
  s.set(zmq::sockopt::linger, 0);
  s.set(zmq::sockopt::rcvtimeo, 5000);
  s.connect(endpoint);
  s.send(zmq::buffer(bytes), zmq::send_flags::none);
  zmq::message_t frame;
  pb::Reply rep;
  EXPECT_TRUE(s.recv(frame, zmq::recv_flags::none)) << "no reply to a bad frame: the robot side stopped serving";
  EXPECT_TRUE(robot::parse_frame(frame, &rep));
  return rep;
}

class RemoteTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!registry().find(PluginKind::backend, "bullet")) GTEST_SKIP() << "the reference server wraps Bullet; not built";
  }
};

// ---------------------------------------------------------------------------------------------
// loopback: the same episodes through the protocol as on the engine itself

TEST_F(RemoteTest, LoopbackEpisodesEqualTheWrappedEngineExactly) {
  RobotProcess server(reference_server());
  const PluginDescriptor& bullet = *registry().find(PluginKind::backend, "bullet")->descriptor;
  const PluginDescriptor& remote = *registry().find(PluginKind::backend, "remote")->descriptor;
  for (const std::string task_name : {"cloth_fold", "object_cover", "box_close"}) {
    const PluginDescriptor& td = *registry().find(PluginKind::task, task_name)->descriptor;
    auto task = td.create_task();
    const EpisodeRequest req = EpisodeRequest::evaluation(0, task_name, "rot_scale", 1);
    EpisodeScene scene;
    ASSERT_TRUE(task->make_episode(req, &scene).ok);
    std::vector<EpisodeOutcome> outcomes;
    for (const PluginDescriptor* d : {&bullet, &remote}) {
      auto backend = d->create_backend(d == &remote ? ParamMap{{"endpoint", server.endpoint()}} : ParamMap{});
      std::string why;
      auto observer = make_observer(*d, &why);
      auto expert = task->make_expert(scene);
      EpisodeOptions opt = episode_options(*d, task_name, req);
      opt.record = true;
      outcomes.push_back(run_episode(
          *task, *backend, *observer, scene,
          [&](const Observation& o, Action* a) {
            *a = expert->act(o);
            return Status::success();
          },
          req.seed, opt));
    }
    const EpisodeOutcome &sim = outcomes[0], &robot = outcomes[1];
    EXPECT_EQ(robot.failure, "") << task_name;
    EXPECT_GT(sim.reward, 0.9) << task_name;
    EXPECT_EQ(robot.reward, sim.reward) << task_name;  // exactly: same engine, same steps, same points
    EXPECT_EQ(robot.steps, sim.steps) << task_name;
    EXPECT_EQ(robot.record.obs_points, sim.record.obs_points) << task_name << ": the clouds differ";
    EXPECT_EQ(robot.final_state.gripper_positions, sim.final_state.gripper_positions) << task_name;
  }
}

// ---------------------------------------------------------------------------------------------
// conformance: what every robot side must do (the reference server here; other robot sides with
// the same suite below)

class RobotConformance : public RemoteTest, public ::testing::WithParamInterface<std::string> {
 protected:
  std::vector<std::string> argv() const {
    if (GetParam() == "reference") return reference_server();
    if (GetParam() == "custom") {  // EQUIVBENCH_ROBOT_SIDE="program args..." (space-separated; docs/hardware.md)
      std::vector<std::string> argv;
      std::istringstream in(std::getenv("EQUIVBENCH_ROBOT_SIDE"));
      for (std::string word; in >> word;) argv.push_back(word);
      return argv;
    }
    // Debian's interpreter: python3-zmq and python3-protobuf are installed for it
    return {"/usr/bin/python3", std::string(PROJECT_SOURCE_DIR) + "/examples/robot_side/fake_arm.py",
            "--endpoint",       "tcp://127.0.0.1:*",
            "--proto-dir",      PROTO_DIR};
  }
};

TEST_P(RobotConformance, RefusesBadFramesAndWrongVersionsAndKeepsServing) {
  RobotProcess server(argv());
  pb::Reply r = raw_call(server.endpoint(), std::string("\xff\xff\xff\xff garbage", 13));
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error().find("not a robot protocol message"), std::string::npos) << r.error();
  pb::Request full = start();
  full.set_protocol(robot::kProtocolVersion);
  const std::string bytes = full.SerializeAsString();
  r = raw_call(server.endpoint(), bytes.substr(0, bytes.size() / 2));  // truncated
  EXPECT_FALSE(r.ok());
  pb::Request wrong = hello();
  wrong.set_protocol(robot::kProtocolVersion + 1);
  r = raw_call(server.endpoint(), wrong.SerializeAsString());
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error().find("protocol version " + std::to_string(robot::kProtocolVersion + 1)), std::string::npos)
      << r.error();
  robot::RobotLink link(server.endpoint(), 5000);
  EXPECT_TRUE(call(link, hello()).ok()) << "the robot side stopped serving after bad frames";
  EXPECT_GE(call(link, heartbeat()).heartbeat().refused(), 3u);
}

// Teleop is answered only inside an episode started for it (and only by a robot with a device).
TEST_P(RobotConformance, RefusesTeleopOutsideATeleoperatedEpisode) {
  RobotProcess server(argv());
  robot::RobotLink link(server.endpoint(), 5000);
  ASSERT_TRUE(call(link, hello()).ok());
  ASSERT_TRUE(call(link, start()).ok());
  pb::Request teleop;
  teleop.mutable_teleop();
  pb::Reply r = call(link, teleop);
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(r.error().empty());
  EXPECT_TRUE(call(link, heartbeat()).ok()) << "the robot side stopped serving after a Teleop request";
}

TEST_P(RobotConformance, RefusesBadCommandsAndNeverExecutesThem) {
  RobotProcess server(argv());
  robot::RobotLink link(server.endpoint(), 5000);
  pb::Reply r = call(link, command(1, {0.1, 0, 0}));
  EXPECT_FALSE(r.ok()) << "a command before any episode";
  ASSERT_TRUE(call(link, hello()).ok());
  r = call(link, command(1, {0.1, 0, 0}));
  EXPECT_FALSE(r.ok()) << "motion only when active";
  EXPECT_EQ(r.lifecycle(), pb::INACTIVE);
  ASSERT_TRUE(call(link, start()).ok());
  const std::vector<double> before = gripper_positions(link);
  ASSERT_EQ(before.size(), 6u);
  EXPECT_FALSE(call(link, command(1, {std::nan(""), 0, 0})).ok()) << "NaN velocity";
  EXPECT_FALSE(call(link, command(2, {0, 5.0, 0})).ok()) << "over the speed limit";
  pb::Request short_cmd = command(3, {0.1, 0, 0});
  short_cmd.mutable_command()->mutable_velocity()->RemoveLast();
  EXPECT_FALSE(call(link, short_cmd).ok()) << "wrong number of components";
  EXPECT_EQ(gripper_positions(link), before) << "a refused command moved the robot";
  r = call(link, command(10, {0.05, 0, 0}));
  ASSERT_TRUE(r.ok()) << r.error();
  const std::vector<double> moved = gripper_positions(link);
  EXPECT_NE(moved, before) << "a valid command did not move the robot";
  r = call(link, command(9, {0.05, 0, 0}));
  EXPECT_FALSE(r.ok()) << "sequence number going backwards";
  EXPECT_NE(r.error().find("seq"), std::string::npos) << r.error();
  EXPECT_EQ(gripper_positions(link), moved);
  EXPECT_TRUE(call(link, heartbeat()).ok());
}

TEST_P(RobotConformance, EmergencyStopLatchesUntilReset) {
  RobotProcess server(argv());
  robot::RobotLink link(server.endpoint(), 5000);
  ASSERT_TRUE(call(link, hello()).ok());
  ASSERT_TRUE(call(link, start()).ok());
  pb::Request estop;
  estop.mutable_emergency_stop()->set_reason("test");
  pb::Reply r = call(link, estop);
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.estopped());
  EXPECT_NE(r.lifecycle(), pb::ACTIVE) << "an e-stop ends the episode";
  const std::vector<double> held = gripper_positions(link);
  for (uint64_t seq = 1; seq <= 3; ++seq) {
    r = call(link, command(seq, {0.05, 0, 0}));
    EXPECT_FALSE(r.ok()) << "command " << seq << " after the e-stop";
    EXPECT_TRUE(r.estopped());
  }
  EXPECT_FALSE(call(link, start()).ok()) << "no new episode while the e-stop is latched";
  EXPECT_TRUE(call(link, hello()).estopped()) << "Hello must not clear the e-stop";
  EXPECT_EQ(gripper_positions(link), held);
  pb::Request reset;
  reset.mutable_reset_emergency_stop();
  r = call(link, reset);
  EXPECT_TRUE(r.ok());
  EXPECT_FALSE(r.estopped());
  ASSERT_TRUE(call(link, hello()).ok());
  ASSERT_TRUE(call(link, start()).ok());
  EXPECT_TRUE(call(link, command(1, {0.05, 0, 0})).ok());
}

TEST_P(RobotConformance, LifecycleGoesUnconfiguredInactiveActiveInactive) {
  RobotProcess server(argv());
  robot::RobotLink link(server.endpoint(), 5000);
  EXPECT_EQ(call(link, heartbeat()).lifecycle(), pb::UNCONFIGURED);
  EXPECT_FALSE(call(link, start()).ok()) << "an episode before Hello";
  EXPECT_EQ(call(link, hello()).lifecycle(), pb::INACTIVE);
  EXPECT_EQ(call(link, start()).lifecycle(), pb::ACTIVE);
  EXPECT_FALSE(call(link, start()).ok()) << "a second episode while one runs";
  pb::Request observe;
  observe.mutable_observe();
  pb::Reply r = call(link, observe);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_GT(r.observation().points_size(), 0);
  EXPECT_EQ(r.observation().points_size() % 3, 0);
  EXPECT_EQ(r.observation().ee_pos_size(), 6);
  pb::Request stop;
  stop.mutable_stop_episode();
  EXPECT_EQ(call(link, stop).lifecycle(), pb::INACTIVE);
  EXPECT_FALSE(call(link, command(1, {0.05, 0, 0})).ok()) << "motion after the episode";
}

// A lab checks its own robot side with EQUIVBENCH_ROBOT_SIDE set: the suite then runs it as "custom".
std::vector<std::string> robot_sides() {
  std::vector<std::string> sides = {"reference", "python"};
  if (std::getenv("EQUIVBENCH_ROBOT_SIDE")) sides.push_back("custom");
  return sides;
}
INSTANTIATE_TEST_SUITE_P(RobotSides, RobotConformance, ::testing::ValuesIn(robot_sides()),
                         [](const auto& info) { return info.param; });

// ---------------------------------------------------------------------------------------------
// safety on the wall clock

// A client that streams a command every 50 ms until it is killed.
pid_t streaming_client(const std::string& endpoint) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  robot::RobotLink link(endpoint, 2000);
  pb::Reply rep;
  pb::Request h = hello(), s = start();
  if (!link.call(h, &rep) || !link.call(s, &rep)) ::_exit(2);
  for (uint64_t seq = 1;; ++seq) {
    pb::Request c = command(seq, {0, 0, 0.05});
    (void)link.call(c, &rep);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

TEST_F(RemoteTest, WatchdogStopsTheEffectorsOfAKilledClient) {
  const int watchdog_ms = 200;
  const double control_period_s = 0.2;  // the tasks' control step
  RobotProcess server(reference_server({"--realtime", "--watchdog-ms", std::to_string(watchdog_ms)}));
  const pid_t client = streaming_client(server.endpoint());
  robot::RobotLink link(server.endpoint(), 5000);
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  const std::vector<double> a = gripper_positions(link);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const std::vector<double> b = gripper_positions(link);
  ASSERT_EQ(a.size(), 6u);
  EXPECT_GT(b[2], a[2] + 0.005) << "the streamed command did not move the gripper";
  ::kill(client, SIGKILL);
  int status = 0;
  ::waitpid(client, &status, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(watchdog_ms + 400));
  pb::Reply r = call(link, heartbeat());
  EXPECT_GE(r.heartbeat().watchdog_trips(), 1u);
  // measured on the robot side's own clock: last valid command -> effectors stopped
  EXPECT_LE(r.heartbeat().last_stop_delay_s(), watchdog_ms / 1000.0 + control_period_s + 0.05);
  const std::vector<double> c = gripper_positions(link);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(gripper_positions(link), c) << "the gripper still moves after the watchdog";
  std::cout << "watchdog: stopped " << 1000 * r.heartbeat().last_stop_delay_s() << " ms after the last command"
            << std::endl;
}

// A start the robot refuses ends that episode only: the next one on the same backend runs (the
// backend gives its turn on the robot back).
TEST_F(RemoteTest, ARefusedStartEndsOnlyItsEpisode) {
  RobotProcess server(reference_server());
  const PluginDescriptor& remote = *registry().find(PluginKind::backend, "remote")->descriptor;
  auto backend = remote.create_backend({{"endpoint", server.endpoint()}});
  auto task = registry().find(PluginKind::task, "object_cover")->descriptor->create_task();
  std::string why;
  auto observer = make_observer(remote, &why);
  for (int i = 0; i < 2; ++i) {
    const EpisodeRequest req = EpisodeRequest::evaluation(0, "object_cover", "original", i);
    EpisodeScene scene;
    ASSERT_TRUE(task->make_episode(req, &scene).ok);
    if (i == 0) scene.n_points = 0;  // refused by the robot side: "n_points: expected 1..1000000"
    auto expert = task->make_expert(scene);
    EpisodeOutcome o = run_episode(
        *task, *backend, *observer, scene,
        [&](const Observation& ob, Action* a) {
          *a = expert->act(ob);
          return Status::success();
        },
        req.seed, episode_options(remote, "object_cover", req));
    if (i == 0) {
      EXPECT_NE(o.failure.find("n_points"), std::string::npos) << o.failure;
    } else {
      EXPECT_EQ(o.failure, "");
      EXPECT_GT(o.reward, 0.9);
    }
  }
}

TEST_F(RemoteTest, ServerRefusesANonLoopbackEndpointWithoutKeys) {
  const std::string cmd = std::string(EQUIVBENCH_EXE) + " robot-server --endpoint tcp://0.0.0.0:5999 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int rc = ::pclose(p);
  EXPECT_EQ(WEXITSTATUS(rc), kExitError);
  EXPECT_NE(out.find("not a loopback address"), std::string::npos) << out;
}

// A network endpoint: the robot admits only clients whose public key it holds; the link is encrypted.
TEST_F(RemoteTest, ACurveRobotOnTheNetworkAdmitsOnlyAuthorizedKeys) {
  const fs::path dir = fs::temp_directory_path() / ("eb_curve_" + std::to_string(::getpid()));
  robot::CurveKeys robot_keys, harness_keys, intruder_keys;
  ASSERT_TRUE(robot::write_key_pair(dir.string(), "robot", &robot_keys).ok);
  ASSERT_TRUE(robot::write_key_pair((dir / "authorized").string(), "harness", &harness_keys).ok);
  ASSERT_TRUE(robot::write_key_pair((dir / "others").string(), "intruder", &intruder_keys).ok);
  EXPECT_EQ(fs::status(dir / "robot.key_secret").permissions() & fs::perms::group_read, fs::perms::none)
      << "a secret key readable by others";
  RobotProcess server({EQUIVBENCH_EXE, "robot-server", "--endpoint", "tcp://0.0.0.0:*", "--curve-secret",
                       (dir / "robot.key_secret").string(), "--authorized-keys", (dir / "authorized").string()});
  ASSERT_NE(server.endpoint().find("tcp://0.0.0.0:"), std::string::npos) << server.log();

  // the authorized harness runs an episode through the remote backend
  const PluginDescriptor& remote = *registry().find(PluginKind::backend, "remote")->descriptor;
  auto task = registry().find(PluginKind::task, "object_cover")->descriptor->create_task();
  const EpisodeRequest req = EpisodeRequest::evaluation(0, "object_cover", "original", 0);
  EpisodeScene scene;
  ASSERT_TRUE(task->make_episode(req, &scene).ok);
  auto episode = [&](const ParamMap& params) {
    auto backend = remote.create_backend(params);
    std::string why;
    auto observer = make_observer(remote, &why);
    auto expert = task->make_expert(scene);
    return run_episode(
        *task, *backend, *observer, scene,
        [&](const Observation& ob, Action* a) {
          *a = expert->act(ob);
          return Status::success();
        },
        req.seed, episode_options(remote, "object_cover", req));
  };
  EpisodeOutcome ok = episode({{"endpoint", server.endpoint()},
                               {"server_key", (dir / "robot.key").string()},
                               {"client_key", (dir / "authorized" / "harness.key_secret").string()}});
  EXPECT_EQ(ok.failure, "");
  EXPECT_GT(ok.reward, 0.9);

  // without keys the client refuses to connect at all
  EpisodeOutcome bare = episode({{"endpoint", server.endpoint()}});
  EXPECT_NE(bare.failure.find("is not a loopback address: set the backend parameters server_key"), std::string::npos)
      << bare.failure;

  // a client with an unauthorized key, or without CURVE, gets no reply, and the robot logs why
  robot::ClientSecurity intruder{robot_keys.public_key, intruder_keys};
  robot::RobotLink stranger(server.endpoint(), 500, intruder);
  pb::Request h = hello();
  pb::Reply rep;
  Status s = stranger.call(h, &rep);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("does it admit this client's key"), std::string::npos) << s.message;
  robot::RobotLink plain(server.endpoint(), 500);
  EXPECT_FALSE(plain.call(h, &rep).ok);
  EXPECT_NE(server.log().find(intruder_keys.public_key + " is not authorized"), std::string::npos) << server.log();

  // the Python template admits the same keys and no others (pyzmq reads our key files)
  RobotProcess arm({"/usr/bin/python3", std::string(PROJECT_SOURCE_DIR) + "/examples/robot_side/fake_arm.py",
                    "--endpoint", "tcp://0.0.0.0:*", "--proto-dir", PROTO_DIR, "--curve-secret",
                    (dir / "robot.key_secret").string(), "--authorized-keys", (dir / "authorized").string()});
  robot::RobotLink harness_link(arm.endpoint(), 5000, robot::ClientSecurity{robot_keys.public_key, harness_keys});
  EXPECT_TRUE(call(harness_link, hello()).ok()) << arm.log();
  robot::RobotLink arm_stranger(arm.endpoint(), 500, intruder);
  EXPECT_FALSE(arm_stranger.call(h, &rep).ok);

  // key files are checked with the file named
  robot::CurveKeys k;
  s = robot::read_key_file((dir / "robot.key").string(), true, &k);
  EXPECT_NE(s.message.find("robot.key: holds no secret key"), std::string::npos) << s.message;
  fs::remove_all(dir);
}

TEST_F(RemoteTest, AnEpisodeOnAStoppedServerFailsWithTheEndpointInTheReason) {
  std::string endpoint;
  {
    RobotProcess server(reference_server());
    endpoint = server.endpoint();
  }  // stopped
  const PluginDescriptor& remote = *registry().find(PluginKind::backend, "remote")->descriptor;
  auto backend = remote.create_backend({{"endpoint", endpoint}, {"timeout_ms", "300"}});
  auto task = registry().find(PluginKind::task, "object_cover")->descriptor->create_task();
  const EpisodeRequest req = EpisodeRequest::evaluation(0, "object_cover", "original", 0);
  EpisodeScene scene;
  ASSERT_TRUE(task->make_episode(req, &scene).ok);
  std::string why;
  auto observer = make_observer(remote, &why);
  auto expert = task->make_expert(scene);
  EpisodeOutcome o = run_episode(
      *task, *backend, *observer, scene,
      [&](const Observation& ob, Action* a) {
        *a = expert->act(ob);
        return Status::success();
      },
      req.seed, episode_options(remote, "object_cover", req));
  EXPECT_NE(o.failure.find("build_error"), std::string::npos) << o.failure;
  EXPECT_NE(o.failure.find(endpoint), std::string::npos) << o.failure;
  EXPECT_NE(o.failure.find("no reply within 300 ms"), std::string::npos) << o.failure;
  EXPECT_NE(o.failure.find(kBackendUnavailable), std::string::npos)
      << "a lost robot must fail the cell, not score 0: " << o.failure;
}

// ---------------------------------------------------------------------------------------------
// recorded demonstrations (equivbench record): the reference robot's teleoperator is the task's expert

std::vector<DemoRecord> read_demos(const fs::path& file) {
  DatasetReader reader;
  EXPECT_TRUE(reader.open(file.string()).ok) << file;
  std::vector<DemoRecord> out(reader.num_demos());
  for (int i = 0; i < reader.num_demos(); ++i) EXPECT_TRUE(reader.read_demo(i, &out[i]).ok);
  return out;
}

RecordRequest record_request(const std::string& task, const std::string& endpoint, const fs::path& out) {
  RecordRequest r;
  r.task = registry().find(PluginKind::task, task)->descriptor;
  r.backend = registry().find(PluginKind::backend, "remote")->descriptor;
  r.backend_params = {{"endpoint", endpoint}};
  r.path = out.string();
  return r;
}

TEST_F(RemoteTest, RecordedTeleoperatedDemonstrationsEqualGeneratedNoiselessOnes) {
  RobotProcess server(reference_server({"--teleop", "expert"}));
  const fs::path dir = fs::temp_directory_path() / ("eb_record_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const std::string task : {"cloth_fold", "box_close"}) {
    RecordRequest rec = record_request(task, server.endpoint(), dir / (task + "-recorded.h5"));
    rec.episodes = 2;
    nlohmann::json summary;
    ASSERT_TRUE(record_demonstrations(rec, &summary).ok) << task;
    EXPECT_EQ(summary["kept"], 2) << task;

    DataRequest gen;
    gen.task = rec.task;
    gen.backend = registry().find(PluginKind::backend, "bullet")->descriptor;
    gen.kind = "demos";
    gen.count = 2;
    gen.demo_noise = 0.0;  // the teleoperator executes the expert's commands exactly
    gen.path = (dir / (task + "-generated.h5")).string();
    ASSERT_TRUE(generate_dataset(gen, nullptr, &summary).ok) << task;

    const auto recorded = read_demos(rec.path), generated = read_demos(gen.path);
    ASSERT_EQ(recorded.size(), 2u);
    ASSERT_EQ(generated.size(), 2u);
    for (size_t i = 0; i < 2; ++i) {
      EXPECT_GT(recorded[i].steps, 10) << task;
      EXPECT_EQ(recorded[i].steps, generated[i].steps)
          << task << " demo " << i << ": the operator ended at another step";
      EXPECT_EQ(recorded[i].actions, generated[i].actions) << task << " demo " << i;
      EXPECT_EQ(recorded[i].obs_points, generated[i].obs_points) << task << " demo " << i;
      EXPECT_EQ(recorded[i].obs_ee_pos, generated[i].obs_ee_pos) << task << " demo " << i;
      EXPECT_EQ(recorded[i].obs_gripper, generated[i].obs_gripper) << task << " demo " << i;
      EXPECT_EQ(recorded[i].attrs.numbers.at("final_reward"), generated[i].attrs.numbers.at("final_reward")) << task;
    }
  }
  fs::remove_all(dir);
}

TEST_F(RemoteTest, RecordingOnARobotWithoutTeleoperationIsRefusedAndWritesNoFile) {
  RobotProcess server(reference_server());
  const fs::path out = fs::temp_directory_path() / ("eb_record_none_" + std::to_string(::getpid()) + ".h5");
  RecordRequest rec = record_request("object_cover", server.endpoint(), out);
  rec.episodes = 2;
  nlohmann::json summary;
  Status s = record_demonstrations(rec, &summary);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("can_teleop false"), std::string::npos) << s.message;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
}

// A real robot: the operator sets each scene up and scores it; aborting the second set-up stops the
// recording and keeps the first demonstration, with its score and scorer.
TEST_F(RemoteTest, AnOperatorAbortKeepsTheDemonstrationsRecordedBefore) {
  RobotProcess server(reference_server({"--teleop", "expert", "--like-hardware"}));
  const fs::path dir = fs::temp_directory_path() / ("eb_record_op_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "console") << "\n1\nabort\n";  // ready, score 1, then abort the next set-up
  RecordRequest rec = record_request("object_cover", server.endpoint(), dir / "demos.h5");
  rec.backend_params["operator"] = "alice";
  rec.backend_params["operator_console"] = (dir / "console").string();
  rec.episodes = 3;
  nlohmann::json summary;
  Status s = record_demonstrations(rec, &summary);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("aborted"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("1 demonstrations recorded before it are in"), std::string::npos) << s.message;
  const auto kept = read_demos(rec.path);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].attrs.numbers.at("final_reward"), 1.0);
  EXPECT_EQ(kept[0].attrs.texts.at("scored_by"), "operator:alice");
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// studies on a robot

// A small study of the example kNN-BC plugin and the experts on two tasks, on `backend`.
fs::path write_study(const fs::path& dir, const std::string& name, const std::string& backend_lines) {
  const fs::path file = dir / (name + ".yaml");
  std::ofstream(file) << "study: " << name << "\nprofile: smoke\n"
                      << backend_lines << "methods_file: " << FIXTURE_DIR
                      << "/methods.yaml\n"
                         "seeds: [0]\nepisodes: 2\ndata: {demos: 2, pretrain: 2, pretrain_backend: bullet,"
                         " tasks: {box_close: {pretrain: 4}}}\n"
                         "tasks: [object_cover, box_close]\nmethods: [knn]\nsetups: [original, rot]\n";
  return file;
}

int run_equivbench(const std::vector<std::string>& args, const fs::path& log) {
  std::string cmd = EQUIVBENCH_EXE;
  for (const auto& a : args) cmd += " '" + a + "'";
  const int rc = std::system((cmd + " > '" + log.string() + "' 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// (task, method, setup, episode) -> reward of a study's evaluation cells
std::map<std::string, double> eval_rewards(const fs::path& store_file) {
  ResultsStore store(store_file.string());
  std::map<std::string, double> out;
  for (const CellRow& c : store.cells()) {
    if (c.stage != "eval") continue;
    for (const EpisodeRow& e : store.episodes(c.key))
      out[c.task + "/" + c.method + "/" + c.setup + "/" + std::to_string(e.episode)] = e.reward.value_or(-1);
  }
  return out;
}

class RemoteStudy : public RemoteTest {
 protected:
  void SetUp() override {
    RemoteTest::SetUp();
    if (IsSkipped()) return;
    root_ = fs::temp_directory_path() / ("eb_remote_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path root_;
};

TEST_F(RemoteStudy, AStudyOnTheReferenceRobotEqualsTheSameStudyOnBullet) {
  const fs::path sim = write_study(root_, "on_bullet", "backend: bullet\n");
  const fs::path bot = write_study(root_, "on_robot", "backend: remote\nbackend_config: {serve: bullet}\n");
  ASSERT_EQ(run_equivbench({"run", sim.string(), "--results", (root_ / "r").string(), "--plain"}, root_ / "sim.log"),
            kExitOk)
      << slurp(root_ / "sim.log");
  ASSERT_EQ(run_equivbench({"run", bot.string(), "--results", (root_ / "r").string(), "--plain"}, root_ / "bot.log"),
            kExitOk)
      << slurp(root_ / "bot.log");
  const auto a = eval_rewards(root_ / "r" / "on_bullet" / "results.sqlite");
  const auto b = eval_rewards(root_ / "r" / "on_robot" / "results.sqlite");
  EXPECT_EQ(a.size(), 2u * 2 * 2 * 2);  // tasks x (knn, oracle) x setups x episodes
  EXPECT_EQ(a, b) << "per-episode rewards through the robot protocol differ from the engine's";
}

TEST_F(RemoteStudy, ARobotCrashFailsOnlyItsCellsAndARerunCompletesWithoutDuplicates) {
  // a fixed port, so that the restarted robot has the same endpoint (and the cells the same keys)
  int port = 0;
  {
    zmq::context_t ctx(1);
    zmq::socket_t probe(ctx, zmq::socket_type::rep);
    probe.bind("tcp://127.0.0.1:*");
    const std::string ep = probe.get(zmq::sockopt::last_endpoint);
    port = std::stoi(ep.substr(ep.rfind(':') + 1));
  }
  const std::string endpoint = "tcp://127.0.0.1:" + std::to_string(port);
  const fs::path study = write_study(
      root_, "crash", "backend: remote\nbackend_config: {endpoint: '" + endpoint + "', timeout_ms: 2000}\n");
  const fs::path store = root_ / "r" / "crash" / "results.sqlite";
  {
    RobotProcess robot({EQUIVBENCH_EXE, "robot-server", "--endpoint", endpoint});
    // the robot dies once both training cells are in the cache (after the data cells, before any
    // evaluation: -j 1 runs the stages in order)
    std::thread killer([&] {
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(5);
      auto trained = [&] {
        std::error_code ec;
        int n = 0;
        for (auto it = fs::directory_iterator(root_ / "r" / "cache" / "train", ec);
             !ec && it != fs::directory_iterator(); ++it)
          ++n;
        return n;
      };
      while (std::chrono::steady_clock::now() < give_up && trained() < 2)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      robot.stop(SIGKILL);
    });
    const int rc = run_equivbench({"run", study.string(), "--results", (root_ / "r").string(), "--plain", "-j", "1"},
                                  root_ / "first.log");
    killer.join();
    EXPECT_EQ(rc, kExitCellsFailed) << slurp(root_ / "first.log");
  }
  int done = 0, failed = 0;
  {
    ResultsStore s(store.string());
    for (const CellRow& c : s.cells()) {
      if (c.status == "done") ++done;
      if (c.status != "failed") continue;
      ++failed;
      EXPECT_NE(c.reason.find(endpoint), std::string::npos) << c.key << ": " << c.reason;
    }
  }
  EXPECT_GT(done, 0) << "nothing was kept from before the crash";
  EXPECT_GT(failed, 0) << "the crash failed no cell";
  RobotProcess robot({EQUIVBENCH_EXE, "robot-server", "--endpoint", endpoint});
  ASSERT_EQ(run_equivbench({"run", study.string(), "--results", (root_ / "r").string(), "--plain", "--retry-failed"},
                           root_ / "second.log"),
            kExitOk)
      << slurp(root_ / "second.log");
  ResultsStore s(store.string());
  int evals = 0;
  for (const CellRow& c : s.cells()) {
    EXPECT_EQ(c.status, "done") << c.key << " " << c.reason;
    evals += c.stage == "eval";
  }
  EXPECT_EQ(evals, 2 * 2 * 2);
  EXPECT_EQ(s.count_episode_rows(), 2 * 2 * 2 * 2) << "duplicate or missing episode rows";
}

// A robot that cannot reset: an operator sets each episode up and scores it (a scripted console
// here). An aborted episode fails its cell; the rerun keeps the finished episodes and resumes at the
// aborted one.
TEST_F(RemoteStudy, OperatorRunEpisodesResumeAtTheAbortedEpisode) {
  RobotProcess robot(reference_server({"--like-hardware"}));
  const fs::path console = root_ / "operator.txt";
  const fs::path study = root_ / "operator.yaml";
  std::ofstream(study)
      << "study: operator\nprofile: smoke\nbackend: remote\n"
      << "backend_config: {endpoint: '" << robot.endpoint() << "', operator: alice, operator_console: '"
      << console.string() << "'}\nmethods_file: " << FIXTURE_DIR << "/methods.yaml\n"
      << "seeds: [0]\nepisodes: 2\noracle: false\ndata: {demos: 2, pretrain: 2, pretrain_backend: bullet}\n"
         "tasks: [object_cover]\nmethods: [knn]\nsetups: [original]\n";
  auto run = [&](const std::string& answers, std::vector<std::string> extra, const std::string& log) {
    std::ofstream(console) << answers;
    std::vector<std::string> args = {"run", study.string(), "--results", (root_ / "r").string(), "--plain"};
    args.insert(args.end(), extra.begin(), extra.end());
    return run_equivbench(args, root_ / log);
  };
  // each cell's process reads the console from its start: the two demonstrations, set up and scored
  ASSERT_EQ(run("\n1\n\n1\n", {"--stage", "data"}, "data.log"), kExitOk) << slurp(root_ / "data.log");
  ASSERT_EQ(run("", {"--stage", "train"}, "train.log"), kExitOk) << slurp(root_ / "train.log");
  EXPECT_EQ(run("\n0.6\nabort\n", {"--stage", "eval"}, "eval1.log"), kExitCellsFailed) << slurp(root_ / "eval1.log");
  const fs::path store_file = root_ / "r" / "operator" / "results.sqlite";
  {
    ResultsStore store(store_file.string());
    bool seen = false;
    for (const CellRow& c : store.cells())
      if (c.stage == "eval") {
        seen = true;
        EXPECT_EQ(c.status, "failed");
        EXPECT_NE(c.reason.find("episode 1 aborted"), std::string::npos) << c.reason;
        EXPECT_NE(c.reason.find("aborted the episode before it started"), std::string::npos) << c.reason;
      }
    EXPECT_TRUE(seen);
  }
  // the rerun asks only for episode 1
  ASSERT_EQ(run("\n0.3\n", {"--stage", "eval", "--retry-failed"}, "eval2.log"), kExitOk) << slurp(root_ / "eval2.log");
  ResultsStore store(store_file.string());
  std::map<int, double> rewards;
  for (const CellRow& c : store.cells()) {
    if (c.stage != "eval") continue;
    EXPECT_EQ(c.status, "done") << c.reason;
    for (const EpisodeRow& e : store.episodes(c.key)) {
      rewards[e.episode] = e.reward.value_or(-1);
      EXPECT_EQ(e.info.value("scored_by", ""), "operator:alice") << e.info.dump();
    }
  }
  EXPECT_EQ(rewards, (std::map<int, double>{{0, 0.6}, {1, 0.3}}));
}

}  // namespace
