// Both ends of the robot protocol (proto/equivbench_robot.proto, docs/hardware.md): the conversions
// between SDK types and messages, the checks every received message passes, and the client link.
// The remote backend plugin, the reference robot server and the tests all use this one copy.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <zmq.hpp>

#include "equivbench/interfaces.h"
#include "equivbench_robot.pb.h"

namespace equivbench::robot {

namespace pb = ::equivbench::robot::v1;

inline constexpr uint32_t kProtocolVersion = pb::VERSION_CURRENT;

// ---- SDK types <-> messages. decode_* check sizes and finiteness and say what is wrong.
void encode_start(const EpisodeScene& episode, const EpisodeStart& start, pb::StartEpisode* msg);
Status decode_start(const pb::StartEpisode& msg, EpisodeScene* episode, EpisodeStart* start);
void encode_state(const WorldState& state, pb::State* msg);
Status decode_state(const pb::State& msg, WorldState* state);
// Checks a command for `effectors` end effectors against the robot's limits (never executed if not ok).
Status check_command(const pb::Command& cmd, uint32_t effectors, double max_speed);

// ---- frames: a Request or Reply serialised into one ZeroMQ message.
bool parse_frame(const zmq::message_t& frame, google::protobuf::Message* msg);
zmq::message_t to_frame(const google::protobuf::Message& msg);

// The client end: a REQ socket that never blocks longer than its timeout. After a timeout the socket
// is rebuilt (ZeroMQ's REQ cannot send again before it has received), so one lost reply costs one
// error, not the link.
class RobotLink {
 public:
  RobotLink(std::string endpoint, int timeout_ms);
  // Sends `request` (its protocol field is set here) and waits for the reply. An error names the
  // endpoint; a refusal by the robot is returned as the robot's own message.
  Status call(pb::Request& request, pb::Reply* reply);
  const std::string& endpoint() const { return endpoint_; }

 private:
  void connect();
  std::string endpoint_;
  int timeout_ms_;
  zmq::context_t context_{1};
  std::unique_ptr<zmq::socket_t> socket_;
};

// Seconds on the monotonic clock (the robot side stamps replies with it).
inline double monotonic_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace equivbench::robot
