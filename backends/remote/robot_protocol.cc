#include "robot_protocol.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace equivbench::robot {
namespace {

template <typename Field, size_t N>
void put(Field* field, const std::array<double, N>& v) {
  field->Clear();
  for (double x : v) field->Add(x);
}

template <typename Field, size_t N>
bool get(const Field& field, std::array<double, N>* v) {
  if (static_cast<size_t>(field.size()) != N) return false;
  for (size_t i = 0; i < N; ++i) {
    (*v)[i] = field.Get(static_cast<int>(i));
    if (!std::isfinite((*v)[i])) return false;
  }
  return true;
}

template <typename Field>
bool all_finite(const Field& field) {
  for (const auto& x : field)
    if (!std::isfinite(x)) return false;
  return true;
}

void encode_pose(const Pose& p, pb::Pose* m) {
  put(m->mutable_position(), p.position);
  put(m->mutable_rotation(), p.rotation);
}

bool decode_pose(const pb::Pose& m, Pose* p) {
  return get(m.position(), &p->position) && get(m.rotation(), &p->rotation);
}

}  // namespace

void encode_start(const EpisodeScene& episode, const EpisodeStart& start, pb::StartEpisode* msg) {
  msg->set_task(start.task);
  msg->set_setup(start.setup);
  msg->set_kind(start.kind);
  msg->set_index(start.index);
  msg->set_seed(start.seed);
  msg->set_instructions(start.instructions);
  msg->set_teleop(start.teleop);
  const SceneDesc& s = episode.scene;
  pb::Scene* scene = msg->mutable_scene();
  scene->set_floor(s.floor);
  put(scene->mutable_gravity(), s.gravity);
  scene->set_dt(s.dt);
  for (const BoxBody& b : s.boxes) {
    pb::BoxBody* m = scene->add_boxes();
    m->set_name(b.name);
    m->set_label(b.label);
    put(m->mutable_half_extents(), b.half_extents);
    encode_pose(b.pose, m->mutable_pose());
    m->set_mass(b.mass);
    put(m->mutable_inertia(), b.inertia);
    m->set_friction(b.friction);
    m->set_restitution(b.restitution);
    for (int o : b.no_collision_with) m->add_no_collision_with(o);
  }
  for (const Hinge& h : s.hinges) {
    pb::Hinge* m = scene->add_hinges();
    m->set_body(h.body);
    m->set_parent(h.parent);
    put(m->mutable_pivot(), h.pivot);
    put(m->mutable_axis(), h.axis);
    m->set_lower(h.lower);
    m->set_upper(h.upper);
    m->set_initial_angle(h.initial_angle);
  }
  for (const ClothPatch& c : s.cloths) {
    pb::ClothPatch* m = scene->add_cloths();
    m->set_nx(c.nx);
    m->set_ny(c.ny);
    for (double x : c.rest_positions) m->add_rest_positions(x);
    for (int32_t i : c.triangles) m->add_triangles(i);
    m->set_mass(c.mass);
    m->set_label(c.label);
    for (const auto& [k, v] : c.material) (*m->mutable_material())[k] = v;
  }
  for (const GripperBody& g : s.grippers) {
    pb::GripperBody* m = scene->add_grippers();
    put(m->mutable_position(), g.position);
    m->set_radius(g.radius);
    m->set_min_height(g.min_height);
    m->set_pushes_rigid(g.pushes_rigid);
  }
  pb::Camera* cam = msg->mutable_camera();
  put(cam->mutable_eye(), episode.camera.eye);
  put(cam->mutable_target(), episode.camera.target);
  put(cam->mutable_up(), episode.camera.up);
  cam->set_fov_deg(episode.camera.fov_deg);
  cam->set_width(episode.camera.width);
  cam->set_height(episode.camera.height);
  for (int32_t l : episode.segments) msg->add_segments(l);
  msg->set_n_points(episode.n_points);
  msg->set_sampler(episode.sampler);
  msg->set_voxel(episode.voxel);
  msg->set_horizon(episode.horizon);
  msg->set_control_dt(episode.control_dt);
  put(msg->mutable_pivot(), episode.pivot);
  for (const auto& [k, v] : episode.info) (*msg->mutable_info())[k] = v;
}

