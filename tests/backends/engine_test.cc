// Every simulation backend: hinge angles, grasp pinning, the cloth's resting gap, blow-up detection,
// labelled triangles.
#include <gtest/gtest.h>

#include <cmath>

#include "equivbench/geometry.h"
#include "main_registry.h"
#include "plugin_loader.h"

using namespace equivbench;

namespace {

const PluginRegistry& registry() { return equivbench::testing::main_registry(); }

// Every simulation backend must pass the same tests.
class Engine : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (!registry().find(PluginKind::backend, GetParam())) GTEST_SKIP() << GetParam() << " backend not built";
  }
  std::unique_ptr<Backend> backend() const {
    return registry().find(PluginKind::backend, GetParam())->descriptor->create_backend({});
  }
  // A flat cloth on the floor, one gripper 2 cm above its corner node 440, holding it.
  static ::testing::AssertionResult hold_corner(Backend* b);
};

// A 21 x 21 cloth of side `side` lying at height z.
ClothPatch flat_cloth(double side, double z) {
  ClothPatch c;
  c.nx = c.ny = 21;
  for (int j = 0; j < 21; ++j)
    for (int i = 0; i < 21; ++i)
      c.rest_positions.insert(c.rest_positions.end(), {-side / 2 + i * side / 20, -side / 2 + j * side / 20, z});
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 20; ++i) {
      const int a = 21 * j + i;
      c.triangles.insert(c.triangles.end(), {a, a + 1, a + 22, a, a + 22, a + 21});
    }
  c.mass = 0.5;
  return c;
}

::testing::AssertionResult Engine::hold_corner(Backend* b) {
  SceneDesc s;
  s.cloths = {flat_cloth(0.275, 0.005)};
  GripperBody g;
  g.position = {0.1375, 0.1375, 0.02};
  g.pushes_rigid = false;
  s.grippers = {g};
  if (Status built = b->build(s); !built) return ::testing::AssertionFailure() << built.message;
  if (Status held = b->attach(0, 0, 440); !held) return ::testing::AssertionFailure() << held.message;
  return ::testing::AssertionSuccess();
}

// One 0.1 kg flap hinged on the y axis through (0, 0, 0.2), pointing -x at q = 0, limits [0, pi]; the
// whole scene turned by `yaw` about the vertical through the origin.
SceneDesc hinged_flap(double yaw = 0) {
  const geo::Quat turn = geo::quat_axis_angle({0, 0, 1}, yaw);
  SceneDesc s;
  BoxBody flap;
  flap.half_extents = {0.05, 0.06, 0.0025};
  flap.pose.position = geo::rotate(turn, {-0.05, 0, 0.2});
  flap.pose.rotation = turn;
  flap.mass = 0.1;
  s.boxes = {flap};
  Hinge h;
  h.body = 0;
  h.pivot = {0, 0, 0.2};
  h.axis = geo::rotate(turn, {0, 1, 0});
  s.hinges = {h};
  return s;
}

TEST_P(Engine, HingeAnglesRoundTripAndPlaceTheFlapOnItsCircle) {
  auto b = backend();
  SceneDesc s = hinged_flap();
  ASSERT_TRUE(b->build(s).ok);
  for (double q : {0.0, 0.5, geo::kPi / 2, 2.5, geo::kPi}) {
    ASSERT_TRUE(b->set_joint_angles({q}).ok);
    WorldState st;
    b->read_state(&st);
    EXPECT_NEAR(st.joint_angles[0], q, 1e-5);
    // the flap's centre lies at pivot + 0.05 (-cos q, 0, sin q)
    EXPECT_NEAR(st.box_poses[0].position[0], -0.05 * std::cos(q), 1e-5);
    EXPECT_NEAR(st.box_poses[0].position[2], 0.2 + 0.05 * std::sin(q), 1e-5);
  }
  // released at 45 degrees, gravity closes it back to the lower limit (0), not through it
  ASSERT_TRUE(b->set_joint_angles({geo::kPi / 4}).ok);
  ASSERT_TRUE(b->advance({}, 480).ok);
  WorldState st;
  b->read_state(&st);
  EXPECT_NEAR(st.joint_angles[0], 0.0, 0.05);
  // past vertical it falls the other way, to the upper limit (pi)
  ASSERT_TRUE(b->set_joint_angles({geo::kPi / 2 + 0.3}).ok);
  ASSERT_TRUE(b->advance({}, 480).ok);
  b->read_state(&st);
  EXPECT_NEAR(st.joint_angles[0], geo::kPi, 0.05);
}

