// Both ends of the robot protocol (proto/equivbench_robot.proto, docs/hardware.md): the conversions
// between SDK types and messages, the checks every received message passes, and the client link.
// The remote backend plugin, the reference robot server and the tests all use this one copy.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>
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

// ---- security: ZeroMQ CURVE (Curve25519 keys; docs/hardware.md section 2). Key files are ZeroMQ
// certificates as pyzmq's zmq.auth and CZMQ write them: NAME.key holds the public key, NAME.key_secret
// both keys (mode 0600), each as `public-key = "<Z85>"` / `secret-key = "<Z85>"`.
struct CurveKeys {
  std::string public_key, secret_key;  // 40-character Z85 text; secret empty for a .key file
};
// true for 127.*, localhost, ipc:// and inproc://: addresses only this machine reaches
bool is_loopback(const std::string& endpoint);
// Writes DIR/NAME.key and DIR/NAME.key_secret.
Status write_key_pair(const std::string& dir, const std::string& name, CurveKeys* keys);
// Reads a key file; `need_secret`: it must hold the secret key too. Errors name the file.
Status read_key_file(const std::string& path, bool need_secret, CurveKeys* keys);
// The public keys of every *.key file in `dir` (the clients a robot admits).
Status read_authorized_keys(const std::string& dir, std::vector<std::string>* public_keys);

// What a client needs to reach a CURVE robot: the robot's public key and its own key pair.
struct ClientSecurity {
  std::string server_public_key;
  CurveKeys client;
  bool enabled() const { return !server_public_key.empty(); }
};

// The robot side's gate for CURVE clients (ZeroMQ's authentication protocol ZAP, RFC 27): bound in the
// robot's context before its socket, it admits a client whose public key is among `authorized` and
// logs every refusal. Poll socket() beside the robot's socket and call handle() when it is readable.
class CurveGate {
 public:
  CurveGate(zmq::context_t& context, std::vector<std::string> authorized);
  zmq::socket_t& socket() { return socket_; }
  void handle();

 private:
  zmq::socket_t socket_;
  std::vector<std::string> authorized_;
};

// The client end: a REQ socket that never blocks longer than its timeout. After a timeout the socket
// is rebuilt (ZeroMQ's REQ cannot send again before it has received), so one lost reply costs one
// error, not the link.
class RobotLink {
 public:
  RobotLink(std::string endpoint, int timeout_ms, ClientSecurity security = {});
  // Sends `request` (its protocol field is set here) and waits for the reply. An error names the
  // endpoint; a refusal by the robot is returned as the robot's own message.
  Status call(pb::Request& request, pb::Reply* reply);
  const std::string& endpoint() const { return endpoint_; }

 private:
  void connect();
  std::string endpoint_;
  int timeout_ms_;
  ClientSecurity security_;
  zmq::context_t context_{1};
  std::unique_ptr<zmq::socket_t> socket_;
};

// Seconds on the monotonic clock (the robot side stamps replies with it).
inline double monotonic_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace equivbench::robot