Status decode_start(const pb::StartEpisode& msg, EpisodeScene* episode, EpisodeStart* start) {
  *episode = EpisodeScene();
  *start = EpisodeStart();
  start->task = msg.task();
  start->setup = msg.setup();
  start->kind = msg.kind();
  start->index = msg.index();
  start->seed = msg.seed();
  start->instructions = msg.instructions();
  start->teleop = msg.teleop();
  const pb::Scene& m = msg.scene();
  SceneDesc& s = episode->scene;
  s.floor = m.floor();
  if (!get(m.gravity(), &s.gravity)) return Status::error("scene.gravity: expected 3 finite numbers");
  s.dt = m.dt();
  if (!(s.dt > 0 && s.dt < 1))
    return Status::error("scene.dt: expected a physics step in (0, 1) s, got " + std::to_string(s.dt));
  const int nboxes = m.boxes_size();
  for (int i = 0; i < nboxes; ++i) {
    const pb::BoxBody& b = m.boxes(i);
    BoxBody box;
    const std::string where = "scene.boxes[" + std::to_string(i) + "]";
    box.name = b.name();
    box.label = b.label();
    if (!get(b.half_extents(), &box.half_extents) || !decode_pose(b.pose(), &box.pose) ||
        !get(b.inertia(), &box.inertia))
      return Status::error(where + ": half_extents, pose and inertia need 3, 3+4 and 3 finite numbers");
    box.mass = b.mass();
    box.friction = b.friction();
    box.restitution = b.restitution();
    for (int o : b.no_collision_with()) {
      if (o < 0 || o >= nboxes) return Status::error(where + ".no_collision_with: no box " + std::to_string(o));
      box.no_collision_with.push_back(o);
    }
    s.boxes.push_back(std::move(box));
  }
  for (int i = 0; i < m.hinges_size(); ++i) {
    const pb::Hinge& h = m.hinges(i);
    Hinge hinge;
    const std::string where = "scene.hinges[" + std::to_string(i) + "]";
    hinge.body = h.body();
    hinge.parent = h.parent();
    if (hinge.body < 0 || hinge.body >= nboxes || hinge.parent < -1 || hinge.parent >= nboxes)
      return Status::error(where + ": body and parent must name boxes (parent -1 for the world)");
    if (!get(h.pivot(), &hinge.pivot) || !get(h.axis(), &hinge.axis))
      return Status::error(where + ": pivot and axis need 3 finite numbers each");
    hinge.lower = h.lower();
    hinge.upper = h.upper();
    hinge.initial_angle = h.initial_angle();
    s.hinges.push_back(hinge);
  }
  for (int i = 0; i < m.cloths_size(); ++i) {
    const pb::ClothPatch& c = m.cloths(i);
    ClothPatch cloth;
    const std::string where = "scene.cloths[" + std::to_string(i) + "]";
    cloth.nx = c.nx();
    cloth.ny = c.ny();
    const int64_t nodes = static_cast<int64_t>(cloth.nx) * cloth.ny;
    if (cloth.nx < 2 || cloth.ny < 2 || nodes > 1'000'000 || c.rest_positions_size() != 3 * nodes ||
        !all_finite(c.rest_positions()))
      return Status::error(where + ": expected nx, ny >= 2 and nx*ny*3 finite rest positions");
    cloth.rest_positions.assign(c.rest_positions().begin(), c.rest_positions().end());
    if (c.triangles_size() % 3 != 0) return Status::error(where + ".triangles: not a multiple of 3");
    for (int32_t t : c.triangles()) {
      if (t < 0 || t >= nodes) return Status::error(where + ".triangles: node " + std::to_string(t) + " out of range");
      cloth.triangles.push_back(t);
    }
    cloth.mass = c.mass();
    cloth.label = c.label();
    for (const auto& [k, v] : c.material()) cloth.material[k] = v;
    s.cloths.push_back(std::move(cloth));
  }
  for (int i = 0; i < m.grippers_size(); ++i) {
    const pb::GripperBody& g = m.grippers(i);
    GripperBody gripper;
    if (!get(g.position(), &gripper.position))
      return Status::error("scene.grippers[" + std::to_string(i) + "].position: expected 3 finite numbers");
    gripper.radius = g.radius();
    gripper.min_height = g.min_height();
    gripper.pushes_rigid = g.pushes_rigid();
    s.grippers.push_back(gripper);
  }
  Camera& cam = episode->camera;
  if (!get(msg.camera().eye(), &cam.eye) || !get(msg.camera().target(), &cam.target) ||
      !get(msg.camera().up(), &cam.up))
    return Status::error("camera: eye, target and up need 3 finite numbers each");
  cam.fov_deg = msg.camera().fov_deg();
  cam.width = msg.camera().width();
  cam.height = msg.camera().height();
  if (cam.width <= 0 || cam.height <= 0 || cam.width > 8192 || cam.height > 8192 ||
      !(cam.fov_deg > 0 && cam.fov_deg < 180))
    return Status::error("camera: width and height in 1..8192 and fov_deg in (0, 180) expected");
  episode->segments.assign(msg.segments().begin(), msg.segments().end());
  episode->n_points = msg.n_points();
  if (episode->n_points <= 0 || episode->n_points > 1'000'000) return Status::error("n_points: expected 1..1000000");
  episode->sampler = msg.sampler();
  if (episode->sampler != "fps" && episode->sampler != "random")
    return Status::error("sampler: expected fps or random, got '" + episode->sampler + "'");
  episode->voxel = msg.voxel();
  episode->horizon = msg.horizon();
  episode->control_dt = msg.control_dt();
  if (episode->horizon <= 0 || !(episode->control_dt > 0 && episode->control_dt <= 10))
    return Status::error("horizon > 0 and control_dt in (0, 10] s expected");
  if (!get(msg.pivot(), &episode->pivot)) return Status::error("pivot: expected 3 finite numbers");
  for (const auto& [k, v] : msg.info()) episode->info[k] = v;
  return Status::success();
}