// The same flap in scenes turned by up to a whole turn: the angle is measured from the turned rest pose, so
// it reads the same at every yaw. Bullet 1.2.0 read an open flap as 2 pi at some yaws (its quaternion of
// the other sign), which the box task scored as closed.
TEST_P(Engine, HingeAnglesReadTheSameInATurnedScene) {
  for (double yaw : {1.0, 3.0, 3.5, 4.7, 6.0}) {
    auto b = backend();
    ASSERT_TRUE(b->build(hinged_flap(yaw)).ok);
    WorldState st;
    b->read_state(&st);
    EXPECT_NEAR(st.joint_angles[0], 0.0, 1e-5) << "built open at yaw " << yaw;
    for (double q : {0.0, 0.5, geo::kPi / 2, 2.5, geo::kPi}) {
      ASSERT_TRUE(b->set_joint_angles({q}).ok);
      b->read_state(&st);
      EXPECT_NEAR(st.joint_angles[0], q, 1e-5) << "yaw " << yaw;
    }
    // released at 45 degrees it falls open, and reads 0 there
    ASSERT_TRUE(b->set_joint_angles({geo::kPi / 4}).ok);
    ASSERT_TRUE(b->advance({}, 480).ok);
    b->read_state(&st);
    EXPECT_NEAR(st.joint_angles[0], 0.0, 0.05) << "fallen open at yaw " << yaw;
  }
}

// A gripper striking a flap from below 1 cm from its hinge at 1 m/s: without the limit ODE spins it at
// 115 rad/s (measured with flap_max_speed 1e9); Bullet and ODE hold every flap to flap_max_speed
// (40 rad/s) after each physics step and the world stays valid (docs/tasks.md). Bullet's contact stays
// below the limit in this scene; the wedge against a wall that reached 236 rad/s is measured in
// results/reference/investigations/ (H5).
TEST_P(Engine, AFlapStruckNearItsHingeStaysWithinTheSpeedLimit) {
  if (GetParam() == "simbody") GTEST_SKIP() << "simbody keeps compliant stops and no speed limit (docs/tasks.md)";
  auto b = backend();
  SceneDesc s = hinged_flap();
  GripperBody g;
  g.position = {-0.01, 0, 0.15};  // under the flap, 1 cm from the hinge line
  g.radius = 0.02;
  g.pushes_rigid = true;
  s.grippers = {g};
  ASSERT_TRUE(b->build(s).ok);
  WorldState st;
  b->read_state(&st);
  double q = st.joint_angles[0], fastest = 0;
  for (int k = 0; k < 48; ++k) {  // 0.2 s, one physics step at a time
    const Status stepped = b->advance({{0.0, 0.0, 1.0}}, 1);
    ASSERT_TRUE(stepped.ok) << stepped.message;
    b->read_state(&st);
    // a flap pressed a hair below its lower limit reads just under 2 pi: compare modulo a turn
    fastest = std::max(fastest, std::abs(std::remainder(st.joint_angles[0] - q, 2 * geo::kPi)) / s.dt);
    q = st.joint_angles[0];
  }
  EXPECT_GT(fastest, 5.0) << "the gripper never reached the flap";
  EXPECT_LE(fastest, 40.0 * 1.05);
}

