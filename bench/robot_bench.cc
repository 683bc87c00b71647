// The robot protocol's cost per control step (docs/hardware.md): observe (a 1024-point cloud) then
// command, over ZeroMQ on loopback. Protocol overhead alone (a robot side that answers from memory)
// and the reference robot server (camera and physics included). Median and p99 are counters.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>

#include "equivbench/plugin.h"
#include "plugin_loader.h"
#include "robot_protocol.h"
#include "robot_server.h"

using namespace equivbench;
namespace pb = equivbench::robot::pb;

namespace {

// A robot side that answers every request from prepared replies: the cost left is the protocol's.
class MemoryRobot {
 public:
  explicit MemoryRobot(int points) {
    observation_.set_ok(true);
    for (int i = 0; i < 3 * points; ++i) observation_.mutable_observation()->add_points(0.001f * i);
    for (int i = 0; i < 6; ++i) observation_.mutable_observation()->add_ee_pos(0.1f);
    command_.set_ok(true);
    socket_.bind("tcp://127.0.0.1:*");
    endpoint_ = socket_.get(zmq::sockopt::last_endpoint);
    thread_ = std::thread([this] {
      zmq::pollitem_t items[] = {{socket_.handle(), 0, ZMQ_POLLIN, 0}};
      while (!stop_) {
        zmq::poll(items, 1, std::chrono::milliseconds(20));
        if (!(items[0].revents & ZMQ_POLLIN)) continue;
        zmq::message_t frame;
        if (!socket_.recv(frame, zmq::recv_flags::dontwait)) continue;
        pb::Request req;
        robot::parse_frame(frame, &req);  // parsed, as a real robot side must
        socket_.send(robot::to_frame(req.has_observe() ? observation_ : command_), zmq::send_flags::none);
      }
    });
  }
  ~MemoryRobot() {
    stop_ = true;
    thread_.join();
  }
  const std::string& endpoint() const { return endpoint_; }

 private:
  pb::Reply observation_, command_;
  zmq::context_t context_{1};
  zmq::socket_t socket_{context_, zmq::socket_type::rep};
  std::string endpoint_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

pb::Request command_request(uint64_t seq) {
  pb::Request r;
  pb::Command* c = r.mutable_command();
  c->set_seq(seq);
  for (int i = 0; i < 6; ++i) c->add_velocity(0.0);
  c->add_closed(false);
  c->add_closed(false);
  c->set_duration_s(0.2);
  return r;
}

// One control step per iteration (observe, then command), each timed; median and p99 as counters.
void time_control_steps(benchmark::State& state, robot::RobotLink& link) {
  pb::Request observe;
  observe.mutable_observe();
  pb::Reply rep;
  std::vector<double> us;
  uint64_t seq = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    pb::Request o = observe;
    if (!link.call(o, &rep)) state.SkipWithError("observe failed");
    pb::Request c = command_request(++seq);
    if (!link.call(c, &rep)) state.SkipWithError("command failed");
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  if (us.empty()) return;
  std::sort(us.begin(), us.end());
  state.counters["median_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
}

void BM_ProtocolControlStep(benchmark::State& state) {
  MemoryRobot robot(static_cast<int>(state.range(0)));
  robot::RobotLink link(robot.endpoint(), 5000);
  time_control_steps(state, link);
}
BENCHMARK(BM_ProtocolControlStep)->Arg(1024)->Unit(benchmark::kMicrosecond)->MinTime(2.0);

// The reference server in this process (lock-step Bullet): one Object Covering control step.
void BM_ReferenceRobotControlStep(benchmark::State& state) {
  std::atomic<bool> stop{false};
  PluginRegistry reg;
  reg.scan_default();
  RobotServerOptions o;
  o.endpoint = "ipc:///tmp/equivbench-robot-bench-" + std::to_string(::getpid());
  std::thread server([&] { run_robot_server(o, reg, stop); });
  robot::RobotLink link(o.endpoint, 10000);
  pb::Reply rep;
  pb::Request hello;
  hello.mutable_hello()->set_effectors(2);
  for (int tries = 0; tries < 100 && !link.call(hello, &rep); ++tries)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  // an Object Covering-sized scene, built from the plugin path's task
  const LoadedPlugin* t = reg.find(PluginKind::task, "object_cover");
  if (!t) {
    state.SkipWithError("object_cover task plugin not found");
    stop = true;
    server.join();
    return;
  }
  EpisodeScene scene;
  t->descriptor->create_task()->make_episode(EpisodeRequest::evaluation(0, "object_cover", "original", 0), &scene);
  pb::Request start;
  robot::encode_start(scene, EpisodeStart{}, start.mutable_start_episode());
  if (!link.call(start, &rep)) state.SkipWithError(rep.error().c_str());
  time_control_steps(state, link);
  stop = true;
  server.join();
}
BENCHMARK(BM_ReferenceRobotControlStep)->Unit(benchmark::kMillisecond)->Iterations(100);

}  // namespace

BENCHMARK_MAIN();