void encode_state(const WorldState& state, pb::State* msg) {
  msg->Clear();
  msg->set_cloths(static_cast<uint32_t>(state.cloth_nodes.size()));
  if (!state.cloth_nodes.empty())
    for (double x : state.cloth_nodes[0]) msg->add_cloth_nodes(x);
  for (const Pose& p : state.box_poses) encode_pose(p, msg->add_box_poses());
  for (double q : state.joint_angles) msg->add_joint_angles(q);
  for (double x : state.gripper_positions) msg->add_gripper_positions(x);
  for (int32_t h : state.held_node) msg->add_held_node(h);
  msg->set_failed(state.failed);
  msg->set_failure(state.failure);
}

Status decode_state(const pb::State& msg, WorldState* state) {
  *state = WorldState();
  if (msg.cloths() > 1) return Status::error("state: at most one cloth is carried");
  if (msg.cloths() == 1) state->cloth_nodes.emplace_back(msg.cloth_nodes().begin(), msg.cloth_nodes().end());
  for (const pb::Pose& p : msg.box_poses()) {
    Pose pose;
    if (!decode_pose(p, &pose)) return Status::error("state.box_poses: expected 3+4 numbers each");
    state->box_poses.push_back(pose);
  }
  state->joint_angles.assign(msg.joint_angles().begin(), msg.joint_angles().end());
  state->gripper_positions.assign(msg.gripper_positions().begin(), msg.gripper_positions().end());
  if (state->gripper_positions.size() % 3 != 0) return Status::error("state.gripper_positions: not a multiple of 3");
  state->held_node.assign(msg.held_node().begin(), msg.held_node().end());
  state->failed = msg.failed();
  state->failure = msg.failure();
  return Status::success();
}

Status check_command(const pb::Command& cmd, uint32_t effectors, double max_speed) {
  if (static_cast<uint32_t>(cmd.velocity_size()) != 3 * effectors ||
      static_cast<uint32_t>(cmd.closed_size()) != effectors)
    return Status::error("command: expected " + std::to_string(3 * effectors) + " velocity components and " +
                         std::to_string(effectors) + " gripper states, got " + std::to_string(cmd.velocity_size()) +
                         " and " + std::to_string(cmd.closed_size()));
  for (int i = 0; i < cmd.velocity_size(); ++i) {
    const double v = cmd.velocity(i);
    if (!std::isfinite(v)) return Status::error("command: velocity component " + std::to_string(i) + " is not finite");
    if (std::abs(v) > max_speed)
      return Status::error("command: velocity component " + std::to_string(i) + " = " + std::to_string(v) +
                           " m/s exceeds the robot's limit of " + std::to_string(max_speed) + " m/s");
  }
  if (!(cmd.duration_s() > 0 && cmd.duration_s() <= 10))
    return Status::error("command: duration_s must be in (0, 10] s");
  return Status::success();
}