TEST_P(Engine, PinnedNodeFollowsItsGripperExactlyAndIsReleased) {
  auto b = backend();
  ASSERT_TRUE(hold_corner(b.get()));
  WorldState st;
  b->read_state(&st);
  const double off[3] = {st.cloth_nodes[0][3 * 440] - 0.1375, st.cloth_nodes[0][3 * 440 + 1] - 0.1375,
                         st.cloth_nodes[0][3 * 440 + 2] - 0.02};
  ASSERT_TRUE(b->advance({{0.0, -0.2, 0.3}}, 96).ok);  // 0.4 s
  b->read_state(&st);
  EXPECT_EQ(st.held_node[0], 440);
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(st.cloth_nodes[0][3 * 440 + d], st.gripper_positions[d] + off[d], 1e-4);
  EXPECT_NEAR(st.gripper_positions[2], 0.02 + 0.4 * 0.3, 1e-6);
  ASSERT_TRUE(b->release(0).ok);
  ASSERT_TRUE(b->advance({{0, 0, 0}}, 240).ok);
  b->read_state(&st);
  EXPECT_EQ(st.held_node[0], -1);
  EXPECT_LT(st.cloth_nodes[0][3 * 440 + 2], 0.05);  // it fell back down
}

// A gripper that grasped a corner from 2 cm up holds it about 1.5 cm below its centre; lowered to its
// 1 cm height clamp and dragged along, it would press the node into the floor, where the engines'
// floor contact and the pin fight until the cloth blows up (investigation H55: every EquivAct physics
// failure of H53 and H54, after the box was already covered). The floor holds the node up instead.
TEST_P(Engine, AHeldNodePressedIntoTheFloorStaysOnItAndTheClothHolds) {
  auto b = backend();
  ASSERT_TRUE(hold_corner(b.get()));
  WorldState st;
  b->read_state(&st);
  const double off[2] = {st.cloth_nodes[0][3 * 440] - 0.1375, st.cloth_nodes[0][3 * 440 + 1] - 0.1375};
  ASSERT_LT(st.cloth_nodes[0][3 * 440 + 2] - 0.02, -0.01) << "the node must hang below the gripper's centre";
  // Down at 0.1 m/s for 0.4 s (onto the clamp), then dragged inwards and down for 2 s, 10 control steps.
  ASSERT_TRUE(b->advance({{0.0, 0.0, -0.1}}, 96).ok);
  for (int step = 0; step < 10; ++step) {
    Status moved = b->advance({{-0.05, -0.05, -0.1}}, 48);
    ASSERT_TRUE(moved.ok) << "step " << step << ": " << moved.message;
  }
  b->read_state(&st);
  EXPECT_FALSE(st.failed) << st.failure;
  EXPECT_NEAR(st.gripper_positions[2], 0.01, 1e-9);
  EXPECT_NEAR(st.cloth_nodes[0][3 * 440 + 2], 0.005, 1e-4) << "the held node rests on the floor, one margin up";
  for (int d = 0; d < 2; ++d) EXPECT_NEAR(st.cloth_nodes[0][3 * 440 + d], st.gripper_positions[d] + off[d], 1e-4);
}

TEST_P(Engine, FlatClothRestsOneMarginAboveTheFloor) {
  auto b = backend();
  SceneDesc s;
  s.cloths = {flat_cloth(0.275, 0.02)};
  ASSERT_TRUE(b->build(s).ok);
  ASSERT_TRUE(b->advance({}, 480).ok);
  WorldState st;
  b->read_state(&st);
  double mean = 0;
  for (size_t i = 2; i < st.cloth_nodes[0].size(); i += 3) mean += st.cloth_nodes[0][i] / 441;
  // object_cover subtracts cloth.rest_gap (default 0.005 m, the margin): the measured value must agree
  EXPECT_NEAR(mean, 0.005, 0.001) << "measured resting gap " << mean;
}

TEST_P(Engine, BlowUpIsDetectedReportedAndTheWorldIsNeverSteppedAgain) {
  auto b = backend();
  SceneDesc s;
  s.cloths = {flat_cloth(0.275, 0.005)};
  GripperBody g;
  g.position = {0.1375, 0.1375, 0.02};
  s.grippers = {g};
  ASSERT_TRUE(b->build(s).ok);
  ASSERT_TRUE(b->attach(0, 0, 440).ok);
  Status st = b->advance({{0, 0, 500.0}}, 48);  // yanks a corner at 500 m/s
  ASSERT_FALSE(st.ok);
  WorldState w;
  b->read_state(&w);
  EXPECT_TRUE(w.failed);
  EXPECT_FALSE(w.failure.empty());
  Status again = b->advance({{0, 0, 0}}, 1);
  EXPECT_FALSE(again.ok);
  EXPECT_NE(again.message.find("never stepped again"), std::string::npos) << again.message;
}