bool parse_frame(const zmq::message_t& frame, google::protobuf::Message* msg) {
  return msg->ParseFromArray(frame.data(), static_cast<int>(frame.size()));
}

zmq::message_t to_frame(const google::protobuf::Message& msg) {
  zmq::message_t frame(msg.ByteSizeLong());
  msg.SerializeToArray(frame.data(), static_cast<int>(frame.size()));
  return frame;
}

bool is_loopback(const std::string& endpoint) {
  return endpoint.rfind("tcp://127.", 0) == 0 || endpoint.rfind("tcp://localhost:", 0) == 0 ||
         endpoint.rfind("ipc://", 0) == 0 || endpoint.rfind("inproc://", 0) == 0;
}

namespace {

std::string certificate(const CurveKeys& k, bool with_secret) {
  std::string text =
      "#   ZeroMQ CURVE certificate written by equivbench robot-keys\n"
      "#   " +
      std::string(with_secret ? "THIS FILE HOLDS A SECRET KEY: share NAME.key, never this file"
                              : "the public key: give it to the other end") +
      "\nmetadata\ncurve\n    public-key = \"" + k.public_key + "\"\n";
  if (with_secret) text += "    secret-key = \"" + k.secret_key + "\"\n";
  return text;
}

// the quoted value of `name = "..."` in a certificate, or ""
std::string certificate_value(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const auto at = line.find(name);
    if (at == std::string::npos || line.find_first_not_of(" \t") != at) continue;
    const auto open = line.find('"', at), close = line.rfind('"');
    if (open != std::string::npos && close > open) return line.substr(open + 1, close - open - 1);
  }
  return "";
}

bool is_z85_key(const std::string& k) {
  uint8_t raw[32];
  return k.size() == 40 && zmq_z85_decode(raw, k.c_str()) != nullptr;
}

}  // namespace

Status write_key_pair(const std::string& dir, const std::string& name, CurveKeys* keys) {
  if (!zmq_has("curve")) return Status::error("this libzmq is built without CURVE (libsodium)");
  char pub[41], sec[41];
  if (zmq_curve_keypair(pub, sec) != 0)
    return Status::error(std::string("zmq_curve_keypair: ") + zmq_strerror(zmq_errno()));
  keys->public_key = pub;
  keys->secret_key = sec;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  const std::string base = (std::filesystem::path(dir) / name).string();
  {
    std::ofstream out(base + ".key_secret", std::ios::trunc);
    std::filesystem::permissions(base + ".key_secret",
                                 std::filesystem::perms::owner_read | std::filesystem::perms::owner_write, ec);
    out << certificate(*keys, true);
    if (!out) return Status::error(base + ".key_secret: cannot write");
  }
  std::ofstream out(base + ".key", std::ios::trunc);
  out << certificate(*keys, false);
  if (!out) return Status::error(base + ".key: cannot write");
  return Status::success();
}

Status read_key_file(const std::string& path, bool need_secret, CurveKeys* keys) {
  std::ifstream in(path);
  if (!in) return Status::error(path + ": cannot read the key file");
  std::stringstream ss;
  ss << in.rdbuf();
  keys->public_key = certificate_value(ss.str(), "public-key");
  keys->secret_key = certificate_value(ss.str(), "secret-key");
  if (!is_z85_key(keys->public_key))
    return Status::error(
        path + ": no public-key = \"<40 Z85 characters>\" line (a ZeroMQ certificate, equivbench robot-keys)");
  if (need_secret && !is_z85_key(keys->secret_key))
    return Status::error(path + ": holds no secret key; give the NAME.key_secret file, not NAME.key");
  return Status::success();
}

Status read_authorized_keys(const std::string& dir, std::vector<std::string>* public_keys) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.path().extension() != ".key") continue;
    CurveKeys k;
    if (Status s = read_key_file(entry.path().string(), false, &k); !s) return s;
    public_keys->push_back(k.public_key);
  }
  if (ec) return Status::error(dir + ": cannot list the authorized keys: " + ec.message());
  if (public_keys->empty()) return Status::error(dir + ": holds no *.key file; no client could connect");
  return Status::success();
}

CurveGate::CurveGate(zmq::context_t& context, std::vector<std::string> authorized)
    : socket_(context, zmq::socket_type::rep), authorized_(std::move(authorized)) {
  socket_.set(zmq::sockopt::linger, 0);
  socket_.bind("inproc://zeromq.zap.01");  // the address libzmq asks
}

void CurveGate::handle() {
  std::vector<zmq::message_t> frames;
  for (bool more = true; more;) {
    zmq::message_t f;
    if (!socket_.recv(f, zmq::recv_flags::none)) return;
    more = f.more();
    frames.push_back(std::move(f));
  }
  // version, request id, domain, address, identity, mechanism, credentials (CURVE: the 32-byte client key)
  std::string key;
  if (frames.size() >= 7 && frames[5].to_string() == "CURVE" && frames[6].size() == 32) {
    char z85[41];
    zmq_z85_encode(z85, static_cast<const uint8_t*>(frames[6].data()), 32);
    key = z85;
  }
  const bool ok = !key.empty() && std::find(authorized_.begin(), authorized_.end(), key) != authorized_.end();
  const std::string address = frames.size() > 3 ? frames[3].to_string() : "?";
  if (!ok)
    std::cerr << "robot side: refused a client from " << address << ": its key "
              << (key.empty() ? "is missing" : key + " is not authorized") << std::endl;
  const std::string request_id = frames.size() > 1 ? frames[1].to_string() : "";
  const std::string reply[] = {"1.0", request_id, ok ? "200" : "400", ok ? "OK" : "not authorized", ok ? key : "", ""};
  for (size_t i = 0; i < 6; ++i)
    socket_.send(zmq::buffer(reply[i]), i < 5 ? zmq::send_flags::sndmore : zmq::send_flags::none);
}

RobotLink::RobotLink(std::string endpoint, int timeout_ms, ClientSecurity security)
    : endpoint_(std::move(endpoint)), timeout_ms_(timeout_ms), security_(std::move(security)) {
  connect();
}

void RobotLink::connect() {
  socket_ = std::make_unique<zmq::socket_t>(context_, zmq::socket_type::req);
  socket_->set(zmq::sockopt::linger, 0);
  if (security_.enabled()) {
    socket_->set(zmq::sockopt::curve_serverkey, security_.server_public_key);
    socket_->set(zmq::sockopt::curve_publickey, security_.client.public_key);
    socket_->set(zmq::sockopt::curve_secretkey, security_.client.secret_key);
  }
  socket_->set(zmq::sockopt::rcvtimeo, timeout_ms_);
  socket_->set(zmq::sockopt::sndtimeo, timeout_ms_);
  socket_->connect(endpoint_);
}

Status RobotLink::call(pb::Request& request, pb::Reply* reply) {
  request.set_protocol(kProtocolVersion);
  try {
    if (!socket_->send(to_frame(request), zmq::send_flags::none)) {
      connect();
      return Status::error(std::string(kBackendUnavailable) + "robot " + endpoint_ + ": could not send within " +
                           std::to_string(timeout_ms_) + " ms");
    }
    zmq::message_t frame;
    if (!socket_->recv(frame, zmq::recv_flags::none)) {
      connect();  // a REQ socket that missed its reply cannot send again
      return Status::error(std::string(kBackendUnavailable) + "robot " + endpoint_ + ": no reply within " +
                           std::to_string(timeout_ms_) + " ms (is the robot server running" +
                           (security_.enabled() ? ", and does it admit this client's key?)" : "?)"));
    }
    if (!parse_frame(frame, reply))
      return Status::error(std::string(kBackendUnavailable) + "robot " + endpoint_ +
                           ": the reply is not a protocol message");
  } catch (const zmq::error_t& e) {
    connect();
    return Status::error(std::string(kBackendUnavailable) + "robot " + endpoint_ + ": " + e.what());
  }
  if (!reply->ok())  // a latched emergency stop ends the cell, not just the episode
    return Status::error(std::string(reply->estopped() ? kBackendUnavailable : "") + "robot " + endpoint_ +
                         " refused: " + reply->error());
  return Status::success();
}

}  // namespace equivbench::robot