TEST_P(Engine, TrianglesCarryLabelsAndGrippersAreIcospheres) {
  auto b = backend();
  SceneDesc s;
  s.cloths = {flat_cloth(0.275, 0.005)};
  BoxBody box;
  box.label = kLabelBox;
  s.boxes = {box};
  GripperBody g;
  s.grippers = {g, g};
  ASSERT_TRUE(b->build(s).ok);
  TriangleSoup soup;
  b->triangles(&soup);
  int cloth = 0, boxes = 0, grippers = 0;
  for (int32_t l : soup.labels) {
    cloth += l == kLabelCloth;
    boxes += l == kLabelBox;
    grippers += l == kLabelGripper;
  }
  EXPECT_EQ(cloth, 800);
  EXPECT_EQ(boxes, 12);
  EXPECT_EQ(grippers, 160);  // two 80-triangle icospheres; the floor is never rendered
  EXPECT_EQ(soup.vertices.size(), soup.labels.size() * 9);
}

}  // namespace

INSTANTIATE_TEST_SUITE_P(Backends, Engine, ::testing::Values("bullet", "ode", "simbody"),
                         [](const auto& info) { return info.param; });

namespace {

// Simbody models hinged flaps and static scenery only: a free dynamic box is refused at build time
// with its name, not simulated wrongly.
TEST(Simbody, RefusesAFreeDynamicBodyWithItsName) {
  const auto* plugin = registry().find(PluginKind::backend, "simbody");
  if (!plugin) GTEST_SKIP() << "simbody backend not built";
  auto b = plugin->descriptor->create_backend({});
  SceneDesc s;
  BoxBody crate;
  crate.name = "crate";
  crate.mass = 0.2;
  s.boxes = {crate};
  const Status st = b->build(s);
  ASSERT_FALSE(st.ok);
  EXPECT_NE(st.message.find("'crate'"), std::string::npos) << st.message;
  EXPECT_NE(st.message.find("not hinged"), std::string::npos) << st.message;
}

// An integration that fails (here a gripper that presses a flap down onto its lower stop and on
// through it, which stalls the error-controlled integrator on the stiffening compliant contact) ends the episode as a
// failure that the backend can still report: its state and its triangles read without SimTK throwing out of the const
// readers, as they did from the integrator's stale state (seen under EquivAct in turned Box Closing scenes).
TEST(Simbody, AFailedIntegrationIsReadBackAsAFailure) {
  const auto* plugin = registry().find(PluginKind::backend, "simbody");
  if (!plugin) GTEST_SKIP() << "simbody backend not built";
  auto b = plugin->descriptor->create_backend({});
  SceneDesc s = hinged_flap();
  GripperBody g;
  g.position = {-0.05, 0, 0.225};  // over the flap's middle, 5 mm above it
  g.radius = 0.02;
  g.pushes_rigid = true;
  s.grippers = {g};
  ASSERT_TRUE(b->build(s).ok);
  Status stepped = Status::success();
  for (int k = 0; k < 240 && stepped.ok; ++k) stepped = b->advance({{0.0, 0.0, -1.0}}, 1);
  ASSERT_FALSE(stepped.ok) << "the integration never failed: the test proves nothing";
  EXPECT_NE(stepped.message.find("integration failed"), std::string::npos) << stepped.message;
  WorldState st;
  EXPECT_NO_THROW(b->read_state(&st));
  EXPECT_TRUE(st.failed);
  EXPECT_EQ(st.joint_angles.size(), 1u);
  TriangleSoup soup;
  EXPECT_NO_THROW(b->triangles(&soup));
  EXPECT_FALSE(b->advance({{0.0, 0.0, 0.0}}, 1).ok) << "a failed world is never stepped again";
}

}  // namespace
